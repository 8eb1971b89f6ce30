#pragma once
// A scene's crops.json and crop images: the segments `meshgrasp datagen` found with Algorithm 1 in
// the scene's images, each with its label, so that training crops them again from the scene's
// rgb/ and depth/ images exactly as the classifier crops a frame (training_crops.h). This is the
// one writer (datagen) and reader (training) of these files.
//
//   crops.json             {"IIIIII_SSSSSS": {"bbox": [x, y, w, h], "distance_m": Distance,
//                            "image": I, "obj_id": class (0 = background),
//                            "top_height_m": metres or null, ["gt_index": k,
//                            "object_share": share]}, ...}
//   crops/NAME.png         the grey crop (CropSegment), 64 x 64
//   crops_depth/NAME.png   the relief crop (CropSegmentDepth), 64 x 64
//   crops_mask/NAME.png    the segment's mask in its box (SegmentBoxMask), 255 = in

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/frame/pixel_rect.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {

/// The crops file's name in a scene folder.
inline constexpr const char* kCropsFileName = "crops.json";

/// One segment of crops.json.
struct CropRecord {
  std::string name;         ///< its key: image and segment index, BOP-numbered ("000002_000004")
  int image = 0;            ///< the image within its scene (the scene_camera.json key)
  PixelRect bbox;           ///< the segment's bounding box (px)
  double distance_m = 0.0;  ///< the segment's Distance (Algorithm 1)
  /// The segment's height above the support plane; NaN when no plane was found (null in the file)
  /// or the file is an older datagen's (absent).
  double top_height_m = std::numeric_limits<double>::quiet_NaN();
  int obj_id = 0;  ///< the class of the object covering the segment, 0 = background
  /// For an object's segment: its object's index in the image's scene_gt.json entry and the share
  /// of that object's visible pixels the segment holds; -1 (and no fields in the file) otherwise.
  int gt_index = -1;
  double object_share = 0.0;
};

/// Writes `records` as `path` (crops.json), atomically. Throws InputError naming the file when it
/// cannot be written.
void WriteCropsFile(const std::string& path, const std::vector<CropRecord>& records);

/// Reads crops.json, its records in the file's (name) order. Throws InputError naming the file
/// and the field ("000002_000004.bbox") for a missing file, bad JSON, or a missing or mistyped
/// field; a dataset of an older datagen without bbox, distance_m or image is refused with a hint
/// to generate it again.
std::vector<CropRecord> ReadCropsFile(const std::string& path);

/// Makes the crop image folders in `scene_dir` (crops/, crops_depth/, crops_mask/).
void CreateCropFolders(const std::string& scene_dir);

/// Writes the crop images of `segment` of `frame` under `name` in `scene_dir` (its folders made
/// by CreateCropFolders). Throws InputError naming the file that cannot be written.
void WriteCropImages(const std::string& scene_dir, const std::string& name, const RgbdFrame& frame,
                     const Segment& segment);

/// The segment's mask in its box (w * h, row-major, 1 = in) from crops_mask/NAME.png of
/// `scene_dir`, or none when the file is absent (a dataset of an older datagen). Throws
/// InputError naming the file when it is not `record.bbox`'s size or does not load.
std::optional<std::vector<std::uint8_t>> ReadCropMask(const std::string& scene_dir,
                                                      const CropRecord& record);

}  // namespace meshgrasp
