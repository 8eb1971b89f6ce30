#include "perception/hog_svm_classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "perception/error.h"
#include "perception/random.h"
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
      if (class_id == 2 && std::abs(u - cx) < size * 0.35 && std::abs(v - cy) < size * 1.4) value += 120;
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
  options.use_depth = false;
  return options;
}();

TEST(HogSvmClassifierTest, SeparatesHandMadeClasses) {
  const HogSvmClassifier classifier = HogSvmClassifier::Train(MakeCrops(60, 1), kIds, kNames, kGreyOnly);
  const ClassifierEvaluation evaluation = classifier.Evaluate(MakeCrops(30, 2));
  for (const ClassAccuracy& c : evaluation.classes) {
    EXPECT_GE(c.Accuracy(), 0.95) << c.name;
    EXPECT_EQ(c.samples, 30);
  }
  int total = 0;
  for (const auto& row : evaluation.confusion) for (int n : row) total += n;
  EXPECT_EQ(total, 90);
}

TEST(HogSvmClassifierTest, SaveLoadGivesTheSamePredictions) {
  testing::TempDir dir;
  const HogSvmClassifier classifier = HogSvmClassifier::Train(MakeCrops(40, 3), kIds, kNames, kGreyOnly);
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

// With depth crops (here: the grey image's inverse stands in for relief), the features double
// and the mode survives saving; a crop without depth is refused by such a model.
TEST(HogSvmClassifierTest, DepthVariantRoundTripsAndNeedsDepth) {
  testing::TempDir dir;
  std::vector<LabelledCrop> crops = MakeCrops(30, 9);
  for (LabelledCrop& crop : crops) {
    crop.depth = crop.gray;
    for (std::uint8_t& value : crop.depth) value = static_cast<std::uint8_t>(255 - value);
  }
  const HogSvmClassifier classifier = HogSvmClassifier::Train(crops, kIds, kNames);
  EXPECT_TRUE(classifier.uses_depth());
  classifier.Save(dir.File("model.yml"));
  const HogSvmClassifier loaded = HogSvmClassifier::Load(dir.File("model.yml"));
  EXPECT_TRUE(loaded.uses_depth());
  EXPECT_EQ(loaded.ClassifyCrop(crops[0].gray, crops[0].depth).class_id,
            classifier.ClassifyCrop(crops[0].gray, crops[0].depth).class_id);
  EXPECT_THROW(loaded.ClassifyCrop(crops[0].gray, {}), InputError);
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
  const HogSvmClassifier classifier = HogSvmClassifier::Train(MakeCrops(20, 5), kIds, kNames, kGreyOnly);
  classifier.Save(dir.File("model.yml"));
  std::ifstream in(dir.File("model.yml"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expect_refused(dir.Write("truncated.yml", text.substr(0, text.size() / 2)));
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
  crops.erase(std::remove_if(crops.begin(), crops.end(), [](const auto& c) { return c.class_id == 2; }),
              crops.end());
  EXPECT_THROW(HogSvmClassifier::Train(crops, kIds, kNames, kGreyOnly), InputError);
}

}  // namespace
}  // namespace meshgrasp
