#pragma once
// Synthetic training data in the BOP format (Hodan et al., "BOP: Benchmark for 6D Object Pose
// Estimation", ECCV 2018; the toolkit's file conventions): randomised scenes rendered with ground
// truth, plus the classifier's training crops, i.e. the segments Algorithm 1 finds in each image
// labelled with the object they cover (or background).
//
//   DIR/datagen_config.json    what made the dataset (a rerun must match it)
//   DIR/camera.json            cx, cy, fx, fy, width, height, depth_scale
//   DIR/models/obj_NNNNNN.ply  millimetres;  DIR/models/models_info.json (diameter, extents)
//   DIR/train/SSSSSS/          scene_camera.json, scene_gt.json, scene_gt_info.json,
//                              rgb/IIIIII.png, depth/IIIIII.png, mask/IIIIII_KKKKKK.png,
//                              mask_visib/IIIIII_KKKKKK.png, and the crops: crops.json,
//                              crops/, crops_depth/, crops_mask/ (perception's crops_file.h)

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "perception/model/object_library.h"
#include "perception/segmentation/depth_segmentation.h"
#include "sim/scene/scene.h"

namespace meshgrasp::sim {

struct DatasetOptions {
  std::string out;
  int scenes = 10;
  std::uint64_t seed = 0;
  std::string camera = "realsense-f200";
  int views_per_scene = 3;             ///< camera placements around each settled scene
  int max_objects = 3;                 ///< library objects per scene: 1..max_objects
  int max_distractors = 3;             ///< distractor primitives per scene: 0..max_distractors
  SegmentationOptions segmentation;    ///< Algorithm 1, for the crops
  AppearanceRandomization appearance;  ///< how the scenes look (domain randomisation)
  double tumble_fraction = 0.0;        ///< SceneRandomization::tumble_fraction
  double support_fraction = 0.0;       ///< SceneRandomization::support_fraction
  bool stable_poses = false;           ///< SceneRandomization::stable_poses
  /// Fraction of a segment's pixels an object must cover for the crop to carry its label.
  double crop_label_fraction = 0.5;
  /// Scenes generated at once, each worker with its own renderer (0: every core); the dataset is
  /// the same for any number.
  int jobs = 1;

  void Validate() const;
};

struct DatasetReport {
  int scenes_written = 0;
  int scenes_skipped = 0;  ///< complete from an earlier run
  int images = 0;
  int crops = 0;
  double seconds = 0.0;
};

/// Generates (or continues) a dataset. A scene is written to a hidden staging folder and renamed
/// into place when complete, so an interrupted run leaves only complete scenes and a rerun with
/// the same configuration continues it. A non-empty directory made by another configuration (or
/// not by datagen) is refused with InputError. `progress(done, total)` is called after each scene,
/// one call at a time (from the worker that finished it).
DatasetReport GenerateDataset(const ObjectLibrary& library, const DatasetOptions& options,
                              const std::function<void(int, int)>& progress = {});

/// The seed of scene `index` of a dataset seeded with `seed` (scenes are independent draws).
std::uint64_t SceneSeed(std::uint64_t seed, int index);

}  // namespace meshgrasp::sim
