// crops.json and the crop images (crops_file.h): the file's exact layout, round trips, and bad
// input refused by file and field.
#include "perception/classification/crops_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "perception/classification/segment_crop.h"
#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<CropRecord> TwoRecords() {
  CropRecord object;
  object.name = "000001_000000";
  object.image = 1;
  object.bbox = {10, 20, 30, 40};
  object.distance_m = 0.5;
  object.top_height_m = 0.125;
  object.obj_id = 3;
  object.gt_index = 2;
  object.object_share = 0.75;
  CropRecord background;
  background.name = "000000_000003";
  background.image = 0;
  background.bbox = {0, 1, 2, 3};
  background.distance_m = 0.875;  // top_height_m NaN: no plane found
  return {object, background};
}

void ExpectSameRecord(const CropRecord& a, const CropRecord& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.image, b.image);
  EXPECT_EQ(a.bbox.x, b.bbox.x);
  EXPECT_EQ(a.bbox.y, b.bbox.y);
  EXPECT_EQ(a.bbox.w, b.bbox.w);
  EXPECT_EQ(a.bbox.h, b.bbox.h);
  EXPECT_DOUBLE_EQ(a.distance_m, b.distance_m);
  EXPECT_EQ(std::isnan(a.top_height_m), std::isnan(b.top_height_m));
  if (!std::isnan(a.top_height_m)) {
    EXPECT_DOUBLE_EQ(a.top_height_m, b.top_height_m);
  }
  EXPECT_EQ(a.obj_id, b.obj_id);
  EXPECT_EQ(a.gt_index, b.gt_index);
  EXPECT_DOUBLE_EQ(a.object_share, b.object_share);
}

// The layout datagen has always written, byte for byte: keys sorted, two-space indent, a
// trailing newline, null for an unknown height, gt_index and object_share only for objects.
TEST(CropsFileTest, WritesTheKnownLayout) {
  testing::TempDir dir;
  WriteCropsFile(dir.File("crops.json"), TwoRecords());
  EXPECT_EQ(ReadText(dir.File("crops.json")), R"({
  "000000_000003": {
    "bbox": [
      0,
      1,
      2,
      3
    ],
    "distance_m": 0.875,
    "image": 0,
    "obj_id": 0,
    "top_height_m": null
  },
  "000001_000000": {
    "bbox": [
      10,
      20,
      30,
      40
    ],
    "distance_m": 0.5,
    "gt_index": 2,
    "image": 1,
    "obj_id": 3,
    "object_share": 0.75,
    "top_height_m": 0.125
  }
}
)");
  WriteCropsFile(dir.File("empty.json"), {});
  EXPECT_EQ(ReadText(dir.File("empty.json")), "{}\n");
}

TEST(CropsFileTest, ReadsWhatItWrites) {
  testing::TempDir dir;
  const std::vector<CropRecord> records = TwoRecords();
  WriteCropsFile(dir.File("crops.json"), records);
  const std::vector<CropRecord> read = ReadCropsFile(dir.File("crops.json"));
  ASSERT_EQ(read.size(), 2u);
  ExpectSameRecord(read[0], records[1]);  // in the file's (name) order
  ExpectSameRecord(read[1], records[0]);
  EXPECT_TRUE(ReadCropsFile(dir.Write("empty.json", "{}")).empty());
}

// An older datagen's file without top_height_m (and without gt_index) still reads.
TEST(CropsFileTest, OlderFileWithoutHeightReads) {
  testing::TempDir dir;
  const std::vector<CropRecord> read = ReadCropsFile(dir.Write(
      "crops.json",
      R"({"000000_000001": {"obj_id": 2, "bbox": [1, 2, 3, 4], "distance_m": 0.6, "image": 0}})"));
  ASSERT_EQ(read.size(), 1u);
  EXPECT_TRUE(std::isnan(read[0].top_height_m));
  EXPECT_EQ(read[0].gt_index, -1);
  EXPECT_EQ(read[0].obj_id, 2);
}

TEST(CropsFileTest, BadInputNamesFileAndField) {
  testing::TempDir dir;
  const auto expect = [&](const std::string& text, const std::string& field,
                          const std::string& message) {
    const std::string path = dir.Write("crops.json", text);
    try {
      ReadCropsFile(path);
      FAIL() << text;
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), path) << error.what();
      EXPECT_EQ(error.field(), field) << error.what();
      EXPECT_NE(std::string(error.what()).find(message), std::string::npos) << error.what();
    }
  };
  const std::string good = R"("bbox": [1, 2, 3, 4], "distance_m": 0.6, "image": 0)";
  expect("{\"a\": {" + good + "}}", "a.obj_id", "missing");
  expect("{\"a\": {\"obj_id\": 1.5, " + good + "}}", "a.obj_id", "integer");
  expect(R"({"a": {"obj_id": 1, "distance_m": 0.6, "image": 0}})", "a.bbox", "older datagen");
  expect(R"({"a": {"obj_id": 1, "bbox": [1, 2, 3], "distance_m": 0.6, "image": 0}})", "a.bbox",
         "4 integers");
  expect(R"({"a": {"obj_id": 1, "bbox": [1, 2, 3, 4], "distance_m": "far", "image": 0}})",
         "a.distance_m", "number");
  expect("{\"a\": {\"obj_id\": 1, \"top_height_m\": \"tall\", " + good + "}}", "a.top_height_m",
         "not a number or null");
  expect("{\"a\": {\"obj_id\": 1, \"gt_index\": 0, " + good + "}}", "a.object_share", "missing");
  expect("{\"a\": {\"obj_id\": 1, \"gt_index\": -2, \"object_share\": 0.5, " + good + "}}",
         "a.gt_index", "negative");
  expect("{\"a\": 7}", "a", "JSON object");
  expect("[1, 2]", "", "JSON object");
  expect("{\"a\": {", "", "not valid JSON");
  try {
    ReadCropsFile(dir.File("missing.json"));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("missing.json"));
  }
}

// The crop images of a segment, and its mask read back as the classifier's 0/1 box mask.
TEST(CropsFileTest, CropImagesAndMaskRoundTrip) {
  testing::TempDir dir;
  RgbdFrame frame;
  frame.intrinsics = {80, 60, 100.0, 100.0, 40.0, 30.0};
  frame.color_rgb.assign(80 * 60 * 3, 40);
  frame.depth_m.assign(80 * 60, 0.9f);
  Segment segment;
  segment.x = 20, segment.y = 10, segment.w = 12, segment.h = 8, segment.distance_m = 0.8;
  segment.mask.assign(80 * 60, 0);
  for (int v = 10; v < 18; ++v) {
    for (int u = 20; u < 32; ++u) {
      segment.mask[v * 80 + u] = (u + v) % 3 != 0;
      frame.depth_m[v * 80 + u] = 0.8f;
    }
  }
  CreateCropFolders(dir.path().string());
  CropRecord record;
  record.name = "000000_000000";
  record.bbox = {segment.x, segment.y, segment.w, segment.h};
  EXPECT_FALSE(ReadCropMask(dir.path().string(), record).has_value());  // not written yet
  WriteCropImages(dir.path().string(), record.name, frame, segment);
  int w = 0, h = 0;
  const std::vector<std::uint16_t> gray = ReadLabelPng(dir.File("crops/000000_000000.png"), &w, &h);
  EXPECT_EQ(w, kCropSize);
  const std::vector<std::uint8_t> expected_gray =
      CropSegment(frame, segment.x, segment.y, segment.w, segment.h);
  EXPECT_TRUE(std::equal(gray.begin(), gray.end(), expected_gray.begin()));
  EXPECT_TRUE(std::filesystem::exists(dir.File("crops_depth/000000_000000.png")));
  const std::optional<std::vector<std::uint8_t>> mask = ReadCropMask(dir.path().string(), record);
  ASSERT_TRUE(mask.has_value());
  EXPECT_EQ(*mask, SegmentBoxMask(segment, frame.width()));
  // A mask of another size than the record's box is refused, naming the mask file.
  record.bbox.w = 13;
  try {
    ReadCropMask(dir.path().string(), record);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("crops_mask/000000_000000.png"));
    EXPECT_NE(std::string(error.what()).find("12 x 8"), std::string::npos) << error.what();
  }
}

TEST(CropsFileTest, UnwritableFolderLeavesNoFile) {
  testing::TempDir dir;
  EXPECT_THROW(WriteCropsFile(dir.File("missing/crops.json"), TwoRecords()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.File("missing")));
}

}  // namespace
}  // namespace meshgrasp
