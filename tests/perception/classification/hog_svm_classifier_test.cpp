#include "perception/classification/hog_svm_classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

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
  options.features = ClassifierFeatures::Paper();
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
  EXPECT_EQ(classifier.features(), ClassifierFeatures{});
  classifier.Save(dir.File("model.yml"));
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.File("model.yml"));
  EXPECT_EQ(loaded.features(), ClassifierFeatures{});
  for (const LabelledCrop& crop : WithAllFeatures(MakeCrops(5, 10))) {
    const ClassScore a = classifier.ClassifyCrop(crop), b = loaded.ClassifyCrop(crop);
    EXPECT_EQ(a.class_id, b.class_id);
    EXPECT_NEAR(a.score, b.score, 1e-5);
  }
  // One weight vector and offset per class (format 3), not OpenCV's own SVM files, which also
  // kept every uncompressed support vector: under 100 KB per class.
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
  options.features.extents = options.features.height = false;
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
  EXPECT_EQ(loaded.features(), options.features);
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

// Classify(frame, segment) sees exactly MakeSegmentCrop's crop of the segment.
TEST(HogSvmClassifierTest, ClassifyASegmentOfAFrame) {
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
  const HogSvmClassifier classifier =
      HogSvmClassifier::Train(WithAllFeatures(MakeCrops(20, 12)), kIds, kNames);
  Segment segment;
  segment.x = 60, segment.y = 40, segment.w = 30, segment.h = 40, segment.distance_m = 0.7;
  segment.mask.assign(160 * 120, 0);
  for (int v = 40; v < 80; ++v) {
    for (int u = 60; u < 90; ++u) segment.mask[v * 160 + u] = 1;
  }
  const LabelledCrop from_segment = MakeSegmentCrop(frame, segment);
  const ClassScore a = classifier.Classify(frame, segment),
                   b = classifier.ClassifyCrop(from_segment);
  EXPECT_EQ(a.class_id, b.class_id);
  EXPECT_DOUBLE_EQ(a.score, b.score);
  const std::vector<ClassScore> ranked = classifier.Rank(frame, segment);
  ASSERT_EQ(ranked.size(), kIds.size());
  EXPECT_EQ(ranked.front().class_id, a.class_id);
  for (size_t i = 1; i < ranked.size(); ++i) EXPECT_GE(ranked[i - 1].score, ranked[i].score);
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
  expect_refused(dir.Write("binary.yml", std::string("\x00\x01\x02 not yaml", 12)));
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

TEST(HogSvmClassifierTest, ClassWithoutSamplesIsRefused) {
  std::vector<LabelledCrop> crops = MakeCrops(10, 8);
  crops.erase(
      std::remove_if(crops.begin(), crops.end(), [](const auto& c) { return c.class_id == 2; }),
      crops.end());
  EXPECT_THROW(HogSvmClassifier::Train(crops, kIds, kNames, kGreyOnly), InputError);
}

}  // namespace
}  // namespace meshgrasp
