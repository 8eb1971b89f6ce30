#pragma once
// Antipodal grasps of a parallel-jaw gripper on a mesh, sampled, checked as the grasp planner and
// the annotation loader check them, and ranked.
//
// A grasp starts at a surface sample p1 with outward normal n1 (averaged over its neighbourhood):
// the closing line runs along -n1
// into the material, and each point p2 where it leaves the material again (the opposite face, the
// far wall) gives a contact pair. The pair is antipodal when the line lies inside both contacts'
// friction cones (half-angle atan(mu)). Each pair is tried from several approach directions about
// the closing line and at several depths along the approach; a try is kept when the gripper can
// execute it on the object itself (CheckGraspReach with the planner's straight approach), the
// pads rest on the surface, and the open gripper clears the table in at least one stable pose.
//
// Robustness, the ranking measure (stated here, used for the choice and written in the report):
//   Q = (0.5 + 0.5 * cone_margin) * pad_contact * 1 / (1 + lever / 0.05 m)
// cone_margin = 1 - (angle between the line and the far contact's normal) / atan(mu): 1 for an
// exactly antipodal pair; pad_contact = the smaller of the two pads' covered share (the pad split
// into 5 x 3 cells along approach x width, a cell covered when the surface lies within 4 mm of
// the pad there): a pad gripping a handle's edge or the last millimetres of a rim scores low;
// lever = gravity's lever about the closing axis (the twist that only the pads' torsional friction
// resists, the grasp planner's torsion term) in the stable pose where the approach points most
// nearly down. Approaches are tried straight down (as near as the closing line allows) in each
// stable pose, then evenly spaced about the closing line.
//
// Frames: O, the object frame (z up on its base pose); G as in perception/model/object_model.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "perception/model/object_model.h"

namespace meshgrasp::grasp {

struct AntipodalOptions {
  GripperGeometry gripper;
  /// Coulomb coefficient for the friction cones: the object's friction times the pads' (Bullet
  /// multiplies the two), times a safety factor.
  double cone_friction = 0.4;
  int contact_seeds = 2000;          ///< surface samples p1 the closing lines start from
  int approach_steps = 8;            ///< approach directions about each closing line
  int check_samples = 8000;          ///< surface samples the reach check runs on
  double approach_m = 0.10;          ///< the planner's pre-grasp distance
  double table_clearance_m = 0.004;  ///< the planner's
  double min_pad_contact = 0.2;      ///< below this share of pad in contact, a try is dropped
  double opening_margin_m = 0.025;   ///< pre-grasp opening = width + this, up to the stroke
  /// The open fingers keep at least this much to spare on each side of the material: a pose
  /// estimate a few millimetres off must not put a finger onto the object (an 80 mm cup across
  /// an 85 mm stroke leaves 2.5 mm).
  double min_side_clearance_m = 0.005;
  /// Clearance around the fingers and palm in the reach check: the physics' collision shapes
  /// (a convex decomposition, a contact margin) are coarser than the mesh.
  double clearance_m = 0.003;
  /// Contact normals are averaged over the surface within this radius: a scan's triangle normals
  /// are noisy, and a closing line along one would leave the friction cone it was meant to follow.
  double normal_radius_m = 0.004;
  std::uint64_t seed = 0;

  void Validate() const;
};

/// One executable grasp.
struct AntipodalGrasp {
  GraspFrame frame;            ///< region unset
  Eigen::Vector3d p1_O, p2_O;  ///< the two contacts
  int triangle1 = -1, triangle2 = -1;
  double width_m = 0.0;
  double cone_margin = 0.0;
  double pad_contact = 0.0;
  double lever_m = 0.0;
  double quality = 0.0;  ///< Q above
  /// Bit i set: the open gripper clears the table with the object in stable pose i.
  std::uint32_t poses_clear = 0;
  std::vector<int> pad_triangles;  ///< triangles under the pads (sorted, unique)
};

/// A contact pair that gave no executable grasp, with why (for "cannot be grasped" reports).
struct RejectedPair {
  Eigen::Vector3d p1_O, p2_O;
  double width_m = 0.0;
  std::string reason;
};

struct AntipodalSampling {
  std::vector<AntipodalGrasp> grasps;  ///< best quality first
  std::vector<RejectedPair> rejected;
  int pairs = 0;  ///< contact pairs found along the closing lines
};

/// Samples grasps on `mesh_O` resting in `poses_O` (the first is the base pose: z_O up).
/// `p_OC` is the centre of mass. `collision_points_O` (may be empty) is material the reach check
/// counts besides the surface: the simulation's collision shape (sim::SampleCollisionVolume),
/// which can fill a concavity the mesh leaves open. Deterministic for options.seed.
AntipodalSampling SampleAntipodalGrasps(const TriangleMesh& mesh_O, const Eigen::Vector3d& p_OC,
                                        const std::vector<StablePose>& poses_O,
                                        const std::vector<Eigen::Vector3d>& collision_points_O,
                                        const AntipodalOptions& options);

/// The same checks for any frame (reach on the object with the clearance, pad contact, the table
/// in the stable poses), on the given surface samples: what `annotate --check` applies, and the
/// last gate of a frame `annotate` writes.
class FrameJudge {
 public:
  FrameJudge(const TriangleMesh& mesh_O, const std::vector<StablePose>& poses_O,
             const std::vector<Eigen::Vector3d>& collision_points_O,
             const AntipodalOptions& options, std::vector<SurfaceSample> samples_O);
  ~FrameJudge();
  FrameJudge(const FrameJudge&) = delete;
  FrameJudge& operator=(const FrameJudge&) = delete;
  /// Empty when executable, else why.
  std::string Check(const GraspFrame& frame) const;

  struct Context;  ///< the sampling's state (antipodal_grasps.cpp)

 private:
  std::unique_ptr<Context> context_;
};

}  // namespace meshgrasp::grasp
