#include "perception/registration/fpfh_ransac_registration.h"

#include <string>

#include "perception/core/error.h"

namespace meshgrasp {

void RansacOptions::Validate() const {
  if (variant != Variant::kPaper && variant != Variant::kFast) {
    throw InputError("", "RansacOptions.variant",
                     "unknown value " + std::to_string(static_cast<int>(variant)));
  }
  paper.Validate();
  fast.Validate();
  prerejective.Validate();
}

std::vector<int> RegistrationPoints(int scene_size, const RansacOptions& ransac) {
  if (ransac.variant == RansacOptions::Variant::kPaper) return EveryPoint(scene_size);
  return FastRegistrationPoints(scene_size, ransac.fast, ransac.seed);
}

RegistrationResult RegisterFpfhRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                      const RansacOptions& ransac, const IcpOptions& icp,
                                      const RegistrationView& view) {
  if (ransac.variant == RansacOptions::Variant::kPaper) {
    return RegisterPaperRansac(model, scene, ransac.paper, icp, ransac.seed);
  }
  return RegisterFastRansac(model, scene, ransac.fast, icp, ransac.seed, view);
}

}  // namespace meshgrasp
