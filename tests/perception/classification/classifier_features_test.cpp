// The classifier's feature set and feature rows (classifier_features.h) on hand-made crops.
#include "perception/classification/classifier_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// HOG of a 64 x 64 crop: 7 x 7 blocks of 2 x 2 cells x 9 bins; of a 32 x 32 context crop 3 x 3.
constexpr int kHog = 7 * 7 * 36, kContextHog = 3 * 3 * 36;
// Soft bins: size 12 + 12 + 8 x 8, extents 3 x 12 + 8 x 8, height 12 + 8 x 8.
constexpr int kSize = 12 + 12 + 64, kExtents = 36 + 64, kHeight = 12 + 64;

// A crop with everything the default features need: a gradient, its inverse as relief, their
// 32 x 32 subsamples as context, and a size, extents and height.
LabelledCrop FullCrop() {
  LabelledCrop crop;
  crop.gray.resize(kCropSize * kCropSize);
  for (int v = 0; v < kCropSize; ++v) {
    for (int u = 0; u < kCropSize; ++u) crop.gray[v * kCropSize + u] = (u * 4 + v * 2) % 256;
  }
  crop.depth = crop.gray;
  for (std::uint8_t& value : crop.depth) value = static_cast<std::uint8_t>(255 - value);
  crop.context_gray.assign(kContextSize * kContextSize, 0);
  crop.context_depth.assign(kContextSize * kContextSize, 0);
  for (int i = 0; i < kContextSize * kContextSize; ++i) {
    crop.context_gray[i] = static_cast<std::uint8_t>(i % 251);
    crop.context_depth[i] = static_cast<std::uint8_t>((i * 7) % 253);
  }
  crop.width_m = 0.07;
  crop.height_m = 0.12;
  crop.extents_m = {0.12, 0.066, 0.02};
  crop.extents_known = true;
  crop.top_height_m = 0.122;
  return crop;
}

double Sum(const std::vector<float>& row, int begin, int count) {
  return std::accumulate(row.begin() + begin, row.begin() + begin + count, 0.0);
}

TEST(ClassifierFeaturesTest, PaperAndDefaultFeatureSets) {
  const ClassifierFeatures all;
  EXPECT_TRUE(all.depth && all.size && all.context && all.extents && all.height);
  EXPECT_EQ(all.Describe(), "hog-grey+depth+context+size+extents+height");
  const ClassifierFeatures paper = ClassifierFeatures::Paper();
  EXPECT_FALSE(paper.depth || paper.size || paper.context || paper.extents || paper.height);
  EXPECT_EQ(paper.Describe(), "hog-grey");
  EXPECT_NE(paper, all);
  ClassifierFeatures some = paper;
  some.size = some.height = true;
  EXPECT_EQ(some.Describe(), "hog-grey+size+height");
  EXPECT_EQ(FeatureRowSize(paper), kHog);
  EXPECT_EQ(FeatureRowSize(all), 2 * kHog + 2 * kContextHog + kSize + kExtents + kHeight);
  ClassifierFeatures context_grey = paper;
  context_grey.context = true;  // without depth: the grey context crop only
  EXPECT_EQ(FeatureRowSize(context_grey), kHog + kContextHog);
}

// The model file's field names, in its order; only the two later flags may be absent.
TEST(ClassifierFeaturesTest, ModelFileFields) {
  const auto& fields = ClassifierFeatureFields();
  std::vector<std::string> names;
  for (const ClassifierFeatureField& field : fields) names.push_back(field.name);
  EXPECT_EQ(names, (std::vector<std::string>{"use_depth", "use_size", "use_context", "use_extents",
                                             "use_height"}));
  ClassifierFeatures features = ClassifierFeatures::Paper();
  for (const ClassifierFeatureField& field : fields) {
    EXPECT_EQ(field.absent_means_off,
              std::string(field.name) == "use_extents" || std::string(field.name) == "use_height");
    features.*field.flag = true;
  }
  EXPECT_EQ(features, ClassifierFeatures{});  // the table covers every flag
}

TEST(ClassifierFeaturesTest, RowHasTheAnnouncedSizeAndSoftBinsSumToTheWeight) {
  const LabelledCrop crop = FullCrop();
  ClassifierFeatures features;
  features.size_weight = 2.5;
  const std::vector<float> row = ComputeFeatureRow(features, crop);
  ASSERT_EQ(static_cast<int>(row.size()), FeatureRowSize(features));
  // Each soft-bin block (one value, or two together) splits a unit weight, scaled by size_weight:
  // the size's three blocks, the extents' four, the height's two.
  const int size_at = 2 * kHog + 2 * kContextHog;
  EXPECT_NEAR(Sum(row, size_at, 12), 2.5, 1e-5);
  EXPECT_NEAR(Sum(row, size_at + 24, 64), 2.5, 1e-5);
  EXPECT_NEAR(Sum(row, size_at, kSize), 3 * 2.5, 1e-5);
  EXPECT_NEAR(Sum(row, size_at + kSize, kExtents), 4 * 2.5, 1e-5);
  EXPECT_NEAR(Sum(row, size_at + kSize + kExtents, kHeight), 2 * 2.5, 1e-4);
  // The grey HOG comes first and is the paper's row.
  const std::vector<float> paper = ComputeFeatureRow(ClassifierFeatures::Paper(), crop);
  EXPECT_TRUE(std::equal(paper.begin(), paper.end(), row.begin()));
  // No support plane: the height bins are all 0.
  LabelledCrop no_plane = crop;
  no_plane.top_height_m = std::nan("");
  EXPECT_EQ(Sum(ComputeFeatureRow(features, no_plane), size_at + kSize + kExtents, kHeight), 0.0);
}

// Soft bins move smoothly: a slightly wider box moves a little weight to the next bin.
TEST(ClassifierFeaturesTest, SizeBinsVarySmoothly) {
  ClassifierFeatures features = ClassifierFeatures::Paper();
  features.size = true;
  LabelledCrop crop = FullCrop();
  const std::vector<float> a = ComputeFeatureRow(features, crop);
  crop.width_m *= 1.01;
  const std::vector<float> b = ComputeFeatureRow(features, crop);
  double change = 0.0;
  for (size_t i = kHog; i < a.size(); ++i) change += std::abs(a[i] - b[i]);
  EXPECT_GT(change, 0.0);
  EXPECT_LT(change, 0.3 * features.size_weight);
}

TEST(ClassifierFeaturesTest, MissingInputsAreRefusedByName) {
  const ClassifierFeatures features;
  const auto expect_field = [&](const LabelledCrop& crop, const std::string& field) {
    try {
      ComputeFeatureRow(features, crop);
      FAIL() << field;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
  };
  LabelledCrop crop = FullCrop();
  crop.depth.clear();
  expect_field(crop, "depth crop");
  crop = FullCrop();
  crop.context_depth.clear();
  expect_field(crop, "context crop");
  crop = FullCrop();
  crop.width_m = 0.0;
  expect_field(crop, "box size");
  crop = FullCrop();
  crop.extents_known = false;
  expect_field(crop, "segment extents");
  // The paper's features need the grey crop only.
  LabelledCrop grey;
  grey.gray = FullCrop().gray;
  EXPECT_EQ(static_cast<int>(ComputeFeatureRow(ClassifierFeatures::Paper(), grey).size()), kHog);
}

TEST(ClassifierFeaturesTest, SizeWeightMustBePositive) {
  ClassifierFeatures features;
  EXPECT_NO_THROW(features.Validate());
  features.size_weight = 0.0;
  try {
    features.Validate();
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "ClassifierFeatures.size_weight");
  }
}

}  // namespace
}  // namespace meshgrasp
