#pragma once
// What `meshgrasp annotate` learns from a bare mesh before it looks for grasps: the repairs a
// scanned mesh needs, how the object rests on a table (its stable poses and how often it lands in
// each: sim/physics/stable_poses.h), the object frame (z up on its base, the base on z = 0, the
// origin on the body's axis or below the centre of mass) and the shape's symmetry.
//
// Frames: S is the mesh file's own frame, O the object frame chosen here.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "perception/model/object_model.h"
#include "perception/model/triangle_mesh.h"
#include "sim/physics/stable_poses.h"

namespace meshgrasp::grasp {

/// What RepairMesh changed.
struct MeshRepairReport {
  int vertices_welded = 0;      ///< vertices merged into a coincident one
  int vertices_unused = 0;      ///< vertices no triangle referenced, dropped
  int zero_area_triangles = 0;  ///< dropped
  int repeated_triangles = 0;   ///< the same three vertices again, dropped
  int boundary_edges = 0;       ///< left: holes are not filled (mass properties stay approximate)
  int non_manifold_edges = 0;   ///< left
  /// One line per change, or "none"; and a line for what was left.
  std::string Summary() const;
};

/// Welds vertices closer than `weld_m`, drops zero-area (below `min_area_m2`) and repeated
/// triangles and unreferenced vertices. Triangle order is kept among the survivors.
MeshRepairReport RepairMesh(TriangleMesh* mesh, double weld_m = 1e-6, double min_area_m2 = 1e-12);

/// The object frame O for a mesh in S: z_O opposite the base's support normal, the base on
/// z_O = 0, the origin below the centre of mass (on the axis, for a round object). The base, in
/// this order (unless `use_most_stable`, which takes the most probable pose):
///   1. for a continuous symmetry, a stable pose on an end of the axis (the file's -z_S if it is
///      one, else the more probable end): a can or a bottle stands, whatever the file did;
///   2. the file's own bottom, -z_S, when the object rests stably on it (a pose within 10 degrees
///      of -z_S with probability at least 1%): the mesh's author meant it that way up;
///   3. the most probable pose.
/// x_O is the footprint's principal axis (vertices projected on the base plane) nearest to x_S's
/// direction, so a box's edges line up with O's axes and a file's own heading is kept.
struct ObjectFrameChoice {
  Eigen::Isometry3d X_SO = Eigen::Isometry3d::Identity();
  int base_pose = 0;  ///< index into the stable poses (in S) of the base
  bool kept_file_up = false;
  std::string rule;  ///< which of the rules chose the base, in words
};
ObjectFrameChoice ChooseObjectFrame(const TriangleMesh& mesh_S, const Eigen::Vector3d& p_SC,
                                    const std::vector<StablePose>& poses_S,
                                    const Symmetry& symmetry_S, bool use_most_stable);

/// Poses the symmetry maps onto each other are one pose (a can on its side at any turn about its
/// axis); the most probable of each set keeps the sum of their probabilities.
std::vector<StablePose> MergeSymmetricPoses(const std::vector<StablePose>& poses,
                                            const Symmetry& symmetry);

/// `symmetry` (in S) expressed in O.
Symmetry TransformSymmetry(const Symmetry& symmetry_S, const Eigen::Isometry3d& X_OS);

/// The rotational symmetry of a shape (in O), by trial: the shape maps onto itself under a turn
/// when 95% of probe points land within `tolerance_m` of the surface: a cup's
/// handle, 7% of its surface, breaks a turn; a scan's holes (a percent) and bumps lower than the
/// tolerance do not. Tried: any
/// turn about z_O or about a principal axis of inertia through the centre of mass `p_OC`
/// (continuous when four unrelated angles pass; then the end-for-end flip), else half and quarter
/// turns about those axes (discrete). Deterministic for a seed.
Symmetry DetectSymmetry(const TriangleMesh& mesh_O, const Eigen::Vector3d& p_OC, double tolerance_m,
                        std::uint64_t seed = 0);

/// Applies X_TS to every vertex (mesh in S becomes a mesh in T).
TriangleMesh TransformMesh(const TriangleMesh& mesh_S, const Eigen::Isometry3d& X_TS);

}  // namespace meshgrasp::grasp
