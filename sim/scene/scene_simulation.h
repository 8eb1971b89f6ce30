#pragma once
// Runs a scene description: builds the Bullet world, drops and settles the objects, places the
// camera, and renders what the sensor sees with the ground truth that scoring needs.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/physics/collision_geometry_cache.h"
#include "sim/scene/scene.h"

namespace meshgrasp::sim {

struct SettledScene {
  std::vector<Eigen::Isometry3d> X_WO;  ///< per scene object, at rest
  SettleReport settle;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< camera, placed after settling
};

/// Pose of a camera at `placement` around `look_at_W`, looking at it, OpenCV axes (x right,
/// y down, z forward), image "up" towards world +z before the roll.
Eigen::Isometry3d CameraPoseLookingAt(const CameraPlacement& placement,
                                      const Eigen::Vector3d& look_at_W);

/// Builds a physics world from the scene, drops and settles the objects, then places the camera
/// at the scene's placement around the target's (the first object's) settled centre. The
/// objects' collision geometry comes from `geometry_cache`: keep one across scenes.
SettledScene SettleScene(const SceneDescription& scene, const ObjectLibrary& library,
                         CollisionGeometryCache* geometry_cache,
                         const PhysicsOptions& options = {});

/// The same, in a world the caller keeps (an empty one built from scene.table): grasp trials go
/// on simulating the settled scene. Scene object i is body i. Same scene, same settled bits.
SettledScene SettleSceneInto(const SceneDescription& scene, const ObjectLibrary& library,
                             PhysicsWorld* world);

/// One rendered frame with its ground truth.
struct SceneFrame {
  RgbdFrame frame;                      ///< what the sensor measures: colour and noisy depth
  std::vector<float> clean_depth_m;     ///< the true depth (0 = nothing hit), for ground truth
  std::vector<std::uint16_t> instance;  ///< scene object index + 1 at each pixel; 0 = table/none
  std::vector<std::uint16_t> region;    ///< grasp region index + 1 of the object shown; 0 = none
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> X_CO;  ///< per scene object
};

/// Renders scenes, keeping the GL context and uploaded meshes between frames.
/// Where SceneRenderer::Render's time went, for a trial's profile.
struct SceneRenderTiming {
  double draw_ms = 0.0;    ///< the GL render and its readback
  double sensor_ms = 0.0;  ///< the colour camera's effects and the depth sensor model
};

class SceneRenderer {
 public:
  explicit SceneRenderer(const RendererOptions& options = {});
  ~SceneRenderer();

  /// `timing` (may be null) receives where the time went.
  SceneFrame Render(const SceneDescription& scene, const SettledScene& settled,
                    const ObjectLibrary& library, SceneRenderTiming* timing = nullptr);

  /// The full silhouette of scene object `index` alone (no table, no other object): its
  /// instance mask, label index + 1, for BOP's amodal masks.
  std::vector<std::uint16_t> RenderSilhouette(const SceneDescription& scene,
                                              const SettledScene& settled,
                                              const ObjectLibrary& library, int index);

  std::string Description() const;

  /// Meshes on the renderer: the library objects met so far, the table, the room's box, and the
  /// distractors of the last scene rendered (those of earlier scenes are freed).
  int MeshCount() const;

 private:
  int MeshFor(const ObjectModel& model, bool distractor);
  /// Frees the distractor meshes `scene` does not hold: distractors are made per scene.
  void ForgetOtherDistractors(const SceneDescription& scene, const ObjectLibrary& library);
  /// The renderer's scene: the table (when `with_table`) and the objects selected by `only`
  /// (-1 = all).
  RenderScene MakeRenderScene(const SceneDescription& scene, const SettledScene& settled,
                              const ObjectLibrary& library, bool with_table, int only);

  std::unique_ptr<RgbdRenderer> renderer_;
  std::map<std::string, int> mesh_ids_;        ///< library objects, by name
  std::map<std::string, int> distractor_ids_;  ///< the last scene's distractors (DistractorKey)
  int table_mesh_ = -1;
  int room_mesh_ = -1;  ///< the unit box every RoomBox scales
  Eigen::Vector2d table_size_m_ = Eigen::Vector2d::Zero();
  double table_thickness_m_ = 0.0;
};

}  // namespace meshgrasp::sim
