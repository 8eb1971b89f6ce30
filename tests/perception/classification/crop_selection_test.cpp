// Choosing training and evaluation crops (crop_selection.h) on hand-labelled crop lists.
#include "perception/classification/crop_selection.h"

#include <gtest/gtest.h>

#include <set>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

LabelledCrop Crop(const std::string& scene, int image, int class_id, int object_index,
                  double object_share, const std::string& name) {
  LabelledCrop crop;
  crop.scene = scene;
  crop.image = image;
  crop.class_id = class_id;
  crop.object_index = object_index;
  crop.object_share = object_share;
  crop.name = name;
  return crop;
}

TEST(CropSelectionTest, SplitBySceneKeepsScenesApart) {
  std::vector<LabelledCrop> crops;
  for (int i = 0; i < 90; ++i)
    crops.push_back(Crop("s" + std::to_string(i % 10), 0, i % 3, -1, 0, ""));
  std::vector<LabelledCrop> train, test;
  SplitByScene(crops, 0.33, 1, &train, &test);
  EXPECT_EQ(train.size() + test.size(), crops.size());
  std::set<std::string> train_scenes, test_scenes;
  for (const auto& c : train) train_scenes.insert(c.scene);
  for (const auto& c : test) test_scenes.insert(c.scene);
  EXPECT_EQ(test_scenes.size(), 3u);  // 10 scenes x 0.33
  for (const auto& s : test_scenes) EXPECT_EQ(train_scenes.count(s), 0u) << s;
  // The same seed, the same split; another seed, (here) another one.
  std::vector<LabelledCrop> train2, test2, train3, test3;
  SplitByScene(crops, 0.33, 1, &train2, &test2);
  SplitByScene(crops, 0.33, 2, &train3, &test3);
  std::set<std::string> test_scenes2, test_scenes3;
  for (const auto& c : test2) test_scenes2.insert(c.scene);
  for (const auto& c : test3) test_scenes3.insert(c.scene);
  EXPECT_EQ(test_scenes2, test_scenes);
  EXPECT_NE(test_scenes3, test_scenes);
  EXPECT_THROW(SplitByScene(crops, 1.5, 1, &train, &test), InputError);
  EXPECT_THROW(SplitByScene(crops, 0.0, 1, &train, &test), InputError);
}

// Two scenes: at least one on each side, however small the fraction.
TEST(CropSelectionTest, SplitOfTwoScenesHasBothSides) {
  const std::vector<LabelledCrop> crops{Crop("a", 0, 1, 0, 1.0, "x"), Crop("b", 0, 1, 0, 1.0, "y")};
  std::vector<LabelledCrop> train, test;
  SplitByScene(crops, 0.01, 5, &train, &test);
  EXPECT_EQ(train.size(), 1u);
  EXPECT_EQ(test.size(), 1u);
}

// Per object: each object of each image once, by its crop of largest share; every background
// crop; object crops without an object index left out and counted.
TEST(CropSelectionTest, PerObjectCropsTakeEachObjectsLargestShare) {
  const std::vector<LabelledCrop> crops{
      Crop("s0", 0, 2, 0, 0.30, "cap"),          Crop("s0", 0, 2, 0, 0.65, "body"),
      Crop("s0", 0, 3, 1, 0.90, "other"),        Crop("s0", 1, 2, 0, 0.20, "next image"),
      Crop("s1", 0, 2, 0, 0.50, "next scene"),   Crop("s0", 0, 0, -1, 0.0, "background 1"),
      Crop("s0", 0, 0, -1, 0.0, "background 2"), Crop("s0", 0, 4, -1, 0.0, "old datagen")};
  int unknown = -1;
  const std::vector<LabelledCrop> objects = PerObjectCrops(crops, &unknown);
  EXPECT_EQ(unknown, 1);
  std::vector<std::string> names;
  for (const LabelledCrop& crop : objects) names.push_back(crop.name);
  EXPECT_EQ(names, (std::vector<std::string>{"body", "other", "next image", "next scene",
                                             "background 1", "background 2"}));
  EXPECT_EQ(PerObjectCrops(crops, nullptr).size(), objects.size());
}

}  // namespace
}  // namespace meshgrasp
