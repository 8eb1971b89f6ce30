#pragma once
// The classifier's training crops from a BOP-format dataset: the segments `meshgrasp datagen`
// listed (train/SCENE/crops.json and crops_mask/, see crops_file.h), cropped again from the
// scene's rgb/ and depth/ images by MakeSegmentCrop, exactly as the classifier crops a frame; or,
// for a dataset without crops.json (a real capture), crops made here the same way from Algorithm
// 1's segments of each depth image, labelled by the object whose visible mask (mask_visib) covers
// them.

#include <string>
#include <vector>

#include "perception/classification/segment_crop.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {

struct TrainingCropOptions {
  SegmentationOptions segmentation;
  double label_fraction = 0.5;  ///< share of a segment an object must cover to label it
  int threads = 2;              ///< scenes read at once (>= 1); the result does not depend on it
};

struct TrainingCrops {
  std::vector<LabelledCrop> crops;
  int scenes = 0;
  int scenes_with_made_crops = 0;  ///< scenes that had no crops.json and were segmented here
};

/// Throws InputError naming the file and field for a directory that is not a BOP dataset (no
/// train/ or train_pbr/ scenes), a broken JSON file, or an unreadable image.
TrainingCrops LoadTrainingCrops(const std::string& dataset_dir, const TrainingCropOptions& options);

}  // namespace meshgrasp
