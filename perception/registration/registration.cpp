#include "perception/registration/registration.h"

#include <string>
#include <utility>

#include "perception/core/error.h"

namespace meshgrasp {

const char* ToString(RegistrationStatus status) {
  switch (status) {
    case RegistrationStatus::kOk:
      return "ok";
    case RegistrationStatus::kNeedsNewViewpoint:
      return "needs_new_viewpoint";
    case RegistrationStatus::kTooFewPoints:
      return "too_few_points";
    case RegistrationStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

std::vector<int> EveryPoint(int size) {
  std::vector<int> indices(size);
  for (int i = 0; i < size; ++i) indices[i] = i;
  return indices;
}

SceneFeatures SceneAtEveryPoint(PointCloud cloud, std::vector<FpfhDescriptor> features) {
  if (features.size() != cloud.size()) {
    throw InputError("", "features",
                     "SceneAtEveryPoint: " + std::to_string(features.size()) + " features for " +
                         std::to_string(cloud.size()) + " points");
  }
  SceneFeatures scene;
  scene.points = EveryPoint(static_cast<int>(cloud.size()));
  scene.cloud = std::move(cloud);
  scene.features = std::move(features);
  return scene;
}

bool CheckRegistrationInputs(const ModelFeatures& model, const SceneFeatures& scene,
                             RegistrationResult* result) {
  MESHGRASP_DEMAND(model.features.size() == model.cloud.size());
  MESHGRASP_DEMAND(scene.features.size() == scene.points.size());
  for (int i : scene.points) {
    MESHGRASP_DEMAND(i >= 0 && static_cast<size_t>(i) < scene.cloud.size());
  }
  if (static_cast<int>(model.cloud.size()) < kMinRegistrationPoints ||
      static_cast<int>(scene.cloud.size()) < kMinRegistrationPoints ||
      static_cast<int>(scene.points.size()) < kMinRegistrationPoints) {
    result->status = RegistrationStatus::kTooFewPoints;
    return false;
  }
  return true;
}

void ComputeSceneFeatures(SceneFeatures* scene, const FpfhOptions& fpfh, std::vector<int> points) {
  if (points.size() < scene->cloud.size()) {
    const std::vector<FpfhDescriptor> at = ComputeFpfhAt(scene->cloud, fpfh, &points);
    scene->features.clear();
    scene->features.reserve(points.size());
    for (int i : points) scene->features.push_back(at[i]);
  } else {
    scene->features = ComputeFpfh(scene->cloud, fpfh);
  }
  scene->points = std::move(points);
}

}  // namespace meshgrasp
