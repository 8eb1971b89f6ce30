#include "sim/dataset/bop_format.h"

#include <nlohmann/json.hpp>

namespace meshgrasp::sim {

std::vector<BopObjectPose> LibraryObjectPoses(const SceneDescription& scene,
                                              const SceneFrame& frame,
                                              const ObjectLibrary& library) {
  std::vector<BopObjectPose> poses;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].distractor) continue;
    poses.push_back(
        {ModelOf(scene.objects[i], library).class_id, static_cast<int>(i) + 1, frame.X_CO[i]});
  }
  return poses;
}

std::string BopSceneGtJson(const std::vector<std::vector<BopObjectPose>>& images) {
  nlohmann::json json = nlohmann::json::object();
  for (size_t image = 0; image < images.size(); ++image) {
    nlohmann::json entries = nlohmann::json::array();
    for (const BopObjectPose& pose : images[image]) {
      nlohmann::json rotation = nlohmann::json::array();
      for (int k = 0; k < 9; ++k) rotation.push_back(pose.X_CO.linear()(k / 3, k % 3));
      const Eigen::Vector3d t_mm = pose.X_CO.translation() * 1000.0;
      entries.push_back({{"obj_id", pose.obj_id},
                         {"cam_R_m2c", rotation},
                         {"cam_t_m2c", {t_mm.x(), t_mm.y(), t_mm.z()}}});
    }
    json[std::to_string(image)] = entries;
  }
  return json.dump(2) + "\n";
}

}  // namespace meshgrasp::sim
