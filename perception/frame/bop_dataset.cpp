#include "perception/frame/bop_dataset.h"

#include <Eigen/SVD>
#include <algorithm>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/frame/frame_io.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

}  // namespace

std::string BopSceneName(const std::string& scene_dir) {
  const fs::path scene(scene_dir);
  return (scene.parent_path().filename() / scene.filename()).string();
}

int ParseBopKey(const std::string& file, const std::string& key, const std::string& what) {
  size_t end = 0;
  int number = -1;
  try {
    number = std::stoi(key, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (end == 0 || end != key.size() || number < 0) {
    throw InputError(file, key, "expected " + what + " as the key");
  }
  return number;
}

struct BopScene::Files {
  std::string camera_file, gt_file;
  json cameras, gt;
};

std::string FindBopSplit(const std::string& dataset_dir, const std::string& split,
                         const std::string& field) {
  if (!fs::is_directory(dataset_dir)) {
    throw InputError(dataset_dir, "", "dataset directory does not exist");
  }
  if (!split.empty()) {
    if (!fs::is_directory(fs::path(dataset_dir) / split)) {
      throw InputError(dataset_dir, field, "the dataset has no split folder '" + split + "'");
    }
    return split;
  }
  for (const char* name : kBopSplits) {
    if (fs::is_directory(fs::path(dataset_dir) / name)) return name;
  }
  throw InputError(dataset_dir, field,
                   "not a BOP dataset: none of the split folders test/, val/, train/, train_pbr/");
}

std::vector<std::string> ListBopScenes(const std::string& dataset_dir, const std::string& split) {
  const fs::path folder = fs::path(dataset_dir) / split;
  std::vector<std::string> scenes;
  if (fs::is_directory(folder)) {
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && !name.empty() && name[0] != '.') {
        scenes.push_back(entry.path().string());
      }
    }
  }
  if (scenes.empty()) throw InputError(folder.string(), "", "no BOP scene folders");
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

std::pair<int, int> BopImageSize(const std::string& dataset_dir) {
  const fs::path camera_file = fs::path(dataset_dir) / "camera.json";
  if (!fs::exists(camera_file)) return {0, 0};
  const CameraFile camera = ReadCameraFile(camera_file.string());
  return {camera.intrinsics.width_px, camera.intrinsics.height_px};
}

BopScene::BopScene(const std::string& scene_dir, std::pair<int, int> image_size)
    : dir_(scene_dir), image_size_(image_size) {
  auto files = std::make_shared<Files>();
  files->camera_file = (fs::path(scene_dir) / "scene_camera.json").string();
  files->gt_file = (fs::path(scene_dir) / "scene_gt.json").string();
  files->cameras = ReadJsonFile(files->camera_file);
  files->gt = ReadJsonFile(files->gt_file);
  // Both are objects keyed by image number (the readers throw naming the file otherwise).
  const JsonObjectReader cameras(files->camera_file, files->cameras);
  const JsonObjectReader gt(files->gt_file, files->gt);
  for (const auto& [key, entry] : files->cameras.items()) {
    images_.push_back(ParseBopKey(files->camera_file, key, "an image number"));
  }
  for (const auto& [key, entry] : files->gt.items())
    ParseBopKey(files->gt_file, key, "an image number");
  std::sort(images_.begin(), images_.end());
  files_ = std::move(files);
}

BopImage BopScene::ReadImage(int image, bool read_masks) const {
  const Files& files = *files_;
  const std::string key = std::to_string(image);
  const JsonObjectReader cameras(files.camera_file, files.cameras);
  const JsonObjectReader entry = cameras.Object(key);
  const std::vector<double> K = entry.Numbers("cam_K", 9);
  const std::string name = BopIndex(image);
  const fs::path scene(dir_);
  fs::path color_path = scene / "rgb" / (name + ".png");
  if (!fs::exists(color_path)) color_path = scene / "rgb" / (name + ".jpg");
  const fs::path depth_path = scene / "depth" / (name + ".png");
  CameraFile camera;
  camera.intrinsics.fx_px = K[0];
  camera.intrinsics.cx_px = K[2];
  camera.intrinsics.fy_px = K[4];
  camera.intrinsics.cy_px = K[5];
  camera.depth_scale_mm = entry.Has("depth_scale") ? entry.Number("depth_scale") : 1.0;
  if (!(camera.depth_scale_mm > 0.0)) entry.Fail("depth_scale", "must be positive");
  std::pair<int, int> size = image_size_;
  if (size.first <= 0) ReadLabelPng(depth_path.string(), &size.first, &size.second);
  camera.intrinsics.width_px = size.first;
  camera.intrinsics.height_px = size.second;
  camera.intrinsics.Validate(files.camera_file + ": " + entry.Path("cam_K"));

  BopImage out;
  out.scene = BopSceneName(scene);
  out.image = image;
  out.frame = ReadRgbdFrame(color_path.string(), depth_path.string(), camera);
  const JsonObjectReader gt(files.gt_file, files.gt);
  if (!gt.Has(key)) return out;
  const json& objects = gt.Array(key);
  for (size_t g = 0; g < objects.size(); ++g) {
    const JsonObjectReader object(files.gt_file, objects[g],
                                  gt.Path(key) + "[" + std::to_string(g) + "]");
    BopObject truth;
    truth.obj_id = object.Integer("obj_id");
    truth.index = static_cast<int>(g);
    const std::vector<double> R = object.Numbers("cam_R_m2c", 9);
    Eigen::Matrix3d rotation;
    for (int k = 0; k < 9; ++k) rotation(k / 3, k % 3) = R[k];
    // BOP's rotations carry a few digits; the nearest rotation keeps the pose an isometry.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    rotation = svd.matrixU() * svd.matrixV().transpose();
    if (rotation.determinant() < 0.0) object.Fail("cam_R_m2c", "is not a rotation");
    truth.X_CO.linear() = rotation;
    truth.X_CO.translation() = object.Vector3("cam_t_m2c") / 1000.0;
    if (read_masks) {
      const std::string mask_path =
          (scene / "mask_visib" / (name + "_" + BopIndex(static_cast<int>(g)) + ".png")).string();
      int w = 0, h = 0;
      truth.visible_mask = ReadLabelPng(mask_path, &w, &h);
      if (w != out.frame.width() || h != out.frame.height()) {
        throw InputError(mask_path, "",
                         "mask is " + std::to_string(w) + " x " + std::to_string(h) +
                             ", the image " + std::to_string(out.frame.width()) + " x " +
                             std::to_string(out.frame.height()));
      }
      for (const std::uint16_t label : truth.visible_mask) truth.visible_pixels += label != 0;
    }
    out.objects.push_back(std::move(truth));
  }
  return out;
}

}  // namespace meshgrasp
