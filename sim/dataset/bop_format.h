#pragma once
// BOP ground-truth entries (obj_id, cam_R_m2c row-major, cam_t_m2c in millimetres) shared by
// `meshgrasp render` and the dataset generator.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "sim/scene/scene_simulation.h"

namespace meshgrasp::sim {

struct BopObjectPose {
  int obj_id = 0;    ///< the library object's class id
  int instance = 0;  ///< scene object index + 1 (the instance mask's label)
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
};

/// The library objects of a rendered frame (distractors are not in BOP's ground truth).
std::vector<BopObjectPose> LibraryObjectPoses(const SceneDescription& scene,
                                              const SceneFrame& frame,
                                              const ObjectLibrary& library);

/// scene_gt.json text: {"IMAGE": [{"obj_id", "cam_R_m2c", "cam_t_m2c"}, ...], ...} with images
/// numbered from 0.
std::string BopSceneGtJson(const std::vector<std::vector<BopObjectPose>>& images);

}  // namespace meshgrasp::sim
