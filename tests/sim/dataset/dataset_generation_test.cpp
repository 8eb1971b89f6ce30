// `GenerateDataset`: the BOP layout, its consistency, determinism and resumption.
#include "sim/dataset/dataset_generation.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "perception/classification/crops_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/frame/frame_io.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json ReadJson(const fs::path& path) { return ReadJsonFile(path.string()); }

std::string ReadBytes(const fs::path& path) {
  std::ifstream stream(path, std::ios::binary);
  std::stringstream buffer;
  buffer << stream.rdbuf();
  return buffer.str();
}

class DatasetGenerationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }
  static DatasetOptions Small(const std::string& out, std::uint64_t seed = 3) {
    DatasetOptions options;
    options.out = out;
    options.scenes = 2;
    options.views_per_scene = 2;
    options.seed = seed;
    return options;
  }
  static ObjectLibrary* library_;
};
ObjectLibrary* DatasetGenerationTest::library_ = nullptr;

TEST_F(DatasetGenerationTest, BopLayoutIsCompleteAndConsistent) {
  testing::TempDir dir;
  const fs::path out = dir.File("ds");
  const DatasetReport report = GenerateDataset(*library_, Small(out.string()));
  EXPECT_EQ(report.scenes_written, 2);
  EXPECT_EQ(report.images, 4);
  int crop_records = 0;
  const json camera = ReadJson(out / "camera.json");
  for (const char* key : {"cx", "cy", "fx", "fy", "width", "height", "depth_scale"}) {
    EXPECT_TRUE(camera.contains(key)) << key;
  }
  const json models = ReadJson(out / "models" / "models_info.json");
  for (const ObjectModel& model : library_->objects()) {
    char name[32];
    std::snprintf(name, sizeof(name), "obj_%06d.ply", model.class_id);
    EXPECT_TRUE(fs::exists(out / "models" / name)) << name;
    EXPECT_NEAR(models.at(std::to_string(model.class_id)).at("diameter").get<double>(),
                model.diameter_m * 1000.0, 1e-6);
  }
  for (const char* scene : {"000000", "000001"}) {
    const fs::path folder = out / "train" / scene;
    const json cameras = ReadJson(folder / "scene_camera.json");
    const json gt = ReadJson(folder / "scene_gt.json");
    const json info = ReadJson(folder / "scene_gt_info.json");
    ASSERT_EQ(cameras.size(), 2u);
    for (const auto& [image, entry] : cameras.items()) {
      char stem[16];
      std::snprintf(stem, sizeof(stem), "%06d", std::stoi(image));
      EXPECT_TRUE(fs::exists(folder / "rgb" / (std::string(stem) + ".png")));
      ASSERT_TRUE(gt.contains(image));
      ASSERT_EQ(gt[image].size(), info[image].size());
      EXPECT_DOUBLE_EQ(entry.at("depth_scale").get<double>(),
                       camera.at("depth_scale").get<double>());
      CameraFile file;
      file.intrinsics.width_px = 640;
      file.intrinsics.height_px = 480;
      file.intrinsics.fx_px = entry["cam_K"][0];
      file.intrinsics.cx_px = entry["cam_K"][2];
      file.intrinsics.fy_px = entry["cam_K"][4];
      file.intrinsics.cy_px = entry["cam_K"][5];
      file.depth_scale_mm = entry["depth_scale"];
      const RgbdFrame frame =
          ReadRgbdFrame((folder / "rgb" / (std::string(stem) + ".png")).string(),
                        (folder / "depth" / (std::string(stem) + ".png")).string(), file);
      for (size_t g = 0; g < gt[image].size(); ++g) {
        const int obj_id = gt[image][g].at("obj_id");
        EXPECT_NE(library_->FindClass(obj_id), nullptr);
        char mask_name[64];
        std::snprintf(mask_name, sizeof(mask_name), "%s_%06zu.png", stem, g);
        int w = 0, h = 0;
        const auto mask = ReadLabelPng((folder / "mask" / mask_name).string(), &w, &h);
        const auto visible = ReadLabelPng((folder / "mask_visib" / mask_name).string(), &w, &h);
        // Masks match the depth: the visible pixels read depth near the object's distance
        // (depth_scale honoured: PNG units * depth_scale = mm), within its diameter.
        const double z_mm = gt[image][g]["cam_t_m2c"][2].get<double>();
        const double diameter_mm = library_->FindClass(obj_id)->diameter_m * 1000.0;
        int visible_count = 0, with_depth = 0, amodal = 0;
        for (size_t p = 0; p < visible.size(); ++p) {
          amodal += mask[p] != 0;
          if (!visible[p]) continue;
          EXPECT_NE(mask[p], 0) << "visible pixel outside the full mask";
          ++visible_count;
          if (frame.depth_m[p] > 0.0f) {
            ++with_depth;
            EXPECT_NEAR(frame.depth_m[p] * 1000.0, z_mm, diameter_mm);
          }
        }
        EXPECT_EQ(info[image][g].at("px_count_visib").get<int>(), visible_count);
        EXPECT_EQ(info[image][g].at("px_count_all").get<int>(), amodal);
        if (visible_count > 200) {
          EXPECT_GT(with_depth, visible_count / 2);
        }
      }
    }
    const json crops = ReadJson(folder / "crops.json");
    for (const auto& [name, entry] : crops.items()) {
      EXPECT_TRUE(fs::exists(folder / "crops" / (name + ".png"))) << name;
      // The segment's mask in its box: the box's size, and the box is the mask's bounding box.
      int w = 0, h = 0;
      const auto box_mask =
          ReadLabelPng((folder / "crops_mask" / (name + ".png")).string(), &w, &h);
      EXPECT_EQ(w, entry.at("bbox")[2].get<int>()) << name;
      EXPECT_EQ(h, entry.at("bbox")[3].get<int>()) << name;
      bool top = false, bottom = false, left = false, right = false;
      for (int v = 0; v < h; ++v) {
        for (int u = 0; u < w; ++u) {
          if (!box_mask[v * w + u]) continue;
          top |= v == 0, bottom |= v == h - 1, left |= u == 0, right |= u == w - 1;
        }
      }
      EXPECT_TRUE(top && bottom && left && right) << name;
      const int obj_id = entry.at("obj_id");
      EXPECT_TRUE(obj_id == 0 || library_->FindClass(obj_id) != nullptr);
      // The segment's height above the table (the scenes stand on one): between a few mm and the
      // tallest object's 25 cm.
      ASSERT_TRUE(entry.contains("top_height_m")) << name;
      ASSERT_TRUE(entry.at("top_height_m").is_number()) << name;
      EXPECT_GT(entry.at("top_height_m").get<double>(), 0.0) << name;
      EXPECT_LT(entry.at("top_height_m").get<double>(), 0.3) << name;
      // An object's crop names its object in scene_gt and the share of it that it holds.
      const std::string image = std::to_string(entry.at("image").get<int>());
      if (obj_id != 0) {
        const int g = entry.at("gt_index");
        ASSERT_LT(static_cast<size_t>(g), gt[image].size()) << name;
        EXPECT_EQ(gt[image][g].at("obj_id").get<int>(), obj_id) << name;
        EXPECT_GT(entry.at("object_share").get<double>(), 0.0);
        EXPECT_LE(entry.at("object_share").get<double>(), 1.0);
      } else {
        EXPECT_FALSE(entry.contains("gt_index")) << name;
      }
    }
    // What training reads back: every crop, each with its mask.
    const std::vector<CropRecord> records = ReadCropsFile((folder / "crops.json").string());
    EXPECT_EQ(records.size(), crops.size());
    for (const CropRecord& record : records) {
      EXPECT_TRUE(ReadCropMask(folder.string(), record).has_value()) << record.name;
    }
    crop_records += static_cast<int>(records.size());
  }
  EXPECT_EQ(crop_records, report.crops);
}

// The same seed gives the same bytes, whether the scenes were made one after another or by two
// workers at once (each with its own renderer; the progress calls still count up one by one).
TEST_F(DatasetGenerationTest, SameSeedByteIdenticalDatasetForAnyNumberOfJobs) {
  testing::TempDir dir;
  GenerateDataset(*library_, Small(dir.File("a")));
  DatasetOptions parallel = Small(dir.File("b"));
  parallel.jobs = 2;
  std::vector<int> progress;
  const DatasetReport report =
      GenerateDataset(*library_, parallel, [&progress](int done, int total) {
        EXPECT_EQ(total, 2);
        progress.push_back(done);
      });
  EXPECT_EQ(progress, (std::vector<int>{1, 2}));
  EXPECT_EQ(report.scenes_written, 2);
  int files = 0, files_b = 0;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir.File("b"))) {
    files_b += entry.is_regular_file();
  }
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir.File("a"))) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), dir.File("a"));
    ASSERT_TRUE(fs::exists(fs::path(dir.File("b")) / relative)) << relative;
    EXPECT_EQ(ReadBytes(entry.path()), ReadBytes(fs::path(dir.File("b")) / relative)) << relative;
    ++files;
  }
  EXPECT_GT(files, 20);
  EXPECT_EQ(files, files_b);
}

TEST_F(DatasetGenerationTest, InterruptedRunContinuesAndOtherConfigurationsAreRefused) {
  testing::TempDir dir;
  const std::string out = dir.File("ds");
  DatasetOptions options = Small(out);
  options.scenes = 1;
  GenerateDataset(*library_, options);
  // A run killed in scene 1 leaves only its hidden staging folder: the rerun replaces it.
  fs::create_directories(fs::path(out) / "train" / ".000001.partial" / "rgb");
  options.scenes = 2;
  const DatasetReport report = GenerateDataset(*library_, options);
  EXPECT_EQ(report.scenes_skipped, 1);
  EXPECT_EQ(report.scenes_written, 1);
  EXPECT_FALSE(fs::exists(fs::path(out) / "train" / ".000001.partial"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "train" / "000001" / "scene_gt.json"));

  DatasetOptions other = Small(out, 99);
  EXPECT_THROW(GenerateDataset(*library_, other), InputError);
  dir.Write("foreign/notes.txt", "hello");
  EXPECT_THROW(GenerateDataset(*library_, Small(dir.File("foreign"))), InputError);
}

}  // namespace
}  // namespace meshgrasp::sim
