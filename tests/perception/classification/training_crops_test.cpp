// The paper's classifier trained on a small generated dataset: HOG + linear SVMs over the five
// classes and background, held-out scenes.
#include "perception/classification/training_crops.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <tuple>

#include "perception/classification/crop_selection.h"
#include "perception/classification/hog_svm_classifier.h"
#include "sim/dataset/dataset_generation.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

TEST(ClassifierTrainingTest, SeparatesTheFiveClassesAndBackground) {
  testing::TempDir dir;
  const ObjectLibrary library = LoadDefaultObjectLibrary();
  sim::DatasetOptions options;
  options.out = dir.File("data");
  options.scenes = 60;
  options.views_per_scene = 3;
  options.seed = 8;
  sim::GenerateDataset(library, options);
  const TrainingCrops data = LoadTrainingCrops(options.out, TrainingCropOptions{});
  std::vector<LabelledCrop> train, test;
  SplitByScene(data.crops, 0.33, 2, &train, &test);
  std::vector<int> ids{0};
  std::vector<std::string> names{"background"};
  for (const ObjectModel& model : library.objects()) {
    ids.push_back(model.class_id);
    names.push_back(model.name);
  }
  const HogSvmClassifier classifier = HogSvmClassifier::Train(train, ids, names);
  const ClassifierEvaluation evaluation = classifier.Evaluate(test);
  for (const ClassAccuracy& c : evaluation.classes) {
    std::printf("[ figures  ] %-10s %3d held-out crops, accuracy %.1f%%\n", c.name.c_str(),
                c.samples, 100.0 * c.Accuracy());
  }
  std::printf("[ figures  ] overall %.1f%% on %zu held-out crops (%zu training)\n",
              100.0 * evaluation.overall_accuracy, test.size(), train.size());
  // A small dataset (60 scenes, ~600 crops) with the default features. The gates leave margin
  // below what it measures (per class, a few crops), and sit far above chance (1/6) and always
  // answering the most common class (~35%), so a broken feature, label or split fails them.
  EXPECT_GE(evaluation.overall_accuracy, 0.84);
  for (const ClassAccuracy& c : evaluation.classes) {
    if (c.samples >= 5) {
      EXPECT_GE(c.Accuracy(), 0.55) << c.name;
    }
  }

  // Per object: each object of each held-out image once, by its crop of largest share, and every
  // background crop.
  int unknown = -1;
  const std::vector<LabelledCrop> objects = PerObjectCrops(test, &unknown);
  EXPECT_EQ(unknown, 0);  // datagen gives every object crop its object
  std::set<std::tuple<std::string, int, int>> seen;
  size_t background = 0;
  for (const LabelledCrop& crop : objects) {
    if (crop.class_id == 0) {
      ++background;
      continue;
    }
    ASSERT_GE(crop.object_index, 0);
    EXPECT_GT(crop.object_share, 0.0);
    EXPECT_LE(crop.object_share, 1.0);
    EXPECT_TRUE(seen.insert({crop.scene, crop.image, crop.object_index}).second) << crop.name;
    for (const LabelledCrop& other : test) {
      if (other.scene == crop.scene && other.image == crop.image &&
          other.object_index == crop.object_index && other.class_id != 0) {
        EXPECT_LE(other.object_share, crop.object_share) << other.name;
      }
    }
  }
  size_t test_background = 0;
  for (const LabelledCrop& crop : test) test_background += crop.class_id == 0;
  EXPECT_EQ(background, test_background);
  EXPECT_GT(seen.size(), 50u);
  const ClassifierEvaluation per_object = classifier.Evaluate(objects);
  std::printf("[ figures  ] per object %.1f%% on %zu samples\n",
              100.0 * per_object.overall_accuracy, objects.size());
}

}  // namespace
}  // namespace meshgrasp
