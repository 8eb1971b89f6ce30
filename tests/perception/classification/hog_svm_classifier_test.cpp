#include "perception/classification/hog_svm_classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

// Hand-made 64x64 crops of three kinds: a disc (class 1), a bar (class 2), texture (class 0),
// each with random position, size and noise, "scene" k.
LabelledCrop MakeCrop(int class_id, Random* random, int scene) {
  LabelledCrop crop;
  crop.class_id = class_id;
  crop.scene = "s" + std::to_string(scene);
  crop.gray.resize(64 * 64);
  const double cx = random->Uniform(26, 38), cy = random->Uniform(26, 38);
  const double size = random->Uniform(12, 20);
  for (int v = 0; v < 64; ++v) {
    for (int u = 0; u < 64; ++u) {
      double value = 60 + 20 * random->Normal();
      if (class_id == 1 && std::hypot(u - cx, v - cy) < size) value += 120;
      if (class_id == 2 && std::abs(u - cx) < size * 0.35 && std::abs(v - cy) < size * 1.4)
        value += 120;
      if (class_id == 0) value += 60 * std::sin(u * random->Uniform(0.2, 0.8)) * std::sin(v * 0.5);
      crop.gray[v * 64 + u] = static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
    }
  }
  return crop;
}

std::vector<LabelledCrop> MakeCrops(int per_class, std::uint64_t seed) {
  Random random(seed);
  std::vector<LabelledCrop> crops;
  for (int i = 0; i < per_class; ++i) {
    for (int c = 0; c < 3; ++c) crops.push_back(MakeCrop(c, &random, i % 10));
  }
  return crops;
}

const std::vector<int> kIds{0, 1, 2};
const std::vector<std::string> kNames{"background", "disc", "bar"};
// The hand-made crops are grey only: the paper's variant.
const HogSvmOptions kGreyOnly = [] {
  HogSvmOptions options;
  options.use_depth = options.use_size = options.use_context = false;
  options.use_extents = options.use_height = false;
  return options;
}();

// The default features on the hand-made crops: the grey image's inverse stands in for relief,
// the crop shrunk to 32 x 32 for the context, and a class-dependent box size.
std::vector<LabelledCrop> WithAllFeatures(std::vector<LabelledCrop> crops) {
  for (LabelledCrop& crop : crops) {
    crop.depth = crop.gray;
    for (std::uint8_t& value : crop.depth) value = static_cast<std::uint8_t>(255 - value);
    for (const auto* source : {&crop.gray, &crop.depth}) {
      std::vector<std::uint8_t> small(kContextSize * kContextSize);
      for (int v = 0; v < kContextSize; ++v) {
        for (int u = 0; u < kContextSize; ++u)
          small[v * kContextSize + u] = (*source)[(2 * v) * 64 + 2 * u];
      }
      (source == &crop.gray ? crop.context_gray : crop.context_depth) = small;
    }
    crop.width_m = 0.05 + 0.04 * crop.class_id;
    crop.height_m = 0.2 - 0.03 * crop.class_id;
    crop.extents_m = {0.25 - 0.05 * crop.class_id, 0.06 + 0.02 * crop.class_id, 0.01};
    crop.extents_known = true;
    crop.top_height_m = 0.05 + 0.03 * crop.class_id;
  }
  return crops;
}

TEST(HogSvmClassifierTest, SeparatesHandMadeClasses) {
  const HogSvmClassifier classifier =
      HogSvmClassifier::Train(MakeCrops(60, 1), kIds, kNames, kGreyOnly);
  const ClassifierEvaluation evaluation = classifier.Evaluate(MakeCrops(30, 2));
  for (const ClassAccuracy& c : evaluation.classes) {
    EXPECT_GE(c.Accuracy(), 0.95) << c.name;
    EXPECT_EQ(c.samples, 30);
  }
  int total = 0;
  for (const auto& row : evaluation.confusion)
    for (int n : row) total += n;
  EXPECT_EQ(total, 90);
}

TEST(HogSvmClassifierTest, SaveLoadGivesTheSamePredictions) {
  testing::TempDir dir;
  const HogSvmClassifier classifier =
      HogSvmClassifier::Train(MakeCrops(40, 3), kIds, kNames, kGreyOnly);
  classifier.Save(dir.File("model.yml"));
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.File("model.yml"));
  EXPECT_EQ(loaded.class_names(), kNames);
  for (const LabelledCrop& crop : MakeCrops(10, 4)) {
    const ClassScore a = classifier.ClassifyCrop(crop.gray, {});
    const ClassScore b = loaded.ClassifyCrop(crop.gray, {});
    EXPECT_EQ(a.class_id, b.class_id);
    EXPECT_NEAR(a.score, b.score, 1e-5);
  }
}

// The default features (depth, context, size, extents) survive saving; a crop lacking any of
// them is refused by such a model.
TEST(HogSvmClassifierTest, DefaultFeaturesRoundTripAndAreNeeded) {
  testing::TempDir dir;
  const std::vector<LabelledCrop> crops = WithAllFeatures(MakeCrops(30, 9));
  const HogSvmClassifier classifier = HogSvmClassifier::Train(crops, kIds, kNames);
  EXPECT_TRUE(classifier.uses_depth() && classifier.uses_size() && classifier.uses_context() &&
              classifier.uses_extents() && classifier.uses_height());
  classifier.Save(dir.File("model.yml"));
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.File("model.yml"));
  EXPECT_TRUE(loaded.uses_depth() && loaded.uses_size() && loaded.uses_context() &&
              loaded.uses_extents() && loaded.uses_height());
  for (const LabelledCrop& crop : WithAllFeatures(MakeCrops(5, 10))) {
    const ClassScore a = classifier.ClassifyCrop(crop), b = loaded.ClassifyCrop(crop);
    EXPECT_EQ(a.class_id, b.class_id);
    EXPECT_NEAR(a.score, b.score, 1e-5);
  }
  // One weight vector and offset per class (format 3): a few hundred KB, where OpenCV's own SVM
  // files also kept every uncompressed support vector (about 220 MB for a bench classifier).
  const auto bytes = std::filesystem::file_size(dir.File("model.yml"));
  std::ifstream in(dir.File("model.yml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("meshgrasp-hog-svm-3"), std::string::npos);
  EXPECT_EQ(text.find("support_vectors"), std::string::npos);
  EXPECT_LT(bytes, 100u * 1024u * kIds.size()) << bytes;
  // A weight vector of the wrong length is refused, naming the field.
  std::string short_weights = text;
  const size_t at = short_weights.find("cols: ");
  ASSERT_NE(at, std::string::npos);
  short_weights.replace(at, 6, "cols: 1");
  try {
    HogSvmClassifier::Load(dir.Write("short.yml", short_weights));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("short.yml"));
    EXPECT_NE(error.field().find("svm_0"), std::string::npos) << error.what();
  }
  EXPECT_THROW(loaded.ClassifyCrop(crops[0].gray, {}), InputError);
  EXPECT_THROW(loaded.ClassifyCrop(crops[0].gray, crops[0].depth), InputError);  // no size
  LabelledCrop no_context = crops[0];
  no_context.context_gray.clear();
  EXPECT_THROW(loaded.ClassifyCrop(no_context), InputError);
  LabelledCrop no_extents = crops[0];
  no_extents.extents_known = false;
  try {
    loaded.ClassifyCrop(no_extents);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "segment extents");
    EXPECT_NE(std::string(error.what()).find("crops_mask"), std::string::npos) << error.what();
  }
}

// A model file written before the extents and the height existed (format 3 without use_extents
// and use_height) still loads, and does not use them.
TEST(HogSvmClassifierTest, FileWithoutExtentsFieldLoads) {
  testing::TempDir dir;
  HogSvmOptions options;
  options.use_extents = options.use_height = false;
  const std::vector<LabelledCrop> crops = WithAllFeatures(MakeCrops(20, 13));
  const HogSvmClassifier classifier = HogSvmClassifier::Train(crops, kIds, kNames, options);
  classifier.Save(dir.File("model.yml"));
  std::ifstream in(dir.File("model.yml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string field : {"use_extents: 0\n", "use_height: 0\n"}) {
    const size_t at = text.find(field);
    ASSERT_NE(at, std::string::npos) << field;
    text.erase(at, field.size());
  }
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.Write("older.yml", text));
  EXPECT_FALSE(loaded.uses_extents() || loaded.uses_height());
  LabelledCrop crop = crops[0];
  crop.extents_known = false;
  EXPECT_DOUBLE_EQ(loaded.ClassifyCrop(crop).score, classifier.ClassifyCrop(crop).score);
}

// Training twice on the same crops gives the same model file.
TEST(HogSvmClassifierTest, SameCropsSameModel) {
  testing::TempDir dir;
  const std::vector<LabelledCrop> crops = WithAllFeatures(MakeCrops(20, 11));
  HogSvmClassifier::Train(crops, kIds, kNames).Save(dir.File("a.yml"));
  HogSvmClassifier::Train(crops, kIds, kNames).Save(dir.File("b.yml"));
  const auto read = [](const std::string& path) {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(read(dir.File("a.yml")), read(dir.File("b.yml")));
}

// A segment's crop made from a frame: the box's metric size is its pixel size at the Distance,
// and Classify(frame, segment) sees exactly MakeSegmentCrop's crop.
TEST(HogSvmClassifierTest, SegmentCropFromAFrame) {
  RgbdFrame frame;
  frame.intrinsics = {160, 120, 100.0, 120.0, 80.0, 60.0};
  frame.color_rgb.assign(160 * 120 * 3, 50);
  frame.depth_m.assign(160 * 120, 0.8f);
  for (int v = 40; v < 80; ++v) {
    for (int u = 60; u < 90; ++u) {
      frame.depth_m[v * 160 + u] = 0.7f;
      for (int k = 0; k < 3; ++k) frame.color_rgb[(v * 160 + u) * 3 + k] = 200;
    }
  }
  const LabelledCrop crop = MakeSegmentCrop(frame, 60, 40, 30, 40, 0.7);
  EXPECT_FALSE(crop.extents_known);                    // no mask: no extents
  EXPECT_NEAR(crop.width_m, 30 * 0.7 / 100.0, 1e-12);  // w * Distance / fx
  EXPECT_NEAR(crop.height_m, 40 * 0.7 / 120.0, 1e-12);
  EXPECT_EQ(crop.gray.size(), 64u * 64u);
  EXPECT_EQ(crop.context_gray.size(), static_cast<size_t>(kContextSize * kContextSize));
  EXPECT_EQ(crop.context_depth.size(), static_cast<size_t>(kContextSize * kContextSize));
  EXPECT_EQ(crop.gray[32 * 64 + 32], 200);                 // inside the box: the bright object
  EXPECT_EQ(crop.context_gray[1 * kContextSize + 1], 50);  // the margin: the background
  EXPECT_EQ(crop.depth[32 * 64 + 32], 128);                // at the Distance: grey 128

  const HogSvmClassifier classifier =
      HogSvmClassifier::Train(WithAllFeatures(MakeCrops(20, 12)), kIds, kNames);
  Segment segment;
  segment.x = 60, segment.y = 40, segment.w = 30, segment.h = 40, segment.distance_m = 0.7;
  segment.mask.assign(160 * 120, 0);
  for (int v = 40; v < 80; ++v) {
    for (int u = 60; u < 90; ++u) segment.mask[v * 160 + u] = 1;
  }
  const LabelledCrop from_segment = MakeSegmentCrop(frame, segment);
  ASSERT_TRUE(from_segment.extents_known);
  // A flat 0.21 m x 0.233 m rectangle facing the camera: the 2nd-98th percentile spreads.
  EXPECT_NEAR(from_segment.extents_m[0], 39.0 / 40.0 * 40 * 0.7 / 120.0, 0.01);
  EXPECT_NEAR(from_segment.extents_m[1], 29.0 / 30.0 * 30 * 0.7 / 100.0, 0.01);
  EXPECT_NEAR(from_segment.extents_m[2], 0.0, 1e-6);
  const ClassScore a = classifier.Classify(frame, segment),
                   b = classifier.ClassifyCrop(from_segment);
  EXPECT_EQ(a.class_id, b.class_id);
  EXPECT_DOUBLE_EQ(a.score, b.score);
}

// The extents of a rod seen obliquely: its box shrinks with the view, its longest extent does
// not; the pixels outside the mask (the background behind it) do not count.
TEST(HogSvmClassifierTest, ExtentsOfAnObliqueRod) {
  RgbdFrame frame;
  frame.intrinsics = {320, 240, 300.0, 300.0, 160.0, 120.0};
  frame.color_rgb.assign(320 * 240 * 3, 50);
  frame.depth_m.assign(320 * 240, 1.5f);
  std::vector<std::uint8_t> mask(320 * 240, 0);
  // A 0.2 m rod along the unit direction (cos 60, 0, sin 60) from (0, 0, 0.7), 1 cm thick, its
  // depth rising along it: 0.1 m across the image, 0.173 m away from the camera.
  const Eigen::Vector3d start(-0.05, 0.0, 0.7), direction(0.5, 0.0, std::sqrt(3.0) / 2.0);
  for (int k = 0; k <= 400; ++k) {
    const Eigen::Vector3d p = start + direction * (0.2 * k / 400.0);
    const Eigen::Vector2d pixel = frame.intrinsics.Project(p);
    const int u0 = static_cast<int>(std::lround(pixel.x()));
    for (int dv = -1; dv <= 1; ++dv) {
      const int v = static_cast<int>(std::lround(pixel.y())) + dv;
      mask[v * 320 + u0] = 1;
      frame.depth_m[v * 320 + u0] = static_cast<float>(p.z());
    }
  }
  int x0 = 320, y0 = 240, x1 = 0, y1 = 0;
  for (int v = 0; v < 240; ++v) {
    for (int u = 0; u < 320; ++u) {
      if (!mask[v * 320 + u]) continue;
      x0 = std::min(x0, u), y0 = std::min(y0, v), x1 = std::max(x1, u), y1 = std::max(y1, v);
    }
  }
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<std::uint8_t> box_mask(static_cast<size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) box_mask[v * w + u] = mask[(y0 + v) * 320 + x0 + u];
  }
  const std::array<double, 3> extents = SegmentExtents(frame, box_mask, x0, y0, w, h);
  EXPECT_NEAR(extents[0], 0.2, 0.015);  // the rod's length, less the 2% tails
  EXPECT_LT(extents[1], 0.01);
  const BoxSize box = SegmentBoxSize(frame.intrinsics, w, h, 0.7 + 0.1 * std::sqrt(3.0) / 2.0);
  EXPECT_LT(box.width_m, 0.12);  // the box sees it foreshortened
  // Too few points: unknown (all zero).
  const std::vector<std::uint8_t> one(1, 1);
  const std::array<double, 3> none = SegmentExtents(frame, one, x0, y0, 1, 1);
  EXPECT_EQ(none[0], 0.0);
}

TEST(HogSvmClassifierTest, CorruptOrForeignFilesAreRefused) {
  testing::TempDir dir;
  const auto expect_refused = [](const std::string& path) {
    try {
      HogSvmClassifier::Load(path);
      FAIL() << path;
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), path) << error.what();
    }
  };
  expect_refused(dir.File("missing.yml"));
  expect_refused(dir.Write("garbage.yml", "%YAML:1.0\n---\nformat: something-else\n"));
  expect_refused(dir.Write("binary.yml", std::string("\x00\x01\x02 not yaml", 14)));
  // A truncated real model.
  const HogSvmClassifier classifier =
      HogSvmClassifier::Train(MakeCrops(20, 5), kIds, kNames, kGreyOnly);
  classifier.Save(dir.File("model.yml"));
  std::ifstream in(dir.File("model.yml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expect_refused(dir.Write("truncated.yml", text.substr(0, text.size() / 2)));
  // A model of another format version is refused, naming the field.
  std::string old_version = text;
  old_version.replace(old_version.find("meshgrasp-hog-svm-3"), 19, "meshgrasp-hog-svm-1");
  try {
    HogSvmClassifier::Load(dir.Write("old.yml", old_version));
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("old.yml"));
    EXPECT_EQ(error.field(), "format");
    EXPECT_NE(std::string(error.what()).find("another version"), std::string::npos) << error.what();
  }
}

TEST(HogSvmClassifierTest, ModelForOtherClassesIsRefused) {
  testing::TempDir dir;
  HogSvmClassifier::Train(MakeCrops(20, 6), kIds, kNames, kGreyOnly).Save(dir.File("model.yml"));
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.File("model.yml"));
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  try {
    loaded.CheckClassesMatch(library);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), dir.File("model.yml"));
    EXPECT_NE(std::string(error.what()).find("disc"), std::string::npos) << error.what();
  }
}

TEST(HogSvmClassifierTest, SplitBySceneKeepsScenesApart) {
  const std::vector<LabelledCrop> crops = MakeCrops(30, 7);
  std::vector<LabelledCrop> train, test;
  SplitByScene(crops, 0.33, 1, &train, &test);
  EXPECT_EQ(train.size() + test.size(), crops.size());
  std::set<std::string> train_scenes, test_scenes;
  for (const auto& c : train) train_scenes.insert(c.scene);
  for (const auto& c : test) test_scenes.insert(c.scene);
  EXPECT_EQ(test_scenes.size(), 3u);  // 10 scenes x 0.33
  for (const auto& s : test_scenes) EXPECT_EQ(train_scenes.count(s), 0u) << s;
  EXPECT_THROW(SplitByScene(crops, 1.5, 1, &train, &test), InputError);
}

TEST(HogSvmClassifierTest, ClassWithoutSamplesIsRefused) {
  std::vector<LabelledCrop> crops = MakeCrops(10, 8);
  crops.erase(
      std::remove_if(crops.begin(), crops.end(), [](const auto& c) { return c.class_id == 2; }),
      crops.end());
  EXPECT_THROW(HogSvmClassifier::Train(crops, kIds, kNames, kGreyOnly), InputError);
}

}  // namespace
}  // namespace meshgrasp
