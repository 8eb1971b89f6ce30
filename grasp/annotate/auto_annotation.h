#pragma once
// `meshgrasp annotate`: a working object annotation (perception/model/object_model.h) for any
// mesh, with no hand work: the mesh repaired and re-expressed in an object frame on its base,
// its stable poses and symmetry, antipodal grasp frames for the gripper (antipodal_grasps.h)
// grouped into named regions, and a report of what cannot be grasped. And the check of an
// existing annotation against the same tests, completed where a region has no executable frame.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "grasp/annotate/antipodal_grasps.h"
#include "grasp/annotate/mesh_preparation.h"
#include "perception/model/object_model.h"

namespace meshgrasp::grasp {

struct AnnotateOptions {
  std::string name;
  int class_id = 0;
  double friction = 0.6;  ///< the object's Coulomb coefficient, written to the annotation
  /// Mass; 0 = the mesh's volume times density_kg_m3 (a closed mesh; else 0.3 kg, said so).
  double mass_kg = 0.0;
  double density_kg_m3 = 500.0;
  /// Base on the most probable stable pose even where the file's own -z is a stable base.
  bool use_most_stable = false;
  int max_frames = 24;  ///< frames written, over all regions
  /// The friction cones use friction x the pads' (GripperOptions::pad_friction; Bullet multiplies
  /// the two) x this safety factor.
  double cone_safety = 0.5;
  AntipodalOptions antipodal;  ///< cone_friction is set from the above
  sim::StablePoseOptions stable;
  std::uint64_t seed = 0;

  void Validate() const;
};

/// A region written, or a part found that no frame grasps.
struct RegionReport {
  std::string name;
  int grasps = 0;  ///< executable grasps found on it
  int frames = 0;  ///< of them written
  double best_quality = 0.0;
  /// For a part without grasps: why not ("cannot be grasped by this gripper: ...").
  std::string note;
};

struct AnnotationResult {
  ObjectModel model;  ///< mesh in O, metres; annotation_path/mesh_path unset
  Eigen::Isometry3d X_SO = Eigen::Isometry3d::Identity();  ///< the object frame in the file's
  bool kept_file_up = false;
  std::string frame_rule;  ///< ChooseObjectFrame's rule, in words
  MeshRepairReport repairs;
  std::vector<RegionReport> regions;  ///< written regions first, then parts without a grasp
  std::string mass_note;              ///< how the mass was set
  int contact_pairs = 0;
  int executable_grasps = 0;
  int collision_parts = 0;             ///< convex parts of the simulation's collision shape
  double decomposition_seconds = 0.0;  ///< building that shape (what a first trial pays)
  double seconds = 0.0;
};

/// Annotates `mesh_S` (metres, the file's frame S). Throws InputError for a mesh that spans no
/// volume or gives no executable grasp at all (naming the commonest reason).
AnnotationResult AnnotateMesh(TriangleMesh mesh_S, const AnnotateOptions& options);

/// Writes `model` as DIR/NAME.ply (its mesh, metres, in O) and DIR/NAME.json (referencing it, in
/// metres), each atomically, the annotation last; then loads it back (LoadObjectModel), so what is
/// written is what a library loads. Refuses (InputError on `--out`) to write over `source_mesh`
/// (may be empty). Returns the annotation's path.
std::string WriteAnnotation(const ObjectModel& model, const std::string& directory,
                            const std::string& source_mesh = "");

/// One frame's verdict under `annotate --check`.
struct FrameCheck {
  std::string name;
  std::string region;
  std::string problem;  ///< empty when executable
};
struct AnnotationCheck {
  std::vector<FrameCheck> frames;
  std::vector<std::string> regions_without_frame;  ///< no executable frame
  std::vector<std::string> problems;               ///< everything wrong, a line each
  ObjectModel completed;  ///< bad frames dropped, regions completed with sampled frames
  int frames_added = 0;
};

/// Checks an annotation (loaded without the load-time frame check) frame by frame, and completes
/// it: executable frames kept, failing ones dropped, sampled frames added on regions that have
/// none, stable poses added when missing. The mesh and its frame stay as they are.
AnnotationCheck CheckAnnotation(const ObjectModel& model, const AnnotateOptions& options);

}  // namespace meshgrasp::grasp
