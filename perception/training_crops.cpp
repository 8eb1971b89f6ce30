#include "perception/training_crops.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perception/error.h"
#include "perception/frame_io.h"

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

void LoadWrittenCrops(const fs::path& scene, TrainingCrops* out) {
  const fs::path index = scene / "crops.json";
  const json crops = ReadJson(index);
  if (!crops.is_object()) throw InputError(index.string(), "", "expected a JSON object");
  for (const auto& [name, entry] : crops.items()) {
    if (!entry.contains("obj_id") || !entry["obj_id"].is_number_integer()) {
      throw InputError(index.string(), name + ".obj_id", "missing or not an integer");
    }
    int width = 0, height = 0;
    const std::vector<std::uint16_t> pixels =
        ReadLabelPng((scene / "crops" / (name + ".png")).string(), &width, &height);
    if (width != kCropSize || height != kCropSize) {
      throw InputError((scene / "crops" / (name + ".png")).string(), "", "crop is not 64x64");
    }
    LabelledCrop crop;
    crop.gray.assign(pixels.begin(), pixels.end());
    const fs::path relief = scene / "crops_depth" / (name + ".png");
    if (fs::exists(relief)) {
      const std::vector<std::uint16_t> depth = ReadLabelPng(relief.string(), &width, &height);
      if (width != kCropSize || height != kCropSize) {
        throw InputError(relief.string(), "", "depth crop is not 64x64");
      }
      crop.depth.assign(depth.begin(), depth.end());
    }
    crop.class_id = entry["obj_id"].get<int>();
    crop.scene = (scene.parent_path().filename() / scene.filename()).string();
    out->crops.push_back(std::move(crop));
  }
}

// Segments each image of a scene and labels each segment by the visible masks.
void MakeCrops(const fs::path& scene, const TrainingCropOptions& options, TrainingCrops* out) {
  const json cameras = ReadJson(scene / "scene_camera.json");
  const json gt = ReadJson(scene / "scene_gt.json");
  for (const auto& [image_key, camera_entry] : cameras.items()) {
    const fs::path camera_file = scene / "scene_camera.json";
    if (!camera_entry.contains("cam_K") || camera_entry["cam_K"].size() != 9) {
      throw InputError(camera_file.string(), image_key + ".cam_K", "missing or not 9 numbers");
    }
    const int image = std::stoi(image_key);
    const std::string name = BopIndex(image);
    fs::path color_path = scene / "rgb" / (name + ".png");
    if (!fs::exists(color_path)) color_path = scene / "rgb" / (name + ".jpg");
    const fs::path depth_path = scene / "depth" / (name + ".png");
    // Intrinsics from cam_K; the image size from the colour image itself.
    CameraFile camera;
    const json& K = camera_entry["cam_K"];
    camera.intrinsics.fx_px = K[0].get<double>();
    camera.intrinsics.cx_px = K[2].get<double>();
    camera.intrinsics.fy_px = K[4].get<double>();
    camera.intrinsics.cy_px = K[5].get<double>();
    camera.depth_scale_mm = camera_entry.value("depth_scale", 1.0);
    int width = 0, height = 0;
    ReadLabelPng(depth_path.string(), &width, &height);
    camera.intrinsics.width_px = width;
    camera.intrinsics.height_px = height;
    camera.intrinsics.Validate(camera_file.string());
    const RgbdFrame frame = ReadRgbdFrame(color_path.string(), depth_path.string(), camera);
    std::vector<std::pair<int, std::vector<std::uint16_t>>> visible;  // obj_id, mask
    if (gt.contains(image_key)) {
      for (size_t g = 0; g < gt[image_key].size(); ++g) {
        int w = 0, h = 0;
        visible.emplace_back(gt[image_key][g].at("obj_id").get<int>(),
                             ReadLabelPng((scene / "mask_visib" / (name + "_" + BopIndex(static_cast<int>(g)) + ".png")).string(), &w, &h));
      }
    }
    const SegmentationResult segments = SegmentDepth(frame, options.segmentation);
    for (const Segment& segment : segments.segments) {
      LabelledCrop crop;
      crop.gray = CropSegment(frame, segment.x, segment.y, segment.w, segment.h);
      crop.depth =
          CropSegmentDepth(frame, segment.x, segment.y, segment.w, segment.h, segment.distance_m);
      crop.scene = (scene.parent_path().filename() / scene.filename()).string();
      for (const auto& [obj_id, mask] : visible) {
        int covered = 0;
        for (size_t p = 0; p < mask.size(); ++p) covered += segment.mask[p] && mask[p] != 0;
        if (covered >= options.label_fraction * segment.pixel_count) crop.class_id = obj_id;
      }
      out->crops.push_back(std::move(crop));
    }
  }
  ++out->scenes_with_made_crops;
}

}  // namespace

TrainingCrops LoadTrainingCrops(const std::string& dataset_dir, const TrainingCropOptions& options) {
  if (!fs::is_directory(dataset_dir)) throw InputError(dataset_dir, "", "dataset directory does not exist");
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
  TrainingCrops out;
  for (const fs::path& scene : scenes) {
    if (fs::exists(scene / "crops.json")) {
      LoadWrittenCrops(scene, &out);
    } else {
      MakeCrops(scene, options, &out);
    }
    ++out.scenes;
  }
  return out;
}

}  // namespace meshgrasp
