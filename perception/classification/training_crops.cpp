#include "perception/classification/training_crops.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "perception/core/error.h"
#include "perception/frame/frame_io.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json ReadJson(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(path.string(), "", "file does not exist");
  try {
    std::ifstream stream(path);
    return json::parse(stream);
  } catch (const json::exception& error) {
    throw InputError(path.string(), "", std::string("not valid JSON: ") + error.what());
  }
}

// Image `image_key` of a scene: colour, depth, and the camera from scene_camera.json's entry.
// `size` is the dataset's image size (its camera.json), or 0 x 0 to take it from the depth image.
RgbdFrame ReadSceneImage(const fs::path& scene, const std::string& image_key, const json& entry,
                         std::pair<int, int> size) {
  const fs::path camera_file = scene / "scene_camera.json";
  if (!entry.contains("cam_K") || entry["cam_K"].size() != 9) {
    throw InputError(camera_file.string(), image_key + ".cam_K", "missing or not 9 numbers");
  }
  const std::string name = BopIndex(std::stoi(image_key));
  fs::path color_path = scene / "rgb" / (name + ".png");
  if (!fs::exists(color_path)) color_path = scene / "rgb" / (name + ".jpg");
  const fs::path depth_path = scene / "depth" / (name + ".png");
  // Intrinsics from cam_K; the image size from the dataset's camera.json or the depth image.
  CameraFile camera;
  const json& K = entry["cam_K"];
  camera.intrinsics.fx_px = K[0].get<double>();
  camera.intrinsics.cx_px = K[2].get<double>();
  camera.intrinsics.fy_px = K[4].get<double>();
  camera.intrinsics.cy_px = K[5].get<double>();
  camera.depth_scale_mm = entry.value("depth_scale", 1.0);
  if (size.first <= 0) ReadLabelPng(depth_path.string(), &size.first, &size.second);
  camera.intrinsics.width_px = size.first;
  camera.intrinsics.height_px = size.second;
  camera.intrinsics.Validate(camera_file.string());
  return ReadRgbdFrame(color_path.string(), depth_path.string(), camera);
}

// The crops datagen listed in crops.json (label, box, Distance), made again from the scene's
// images with MakeSegmentCrop, exactly as the classifier makes them from a frame.
void LoadWrittenCrops(const fs::path& scene, std::pair<int, int> size, TrainingCrops* out) {
  const fs::path index = scene / "crops.json";
  const json crops = ReadJson(index);
  if (!crops.is_object()) throw InputError(index.string(), "", "expected a JSON object");
  const json cameras = ReadJson(scene / "scene_camera.json");
  std::map<int, std::vector<std::string>> by_image;
  for (const auto& [name, entry] : crops.items()) {
    if (!entry.contains("obj_id") || !entry["obj_id"].is_number_integer()) {
      throw InputError(index.string(), name + ".obj_id", "missing or not an integer");
    }
    if (!entry.contains("bbox") || entry["bbox"].size() != 4 || !entry.contains("distance_m") ||
        !entry.contains("image") || !entry["image"].is_number_integer()) {
      throw InputError(index.string(), name + ".bbox",
                       "bbox, distance_m or image missing (a dataset of an older datagen: "
                       "generate it again)");
    }
    by_image[entry["image"].get<int>()].push_back(name);
  }
  for (const auto& [image, names] : by_image) {
    const std::string image_key = std::to_string(image);
    if (!cameras.contains(image_key)) {
      throw InputError(index.string(), names.front() + ".image",
                       "image " + image_key + " is not in scene_camera.json");
    }
    const RgbdFrame frame = ReadSceneImage(scene, image_key, cameras[image_key], size);
    for (const std::string& name : names) {
      const json& entry = crops[name];
      const json& box = entry["bbox"];
      const int x = box[0].get<int>(), y = box[1].get<int>(), w = box[2].get<int>(),
                h = box[3].get<int>();
      if (w < 1 || h < 1 || x < 0 || y < 0 || x + w > frame.width() || y + h > frame.height()) {
        throw InputError(index.string(), name + ".bbox", "not a box inside the image");
      }
      LabelledCrop crop = MakeSegmentCrop(frame, x, y, w, h, entry["distance_m"].get<double>());
      // Its height above the table (null: no plane found; absent: an older datagen's dataset).
      if (entry.contains("top_height_m") && !entry["top_height_m"].is_null()) {
        if (!entry["top_height_m"].is_number()) {
          throw InputError(index.string(), name + ".top_height_m", "not a number or null");
        }
        crop.top_height_m = entry["top_height_m"].get<double>();
      }
      // The segment's mask within its box, where datagen wrote it, gives its 3D extents.
      const fs::path mask_path = scene / "crops_mask" / (name + ".png");
      if (fs::exists(mask_path)) {
        int mask_w = 0, mask_h = 0;
        const std::vector<std::uint16_t> box_mask =
            ReadLabelPng(mask_path.string(), &mask_w, &mask_h);
        if (mask_w != w || mask_h != h) {
          throw InputError(mask_path.string(), "",
                           "is " + std::to_string(mask_w) + " x " + std::to_string(mask_h) +
                               ", the crop's bbox in crops.json " + std::to_string(w) + " x " +
                               std::to_string(h));
        }
        std::vector<std::uint8_t> in(box_mask.size());
        for (size_t p = 0; p < in.size(); ++p) in[p] = box_mask[p] != 0;
        crop.extents_m = SegmentExtents(frame, in, x, y, w, h);
        crop.extents_known = true;
      }
      crop.class_id = entry["obj_id"].get<int>();
      crop.image = image;
      if (crop.class_id != 0 && entry.contains("gt_index")) {
        if (!entry["gt_index"].is_number_integer() || !entry.contains("object_share") ||
            !entry["object_share"].is_number()) {
          throw InputError(index.string(), name + ".gt_index",
                           "not an integer, or object_share missing or not a number");
        }
        crop.object_index = entry["gt_index"].get<int>();
        crop.object_share = entry["object_share"].get<double>();
      }
      crop.scene = (scene.parent_path().filename() / scene.filename()).string();
      crop.name = name;
      out->crops.push_back(std::move(crop));
    }
  }
}

// Segments each image of a scene and labels each segment by the visible masks.
void MakeCrops(const fs::path& scene, const TrainingCropOptions& options, std::pair<int, int> size,
               TrainingCrops* out) {
  const json cameras = ReadJson(scene / "scene_camera.json");
  const json gt = ReadJson(scene / "scene_gt.json");
  for (const auto& [image_key, camera_entry] : cameras.items()) {
    const std::string name = BopIndex(std::stoi(image_key));
    const RgbdFrame frame = ReadSceneImage(scene, image_key, camera_entry, size);
    struct Visible {
      int obj_id = 0;
      std::vector<std::uint16_t> mask;
      int pixels = 0;
    };
    std::vector<Visible> visible;  // per scene_gt object
    if (gt.contains(image_key)) {
      for (size_t g = 0; g < gt[image_key].size(); ++g) {
        int w = 0, h = 0;
        Visible object;
        object.obj_id = gt[image_key][g].at("obj_id").get<int>();
        object.mask = ReadLabelPng(
            (scene / "mask_visib" / (name + "_" + BopIndex(static_cast<int>(g)) + ".png")).string(),
            &w, &h);
        for (const std::uint16_t label : object.mask) object.pixels += label != 0;
        visible.push_back(std::move(object));
      }
    }
    const SegmentationResult segments = SegmentDepth(frame, options.segmentation);
    for (const Segment& segment : segments.segments) {
      LabelledCrop crop = MakeSegmentCrop(frame, segment);
      crop.scene = (scene.parent_path().filename() / scene.filename()).string();
      crop.name = name + "_" + BopIndex(static_cast<int>(&segment - segments.segments.data()));
      crop.image = std::stoi(image_key);
      for (size_t g = 0; g < visible.size(); ++g) {
        const Visible& object = visible[g];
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
        if (fs::exists(scenes[i] / "crops.json")) {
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
