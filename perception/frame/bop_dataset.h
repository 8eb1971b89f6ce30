#pragma once
// Scenes of a BOP-format dataset (Hodan et al., "BOP: Benchmark for 6D Object Pose Estimation",
// ECCV 2018; the toolkit's file conventions), real or synthetic, as perception reads them:
//
//   DIR/SPLIT/SCENE/scene_camera.json  {"IMAGE": {"cam_K": [9, row-major], "depth_scale"}, ...}
//   DIR/SPLIT/SCENE/scene_gt.json      {"IMAGE": [{"obj_id", "cam_R_m2c" [9, row-major],
//                                                   "cam_t_m2c" [3, mm]}, ...], ...}
//   DIR/SPLIT/SCENE/rgb/IIIIII.png (or .jpg), depth/IIIIII.png (16-bit, value x depth_scale = mm),
//   DIR/SPLIT/SCENE/mask_visib/IIIIII_KKKKKK.png (K: the object's index in the image's scene_gt)
//
// SPLIT is one of test, val, train, train_pbr (`meshgrasp datagen` writes train/). The image size
// comes from DIR/camera.json when the dataset has one, else from each depth image.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "perception/frame/camera.h"

namespace meshgrasp {

/// A BOP file's numeric key (an image number "12" in scene_camera.json, an obj_id in an object
/// map) as its number; throws InputError naming `file` and the key, saying it expected `what`.
int ParseBopKey(const std::string& file, const std::string& key, const std::string& what);

/// A scene folder's name as its split and itself ("test/000048").
std::string BopSceneName(const std::string& scene_dir);

/// The split folders a BOP dataset may have, in the order FindBopSplit prefers them.
inline constexpr const char* kBopSplits[] = {"test", "val", "train", "train_pbr"};

/// The split folder to read: `split` when given (it must exist), else the first of kBopSplits
/// present. Throws InputError naming the directory and `field` for a missing dataset directory,
/// a missing split, or a dataset with none of them.
std::string FindBopSplit(const std::string& dataset_dir, const std::string& split,
                         const std::string& field = "--split");

/// The scene folders of DIR/SPLIT, in name order (hidden folders, as datagen's staging, left
/// out). Throws InputError when there are none.
std::vector<std::string> ListBopScenes(const std::string& dataset_dir, const std::string& split);

/// One ground-truth object of an image, as scene_gt.json and mask_visib/ give it.
struct BopObject {
  int obj_id = 0;
  int index = 0;  ///< its place in the image's scene_gt list (KKKKKK of its mask files)
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();  ///< cam_R_m2c, cam_t_m2c in metres
  std::vector<std::uint16_t> visible_mask;  ///< width * height, non-zero = visible (mask_visib)
  int visible_pixels = 0;
};

/// One image of a scene: its RGB-D frame (cam_K and depth_scale from scene_camera.json) and its
/// ground-truth objects.
struct BopImage {
  std::string scene;  ///< "test/000048"
  int image = 0;
  RgbdFrame frame;
  std::vector<BopObject> objects;  ///< scene_gt's order; empty when scene_gt has no entry
};

/// A scene folder's two JSON files, read once; its images are read one at a time.
class BopScene {
 public:
  /// Reads scene_camera.json and scene_gt.json of `scene_dir`. `image_size` is the dataset's
  /// (width, height) from its camera.json, or (0, 0) to take each image's from its depth image.
  /// Throws InputError naming the file (and field) for a missing file, bad JSON, or an image key
  /// that is not a number.
  explicit BopScene(const std::string& scene_dir, std::pair<int, int> image_size = {0, 0});

  /// The images of scene_camera.json, by number.
  const std::vector<int>& images() const { return images_; }

  /// Image `image` (one of images()) with its ground truth. With `read_masks` false, the objects'
  /// visible masks are left empty (and visible_pixels 0). Throws InputError naming the file and
  /// field for a missing or malformed entry, an unreadable image or mask, or a mask whose size
  /// differs from the frame's.
  BopImage ReadImage(int image, bool read_masks = true) const;

  const std::string& dir() const { return dir_; }

 private:
  struct Files;  // the parsed JSON files (nlohmann's types stay in the .cpp file)
  std::string dir_;
  std::pair<int, int> image_size_;
  std::vector<int> images_;
  std::shared_ptr<const Files> files_;
};

/// The dataset's image size (width, height) from DIR/camera.json (ReadCameraFile), or (0, 0)
/// when it has none.
std::pair<int, int> BopImageSize(const std::string& dataset_dir);

}  // namespace meshgrasp
