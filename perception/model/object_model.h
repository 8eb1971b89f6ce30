#pragma once
// An object of the model library: its mesh (the paper's model_i) with the grasp knowledge defined
// on it (the paper's gp_i, Eq. 1), loaded from an annotation file beside the mesh.
//
// Annotation file (JSON), all lengths in the annotation's `units` ("m" by default, or "mm", which
// also scales the mesh file):
//   {"name": "cup", "class_id": 1, "mesh": "cup.ply", "units": "m", "mass_kg": 0.3,
//    "friction": 0.8,
//    "symmetry": {"type": "none"} | {"type": "continuous", "axis": [0,0,1], "point": [0,0,0],
//                                    "flip": false}
//               | {"type": "discrete", "point": [x,y,z], "rotations": [[r00,...,r22], ...]},
//    "grasp_regions": [{"name": "handle", "faces": [3, 4, 5], "face_ranges": [[10, 20]]}],
//    "grasp_frames": [{"name": "handle_top", "region": "handle", "position": [x,y,z],
//                      "approach": [ax,ay,az], "closing": [cx,cy,cz], "opening_width": 0.04}],
//    "stable_poses": [{"down": [0,0,-1], "probability": 0.7}, ...]}      (optional)
// `faces` lists triangle indices of the mesh; `face_ranges` adds half-open ranges [first, end).
// The gripper frame G of a grasp frame has its origin midway between the finger pads, z along
// `approach` (the direction the hand moves to reach the object) and y along `closing`.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp {

/// Symmetry of an object's shape, for pose-error metrics: poses that differ by a symmetry look
/// the same and count as equal.
struct Symmetry {
  enum class Type { kNone, kContinuous, kDiscrete };
  Type type = Type::kNone;
  Eigen::Vector3d axis_O = Eigen::Vector3d::UnitZ();  ///< kContinuous: unit rotation axis
  /// A point the symmetry keeps fixed (m): on the axis (kContinuous), the centre of the rotations
  /// (kDiscrete). A symmetry maps p to R (p - point_O) + point_O.
  Eigen::Vector3d point_O = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix3d> rotations;  ///< kDiscrete: R_OO' besides the identity
  /// kContinuous: the shape is also the same end for end (a can, not a bottle): a half turn about
  /// an axis perpendicular to axis_O through point_O, which must then be the shape's centre.
  bool flip = false;

  /// The rotation of the end-for-end half turn (about an axis perpendicular to axis_O).
  Eigen::Matrix3d FlipRotation() const;
};

/// A named set of mesh triangles where the object may be grasped (the paper's gp_i).
struct GraspRegion {
  std::string name;
  std::vector<int> triangles;  ///< sorted, unique indices into TriangleMesh::triangles
};

/// A gripper pose in the object frame that grasps one region.
struct GraspFrame {
  std::string name;
  int region = -1;                                        ///< index into ObjectModel::grasp_regions
  Eigen::Vector3d p_OG = Eigen::Vector3d::Zero();         ///< pad centre, m
  Eigen::Vector3d approach_O = Eigen::Vector3d::UnitZ();  ///< unit; gripper z
  Eigen::Vector3d closing_O = Eigen::Vector3d::UnitY();   ///< unit, ⟂ approach; gripper y
  double opening_width_m = 0.0;                           ///< pre-grasp finger opening

  /// Pose of the gripper frame G in the object frame O.
  Eigen::Isometry3d X_OG() const;
};

/// A way the object comes to rest on a flat support: the outward normal, in O, of the face of its
/// convex hull that touches the support (gravity's direction in O), and how often the object
/// lands that way.
struct StablePose {
  Eigen::Vector3d down_O = -Eigen::Vector3d::UnitZ();
  double probability = 0.0;
};

struct ObjectModel {
  std::string name;
  int class_id = 0;             ///< 1..N; 0 is the background class
  std::string annotation_path;  ///< the JSON file it was loaded from
  std::string mesh_path;        ///< the mesh file, resolved against the annotation's folder
  TriangleMesh mesh;            ///< metres, object frame O
  std::vector<GraspRegion> grasp_regions;
  std::vector<GraspFrame> grasp_frames;
  double mass_kg = 0.0;
  double friction = 0.0;  ///< Coulomb coefficient of the object's surface
  Symmetry symmetry;
  double diameter_m = 0.0;  ///< largest vertex-to-vertex distance
  /// How the object rests on a table, most probable first (annotation key "stable_poses"; written
  /// by `meshgrasp annotate`); empty when the annotation has none.
  std::vector<StablePose> stable_poses;

  /// Index of the region called `name`, or -1.
  int FindRegion(const std::string& name) const;
};

/// The parallel-jaw gripper that annotations are checked against (modelled on an 85 mm
/// adaptive gripper such as the Robotiq 2F-85). Lengths in metres.
struct GripperGeometry {
  double max_opening_m = 0.085;       ///< widest gap between the pads
  double pad_length_m = 0.038;        ///< pad extent along the approach axis (gripper z)
  double pad_width_m = 0.022;         ///< pad extent along gripper x
  double finger_thickness_m = 0.012;  ///< finger extent along the closing axis, outside the pad
  double palm_clearance_m = 0.010;    ///< free space between the pads' back edge and the palm
  double palm_depth_m = 0.030;        ///< the palm's extent along -z behind that free space

  /// Throws InputError naming the field when a length is not positive and finite.
  void Validate() const;
};

/// A box, axis-aligned in the gripper frame G.
struct GripperBox {
  Eigen::Vector3d min_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_G = Eigen::Vector3d::Zero();
  bool Contains(const Eigen::Vector3d& p_G, double inflation_m = 0.0) const {
    return (p_G.array() >= min_G.array() - inflation_m).all() &&
           (p_G.array() <= max_G.array() + inflation_m).all();
  }
  /// Corner k (0..7): bit 0 picks max x, bit 1 max y, bit 2 max z.
  Eigen::Vector3d Corner(int k) const {
    return {(k & 1) ? max_G.x() : min_G.x(), (k & 2) ? max_G.y() : min_G.y(),
            (k & 4) ? max_G.z() : min_G.z()};
  }
};

/// The gripper open at `opening_m` (the gap between the pads) as boxes in G, swept back along -z by
/// `approach_m` (the straight approach from the pre-grasp pose; 0 = the grasp pose alone): the two
/// fingers, from their tips back to the palm, then the palm. The pads' gap is in none of them.
/// The grasp planner and the reach check below share it.
std::vector<GripperBox> SweptGripperBoxes(const GripperGeometry& gripper, double opening_m,
                                          double approach_m);

struct ObjectLoadOptions {
  GripperGeometry gripper;
  /// Check each grasp frame against the gripper on the object's own surface (CheckGraspReach, with
  /// the approach below), as the grasp planner relies on. Off only to inspect a broken annotation
  /// (`meshgrasp annotate --check`).
  bool check_frames = true;
  /// The straight approach to a grasp pose, m: the planner's pre-grasp distance
  /// (grasp::GraspPlannerOptions::pregrasp_distance_m, the same default).
  double approach_m = 0.10;
};

/// Loads and validates one object. Throws InputError naming the file and the field for: a file
/// that does not exist or is not JSON, a missing or mistyped field, a mesh that does not exist,
/// does not load, has zero faces or non-finite vertices, a region face index out of range, a
/// frame whose axes are not orthonormal, an opening wider than the gripper, a frame the gripper
/// cannot execute on the object (options.check_frames: what collides, named), a mass that gives
/// an implausible density for the mesh's volume (outside 10..25,000 kg/m^3, for a closed mesh) or
/// above 50 kg, a friction coefficient above 3.
ObjectModel LoadObjectModel(const std::string& annotation_path,
                            const ObjectLoadOptions& options = {});

/// Writes `model`'s annotation (not its mesh) as JSON to `annotation_path`, with `mesh_file_name`
/// as the mesh reference. Regions are written as face ranges. Throws InputError if the file cannot
/// be written; writes to a temporary file first, so a failure leaves no half-written file.
void SaveObjectAnnotation(const ObjectModel& model, const std::string& mesh_file_name,
                          const std::string& annotation_path);

/// Whether a grasp frame can be executed by the gripper on the object's own geometry:
/// something lies between the pads, it fits inside the frame's opening, the fingers at that
/// opening and the palm behind them touch nothing, at the grasp pose and (approach_m > 0) along
/// the straight approach from the pre-grasp pose. Checked on dense surface samples.
struct GraspReachReport {
  bool reachable = false;
  int samples_between_pads = 0;
  double span_along_closing_m = 0.0;  ///< extent of the material between the pads along y
  double closing_min_m = 0.0;  ///< where that material starts and ends along y (G): the pads'
  double closing_max_m = 0.0;  ///< planes once they close on it
  int samples_in_fingers = 0;  ///< would collide with an open finger
  int samples_in_palm = 0;     ///< would collide with the palm
  int samples_in_sweep = 0;    ///< would be swept through on the approach (not at the grasp pose)
  std::string reason;          ///< empty when reachable
};
struct GraspReachOptions {
  double approach_m = 0.0;   ///< the straight approach checked too (0: the grasp pose alone)
  double inflation_m = 0.0;  ///< the fingers and palm grown by this on every side: a clearance
                             ///< for collision shapes coarser than the mesh
  /// Stop at the first sample in the fingers, palm or sweep (counts then stop there): for
  /// searches that only need the verdict.
  bool stop_at_first_collision = false;
};
GraspReachReport CheckGraspReach(const GraspFrame& frame, const GripperGeometry& gripper,
                                 const std::vector<SurfaceSample>& samples_O,
                                 const GraspReachOptions& options = {});

/// The surface samples LoadObjectModel checks frames on (20k, a fixed seed): a few per square
/// centimetre on a hand-sized object, enough that pads inside the material or a finger through a
/// wall hold samples. Tools that must write frames the loader accepts check on these.
std::vector<SurfaceSample> FrameCheckSamples(const TriangleMesh& mesh_O);

}  // namespace meshgrasp
