#pragma once
// A scene as a plain value: which objects, how they are dropped onto the table, colours, light,
// camera. Randomised from a seed; a Bullet world is built from it per trial (scene_simulation.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "perception/model/object_library.h"
#include "sim/physics/physics_world.h"
#include "sim/render/camera_presets.h"
#include "sim/render/color_camera_model.h"
#include "sim/render/rgbd_renderer.h"

namespace meshgrasp::sim {

/// One object in the scene: a library object, or a distractor primitive (not in the library,
/// labelled background for training and scoring).
struct SceneObject {
  std::string name;  ///< library name, or "distractor_K"
  bool distractor = false;
  ObjectModel distractor_model;  ///< the primitive, when `distractor`
  Eigen::Isometry3d X_WO_drop = Eigen::Isometry3d::Identity();  ///< pose released above the table
  Eigen::Vector3f color_rgb = {0.7f, 0.7f, 0.7f};
  SurfacePattern pattern;  ///< over color_rgb (AppearanceRandomization::textures)
};

/// A box of the room around the table (floor, wall, shelf, furniture, a table leg): seen by the
/// camera, labelled background, not in the physics world (nothing of it reaches the table top).
struct RoomBox {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< the box's centre and axes
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();
  Eigen::Vector3f color_rgb = {0.7f, 0.7f, 0.7f};
  SurfacePattern pattern;
};

/// The camera looks at the first object's settled centre from a point on a sphere around it.
struct CameraPlacement {
  double distance_m = 0.6;                                     ///< from the look-at point
  double elevation_rad = 0.7;                                  ///< above the table plane
  double azimuth_rad = 0.0;                                    ///< about the world z axis
  Eigen::Vector3d look_at_offset_m = Eigen::Vector3d::Zero();  ///< jitter of the look-at point
  double roll_rad = 0.0;                                       ///< about the optical axis
};

struct SceneDescription {
  std::uint64_t seed = 0;
  std::vector<SceneObject> objects;  ///< the first is the target the camera looks at
  TableDescription table;
  Eigen::Vector3f table_color_rgb = {0.55f, 0.45f, 0.35f};
  SurfacePattern table_pattern;
  std::vector<RoomBox> room;  ///< AppearanceRandomization::room; empty: a void beyond the table
  RenderLight light;
  std::vector<RenderLight> extra_lights;  ///< AppearanceRandomization::lights
  ColorCameraEffects color_effects;       ///< AppearanceRandomization::camera_effects
  CameraPreset camera;
  CameraPlacement camera_placement;
  bool sensor_noise = true;
};

/// Domain randomisation of how a scene looks, each part switchable; without it the rendered world
/// is flat-coloured under one white light. Drawn from a stream of its own (seeded by the scene's
/// seed), so that switching a part changes no object pose, camera or other draw. Off by default:
/// classifiers trained with textures or camera effects named fewer real objects right than ones
/// trained without (DEVELOPERS.md, issue 16), lights changed nothing.
struct AppearanceRandomization {
  /// Procedural patterns: the table wood, checker, speckle or plain; each object plain, checker,
  /// stripes, speckle or a print-like label band.
  bool textures = false;
  /// The main light's colour temperature and up to two more lights of their own direction,
  /// colour and intensity.
  bool lights = false;
  /// Exposure, white balance, blur, gain noise and a colour image 0..2 px off the depth image.
  bool camera_effects = false;
  /// A room around the table: its legs, a floor, one or two walls behind it, shelves, and
  /// furniture on the floor (cabinets, chairs, boxes), in the depth image as in the colour one.
  bool room = false;

  /// Every part off: the flat-coloured world of one white light (the default).
  static AppearanceRandomization Plain() { return {false, false, false, false}; }
  /// Every part on.
  static AppearanceRandomization All() { return {true, true, true, true}; }
  /// Each switch with its name in configuration records: "textures", "lights",
  /// "camera_effects", "room".
  std::array<std::pair<const char*, bool>, 4> Fields() const {
    return {{{"textures", textures},
             {"lights", lights},
             {"camera_effects", camera_effects},
             {"room", room}}};
  }
  bool operator==(const AppearanceRandomization& other) const {
    return textures == other.textures && lights == other.lights &&
           camera_effects == other.camera_effects && room == other.room;
  }
};

struct SceneRandomization {
  std::vector<std::string> objects;  ///< library names; the first is the target
  int distractors = 0;               ///< extra primitives
  double camera_distance_min_m = 0.35;
  double camera_distance_max_m = 1.0;
  double camera_elevation_min_rad = 20.0 * M_PI / 180.0;
  double camera_elevation_max_rad = 80.0 * M_PI / 180.0;
  double placement_radius_m = 0.25;  ///< objects start within this radius of the table centre
  bool allow_lying = true;           ///< lying poses for objects that can lie (see RestingPoses)
  /// Share of objects, in [0, 1], released in a uniformly random orientation instead of a
  /// RestingPoses one, to come to rest on whichever stable face physics gives them: any object,
  /// with or without a symmetry (a mug on its side, a box on its large face, a teapot on its
  /// back). Drawn from a stream of its own, so that 0 changes no other draw.
  double tumble_fraction = 0.0;

  /// Share of scenes, in [0, 1], whose target stands on a support of its own on the table: a
  /// small stand (12-25 cm square, 4-15 cm high) or a tray (25-40 x 18-30 cm, 1.2-2.5 cm high),
  /// a distractor (background) that physics settles with the target on it. Drawn from a stream
  /// of its own, so that 0 changes no other draw.
  double support_fraction = 0.0;

  /// Library objects rest in their stable poses (sim/physics/stable_poses.h: the annotation's
  /// "stable_poses", else computed from the mesh), drawn as often as the object lands in each,
  /// instead of RestingPoses: a mug on its side, a box on its large face. Drawn from a stream of
  /// its own, so that false changes no other draw. Distractors keep RestingPoses.
  bool stable_poses = false;

  /// Throws InputError naming `flag` for a fraction outside [0, 1].
  static void ValidateFraction(double fraction, const char* flag);
  /// Throws InputError naming "--tumble" for a tumble_fraction outside [0, 1].
  static void ValidateTumbleFraction(double tumble_fraction) {
    ValidateFraction(tumble_fraction, "--tumble");
  }
  AppearanceRandomization appearance;

  /// Throws InputError naming the field.
  void Validate(const ObjectLibrary& library) const;
};

/// The orientations R_WO an object may rest in: upright always; lying on its side for objects
/// with a symmetry (the can and bottle on their curved side, the box on a narrow side, which keeps
/// its 60 mm thickness horizontal and so graspable).
std::vector<Eigen::Matrix3d> RestingPoses(const ObjectModel& model);

/// Draws a scene from `seed`: object poses and yaw, resting pose, colours, table colour, light
/// direction and intensity, camera placement, distractors. Same seed, same scene.
SceneDescription RandomScene(const ObjectLibrary& library, const SceneRandomization& options,
                             const CameraPreset& camera, std::uint64_t seed);

/// The model behind a scene object (the library's, or the distractor's own).
const ObjectModel& ModelOf(const SceneObject& object, const ObjectLibrary& library);

}  // namespace meshgrasp::sim
