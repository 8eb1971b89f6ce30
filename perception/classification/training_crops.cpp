#include "perception/classification/training_crops.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "perception/classification/crops_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/frame/bop_dataset.h"
#include "perception/frame/frame_io.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Image `image_key` of a scene: colour, depth, and the camera from its scene_camera.json entry.
// `size` is the dataset's image size (its camera.json), or 0 x 0 to take it from the depth image.
RgbdFrame ReadSceneImage(const fs::path& scene, const JsonObjectReader& cameras,
                         const std::string& image_key, std::pair<int, int> size) {
  const JsonObjectReader entry = cameras.Object(image_key);
  const std::vector<double> K = entry.Numbers("cam_K", 9);
  const std::string name = BopIndex(ParseBopKey(cameras.file(), image_key, "an image number"));
  fs::path color_path = scene / "rgb" / (name + ".png");
  if (!fs::exists(color_path)) color_path = scene / "rgb" / (name + ".jpg");
  const fs::path depth_path = scene / "depth" / (name + ".png");
  // Intrinsics from cam_K; the image size from the dataset's camera.json or the depth image.
  CameraFile camera;
  camera.intrinsics.fx_px = K[0];
  camera.intrinsics.cx_px = K[2];
  camera.intrinsics.fy_px = K[4];
  camera.intrinsics.cy_px = K[5];
  camera.depth_scale_mm = entry.Has("depth_scale") ? entry.Number("depth_scale") : 1.0;
  if (size.first <= 0) ReadLabelPng(depth_path.string(), &size.first, &size.second);
  camera.intrinsics.width_px = size.first;
  camera.intrinsics.height_px = size.second;
  camera.intrinsics.Validate(cameras.file());
  return ReadRgbdFrame(color_path.string(), depth_path.string(), camera);
}

// A crop datagen listed in crops.json, made again from its image with MakeSegmentCrop, exactly as
// the classifier makes it from a frame; its extents from its mask in crops_mask/, when written.
LabelledCrop WrittenCrop(const fs::path& scene, const CropRecord& record, const RgbdFrame& frame) {
  const PixelRect& box = record.bbox;
  if (box.w < 1 || box.h < 1 || box.x < 0 || box.y < 0 || box.x + box.w > frame.width() ||
      box.y + box.h > frame.height()) {
    throw InputError((scene / kCropsFileName).string(), record.name + ".bbox",
                     "not a box inside the image");
  }
  LabelledCrop crop = MakeSegmentCrop(frame, box.x, box.y, box.w, box.h, record.distance_m);
  crop.top_height_m = record.top_height_m;
  if (const std::optional<std::vector<std::uint8_t>> mask = ReadCropMask(scene.string(), record)) {
    crop.extents_m = SegmentExtents(frame, *mask, box.x, box.y, box.w, box.h);
    crop.extents_known = true;
  }
  crop.class_id = record.obj_id;
  crop.image = record.image;
  if (crop.class_id != 0 && record.gt_index >= 0) {
    crop.object_index = record.gt_index;
    crop.object_share = record.object_share;
  }
  crop.scene = BopSceneName(scene.string());
  crop.name = record.name;
  return crop;
}

// The crops datagen listed in crops.json, image by image.
void LoadWrittenCrops(const fs::path& scene, std::pair<int, int> size, TrainingCrops* out) {
  const fs::path index = scene / kCropsFileName;
  const std::vector<CropRecord> records = ReadCropsFile(index.string());
  const std::string camera_file = (scene / "scene_camera.json").string();
  const json cameras_json = ReadJsonFile(camera_file);
  const JsonObjectReader cameras(camera_file, cameras_json);
  std::map<int, std::vector<const CropRecord*>> by_image;
  for (const CropRecord& record : records) by_image[record.image].push_back(&record);
  for (const auto& [image, image_records] : by_image) {
    const std::string image_key = std::to_string(image);
    if (!cameras.Has(image_key)) {
      throw InputError(index.string(), image_records.front()->name + ".image",
                       "image " + image_key + " is not in scene_camera.json");
    }
    const RgbdFrame frame = ReadSceneImage(scene, cameras, image_key, size);
    for (const CropRecord* record : image_records) {
      out->crops.push_back(WrittenCrop(scene, *record, frame));
    }
  }
}

// An object of an image's ground truth as its visible mask (mask_visib/) shows it.
struct VisibleObject {
  int obj_id = 0;
  std::vector<std::uint16_t> mask;
  int pixels = 0;
};

// The image's objects in scene_gt.json, in its order, with their visible masks.
std::vector<VisibleObject> ReadVisibleObjects(const fs::path& scene, const JsonObjectReader& gt,
                                              const std::string& image_key,
                                              const std::string& image_name) {
  std::vector<VisibleObject> visible;
  if (!gt.Has(image_key)) return visible;
  const json& objects = gt.Array(image_key);
  for (size_t g = 0; g < objects.size(); ++g) {
    const JsonObjectReader object_entry(gt.file(), objects[g],
                                        gt.Path(image_key) + "[" + std::to_string(g) + "]");
    VisibleObject object;
    object.obj_id = object_entry.Integer("obj_id");
    int w = 0, h = 0;
    object.mask = ReadLabelPng(
        (scene / "mask_visib" / (image_name + "_" + BopIndex(static_cast<int>(g)) + ".png"))
            .string(),
        &w, &h);
    for (const std::uint16_t label : object.mask) object.pixels += label != 0;
    visible.push_back(std::move(object));
  }
  return visible;
}

// Segments each image of a scene and labels each segment by the visible masks.
void MakeCrops(const fs::path& scene, const TrainingCropOptions& options, std::pair<int, int> size,
               TrainingCrops* out) {
  const std::string camera_file = (scene / "scene_camera.json").string();
  const std::string gt_file = (scene / "scene_gt.json").string();
  const json cameras_json = ReadJsonFile(camera_file), gt_json = ReadJsonFile(gt_file);
  const JsonObjectReader cameras(camera_file, cameras_json), gt(gt_file, gt_json);
  for (const auto& [image_key, camera_entry] : cameras_json.items()) {
    const int image = ParseBopKey(camera_file, image_key, "an image number");
    const std::string name = BopIndex(image);
    const RgbdFrame frame = ReadSceneImage(scene, cameras, image_key, size);
    const std::vector<VisibleObject> visible = ReadVisibleObjects(scene, gt, image_key, name);
    const SegmentationResult segments = SegmentDepth(frame, options.segmentation);
    for (const Segment& segment : segments.segments) {
      LabelledCrop crop = MakeSegmentCrop(frame, segment);
      crop.scene = BopSceneName(scene.string());
      crop.name = name + "_" + BopIndex(static_cast<int>(&segment - segments.segments.data()));
      crop.image = image;
      for (size_t g = 0; g < visible.size(); ++g) {
        const VisibleObject& object = visible[g];
        int covered = 0;
        for (size_t p = 0; p < object.mask.size(); ++p) {
          covered += segment.mask[p] && object.mask[p] != 0;
        }
        if (covered >= options.label_fraction * segment.pixel_count) {
          crop.class_id = object.obj_id;
          crop.object_index = static_cast<int>(g);
          crop.object_share =
              object.pixels > 0 ? static_cast<double>(covered) / object.pixels : 0.0;
        }
      }
      out->crops.push_back(std::move(crop));
    }
  }
  ++out->scenes_with_made_crops;
}

}  // namespace

TrainingCrops LoadTrainingCrops(const std::string& dataset_dir,
                                const TrainingCropOptions& options) {
  if (options.threads < 1) {
    throw InputError("", "TrainingCropOptions.threads",
                     "at least 1, got " + std::to_string(options.threads));
  }
  if (!fs::is_directory(dataset_dir))
    throw InputError(dataset_dir, "", "dataset directory does not exist");
  std::vector<fs::path> scenes;
  for (const char* split : {"train", "train_pbr", "test"}) {
    const fs::path folder = fs::path(dataset_dir) / split;
    if (!fs::is_directory(folder)) continue;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && !name.empty() && name[0] != '.') scenes.push_back(entry.path());
    }
  }
  if (scenes.empty()) {
    throw InputError(dataset_dir, "", "no BOP scenes (train/SCENE, train_pbr/SCENE or test/SCENE)");
  }
  std::sort(scenes.begin(), scenes.end());
  // The image size, when the dataset says it (BOP's camera.json), saves reading each depth image
  // twice.
  std::pair<int, int> size{0, 0};
  const fs::path camera_file = fs::path(dataset_dir) / "camera.json";
  if (fs::exists(camera_file)) {
    const CameraFile camera = ReadCameraFile(camera_file.string());
    size = {camera.intrinsics.width_px, camera.intrinsics.height_px};
  }
  // Scenes are read on `threads` threads, each into its own part, joined in scene order, so the
  // result does not depend on the thread count. The first failure in scene order is rethrown.
  std::vector<TrainingCrops> parts(scenes.size());
  std::vector<std::exception_ptr> failures(scenes.size());
  std::atomic<size_t> next{0};
  const auto work = [&]() {
    for (size_t i = next++; i < scenes.size(); i = next++) {
      try {
        if (fs::exists(scenes[i] / kCropsFileName)) {
          LoadWrittenCrops(scenes[i], size, &parts[i]);
        } else {
          MakeCrops(scenes[i], options, size, &parts[i]);
        }
      } catch (...) {
        failures[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < options.threads; ++t) workers.emplace_back(work);
  work();
  for (std::thread& worker : workers) worker.join();
  TrainingCrops out;
  for (size_t i = 0; i < scenes.size(); ++i) {
    if (failures[i]) std::rethrow_exception(failures[i]);
    for (LabelledCrop& crop : parts[i].crops) out.crops.push_back(std::move(crop));
    out.scenes_with_made_crops += parts[i].scenes_with_made_crops;
    ++out.scenes;
  }
  return out;
}

}  // namespace meshgrasp
