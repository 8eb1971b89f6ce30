#pragma once
// How a rigid object comes to rest on a flat support: its stable poses and how often it lands in
// each, from its mesh alone (for annotations, and for scenes that lay objects down as they land).

#include <Eigen/Core>
#include <vector>

#include "perception/model/object_model.h"
#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim {

struct StablePoseOptions {
  /// Poses whose support normals lie within this angle are one pose (a cylinder's polygonal
  /// side is many hull faces): the more probable one takes the other's probability.
  double merge_deg = 20.0;
  /// Poses less probable than this are dropped and the rest renormalised.
  double min_probability = 0.01;
};

/// The stable poses of a rigid object of uniform density on a flat support, most probable first.
/// Quasi-static model (as in Goldberg et al. 1999, "Part pose statistics"): the object lands on
/// the face of its convex hull that gravity, pointing from the centre of mass in a uniformly random
/// direction, passes through; so a face's probability is its solid angle seen from the centre of
/// mass over 4 pi. A face whose centre-of-mass projection falls outside it tips over its nearest
/// edge onto the neighbouring face, and passes its probability on. Requires a mesh spanning a
/// volume; `p_OC` is its centre of mass.
std::vector<StablePose> ComputeStablePoses(const TriangleMesh& mesh, const Eigen::Vector3d& p_OC,
                                           const StablePoseOptions& options = {});

/// The rotation R_WO that rests `pose` on a horizontal support: its down_O onto -z_W (about the
/// shortest arc; a yaw about z_W is the caller's).
Eigen::Matrix3d RestingRotation(const StablePose& pose);

}  // namespace meshgrasp::sim
