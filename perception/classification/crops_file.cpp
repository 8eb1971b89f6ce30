#include "perception/classification/crops_file.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "perception/classification/segment_crop.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/frame/frame_io.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kGrayFolder = "crops";
constexpr const char* kDepthFolder = "crops_depth";
constexpr const char* kMaskFolder = "crops_mask";

std::string CropImagePath(const std::string& scene_dir, const char* folder,
                          const std::string& name) {
  return (fs::path(scene_dir) / folder / (name + ".png")).string();
}

json RecordJson(const CropRecord& record) {
  json entry = {{"obj_id", record.obj_id},
                {"distance_m", record.distance_m},
                {"top_height_m",
                 std::isfinite(record.top_height_m) ? json(record.top_height_m) : json(nullptr)},
                {"image", record.image},
                {"bbox", {record.bbox.x, record.bbox.y, record.bbox.w, record.bbox.h}}};
  if (record.gt_index >= 0) {
    entry["gt_index"] = record.gt_index;
    entry["object_share"] = record.object_share;
  }
  return entry;
}

CropRecord ReadRecord(const JsonObjectReader& reader, const std::string& name) {
  CropRecord record;
  record.name = name;
  record.obj_id = reader.Integer("obj_id");
  if (!reader.Has("bbox") || !reader.Has("distance_m") || !reader.Has("image")) {
    reader.Fail("bbox",
                "bbox, distance_m or image missing (a dataset of an older datagen: generate it "
                "again)");
  }
  const std::vector<int> box = reader.Integers("bbox", 4);
  record.bbox = {box[0], box[1], box[2], box[3]};
  record.distance_m = reader.Number("distance_m");
  record.image = reader.Integer("image");
  // Null: no support plane was found; absent: a dataset of an older datagen.
  if (reader.Has("top_height_m") && !reader.Get("top_height_m").is_null()) {
    if (!reader.Get("top_height_m").is_number()) {
      reader.Fail("top_height_m", "not a number or null");
    }
    record.top_height_m = reader.Number("top_height_m");
  }
  if (reader.Has("gt_index")) {
    record.gt_index = reader.Integer("gt_index");
    if (record.gt_index < 0) reader.Fail("gt_index", "must not be negative");
    record.object_share = reader.Number("object_share");
  }
  return record;
}

}  // namespace

void WriteCropsFile(const std::string& path, const std::vector<CropRecord>& records) {
  json crops = json::object();
  for (const CropRecord& record : records) crops[record.name] = RecordJson(record);
  WriteTextFileAtomically(path, crops.dump(2) + "\n");
}

std::vector<CropRecord> ReadCropsFile(const std::string& path) {
  const json root = ReadJsonFile(path);
  const JsonObjectReader file(path, root);
  std::vector<CropRecord> records;
  for (const auto& [name, entry] : root.items()) {
    records.push_back(ReadRecord(file.Object(name), name));
  }
  return records;
}

void CreateCropFolders(const std::string& scene_dir) {
  for (const char* folder : {kGrayFolder, kDepthFolder, kMaskFolder}) {
    fs::create_directories(fs::path(scene_dir) / folder);
  }
}

void WriteCropImages(const std::string& scene_dir, const std::string& name, const RgbdFrame& frame,
                     const Segment& segment) {
  const auto wide = [](const std::vector<std::uint8_t>& pixels) {
    return std::vector<std::uint16_t>(pixels.begin(), pixels.end());
  };
  WriteLabelPng(CropImagePath(scene_dir, kGrayFolder, name), kCropSize, kCropSize,
                wide(CropSegment(frame, segment.x, segment.y, segment.w, segment.h)));
  WriteLabelPng(CropImagePath(scene_dir, kDepthFolder, name), kCropSize, kCropSize,
                wide(CropSegmentDepth(frame, segment.x, segment.y, segment.w, segment.h,
                                      segment.distance_m)));
  // The mask lets training measure the segment's 3D extents as the classifier does on a frame.
  std::vector<std::uint16_t> box_mask;
  for (const std::uint8_t in : SegmentBoxMask(segment, frame.width())) {
    box_mask.push_back(in ? 255 : 0);
  }
  WriteLabelPng(CropImagePath(scene_dir, kMaskFolder, name), segment.w, segment.h, box_mask);
}

std::optional<std::vector<std::uint8_t>> ReadCropMask(const std::string& scene_dir,
                                                      const CropRecord& record) {
  const std::string path = CropImagePath(scene_dir, kMaskFolder, record.name);
  if (!fs::exists(path)) return std::nullopt;
  int w = 0, h = 0;
  const std::vector<std::uint16_t> mask = ReadLabelPng(path, &w, &h);
  if (w != record.bbox.w || h != record.bbox.h) {
    throw InputError(path, "",
                     "is " + std::to_string(w) + " x " + std::to_string(h) +
                         ", the crop's bbox in crops.json " + std::to_string(record.bbox.w) +
                         " x " + std::to_string(record.bbox.h));
  }
  std::vector<std::uint8_t> in(mask.size());
  for (size_t p = 0; p < in.size(); ++p) in[p] = mask[p] != 0;
  return in;
}

}  // namespace meshgrasp
