#include "perception/registration/rigid_transform.h"

#include <string>

#include "perception/core/error.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

Eigen::Isometry3d EstimateRigidTransform(const std::vector<Eigen::Vector3d>& from,
                                         const std::vector<Eigen::Vector3d>& to) {
  if (from.size() != to.size()) {
    throw InputError("", "to",
                     "EstimateRigidTransform: " + std::to_string(from.size()) + " points from, " +
                         std::to_string(to.size()) + " to");
  }
  if (static_cast<int>(from.size()) < kMinRegistrationPoints) {
    throw InputError(
        "", "from",
        "EstimateRigidTransform needs at least 3 pairs, got " + std::to_string(from.size()));
  }
  Eigen::Matrix3Xd from_matrix(3, from.size());
  Eigen::Matrix3Xd to_matrix(3, to.size());
  for (size_t i = 0; i < from.size(); ++i) {
    if (!from[i].allFinite() || !to[i].allFinite()) {
      throw InputError("", "from",
                       "EstimateRigidTransform: pair " + std::to_string(i) + " is not finite");
    }
    from_matrix.col(i) = from[i];
    to_matrix.col(i) = to[i];
  }
  // Umeyama (1991), "Least-squares estimation of transformation parameters between two point
  // patterns", without the scale; Eigen's implementation handles the reflection case (eq. 39-43).
  Eigen::Isometry3d X;
  X.matrix() = Eigen::umeyama(from_matrix, to_matrix, /*with_scaling=*/false);
  return X;
}

bool IsFinite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

}  // namespace meshgrasp
