// Linear SVMs (linear_svm.h) on hand-made, linearly separable points.
#include "perception/classification/linear_svm.h"

#include <gtest/gtest.h>

#include "perception/core/error.h"
#include "perception/core/random.h"

namespace meshgrasp {
namespace {

// Points in 3D around (+1, +1, 0) (positive) and (-1, -1, 0) (negative), spread 0.3: separable
// by the plane x + y = 0 with a wide margin.
FeatureMatrix TwoClusters(int per_side, std::vector<bool>* positive) {
  Random random(4);
  FeatureMatrix features;
  positive->clear();
  for (int i = 0; i < 2 * per_side; ++i) {
    const bool is_positive = i % 2 == 0;
    const float centre = is_positive ? 1.0f : -1.0f;
    features.AppendRow({centre + static_cast<float>(0.3 * random.Normal()),
                        centre + static_cast<float>(0.3 * random.Normal()),
                        static_cast<float>(0.3 * random.Normal())});
    positive->push_back(is_positive);
  }
  return features;
}

TEST(LinearSvmTest, SeparatesTwoClustersWithTheRightSign) {
  std::vector<bool> positive;
  const FeatureMatrix features = TwoClusters(40, &positive);
  EXPECT_EQ(features.rows, 80);
  EXPECT_EQ(features.columns, 3);
  LinearSvmOptions options;
  options.c = 10.0;
  const LinearSvm svm = TrainLinearSvm(features, positive, options);
  ASSERT_EQ(svm.weights.size(), 3u);
  for (int i = 0; i < features.rows; ++i) {
    const std::vector<float> x(features.values.begin() + 3 * i,
                               features.values.begin() + 3 * i + 3);
    EXPECT_EQ(svm.Score(x) > 0.0, static_cast<bool>(positive[i])) << i;
  }
  // The hyperplane is about x + y = 0: the third coordinate hardly counts.
  EXPECT_GT(svm.weights[0], 0.0f);
  EXPECT_GT(svm.weights[1], 0.0f);
  EXPECT_LT(std::abs(svm.weights[2]), 0.5 * std::min(svm.weights[0], svm.weights[1]));
  EXPECT_GT(svm.Score({2.0f, 2.0f, 0.0f}), 1.0);
  EXPECT_LT(svm.Score({-2.0f, -2.0f, 0.0f}), -1.0);
}

// The score is the decision function w . x - rho, whatever the labels' order.
TEST(LinearSvmTest, ScoreIsWeightsDotXMinusRho) {
  LinearSvm svm;
  svm.weights = {1.0f, -2.0f, 0.5f};
  svm.rho = 0.25;
  EXPECT_DOUBLE_EQ(svm.Score({2.0f, 1.0f, 4.0f}), 2.0 - 2.0 + 2.0 - 0.25);
  std::vector<bool> positive;
  const FeatureMatrix features = TwoClusters(20, &positive);
  std::vector<bool> flipped;
  for (const bool p : positive) flipped.push_back(!p);
  const LinearSvm a = TrainLinearSvm(features, positive, {});
  const LinearSvm b = TrainLinearSvm(features, flipped, {});
  // The same optimum from either side, to the solver's tolerance.
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(a.weights[k], -b.weights[k], 0.02);
  EXPECT_NEAR(a.rho, -b.rho, 0.02);
}

// Balanced classes: with few positives, weighting both sides equally moves the hyperplane
// towards the many negatives, so a point between the clusters scores higher.
TEST(LinearSvmTest, BalancedClassesFavourTheFewPositives) {
  Random random(9);
  FeatureMatrix features;
  std::vector<bool> positive;
  for (int i = 0; i < 60; ++i) {
    const bool is_positive = i < 6;
    const float centre = is_positive ? 0.5f : -0.5f;
    features.AppendRow({centre + static_cast<float>(0.4 * random.Normal())});
    positive.push_back(is_positive);
  }
  LinearSvmOptions options;
  const LinearSvm plain = TrainLinearSvm(features, positive, options);
  options.balance_classes = true;
  const LinearSvm balanced = TrainLinearSvm(features, positive, options);
  EXPECT_GT(balanced.Score({0.0f}), plain.Score({0.0f}));
}

TEST(LinearSvmTest, OptionsAndRowsAreChecked) {
  const auto expect_field = [](const LinearSvmOptions& options, const std::string& field) {
    try {
      options.Validate();
      FAIL() << field;
    } catch (const InputError& error) {
      EXPECT_EQ(error.field(), field) << error.what();
    }
  };
  EXPECT_NO_THROW(LinearSvmOptions{}.Validate());
  LinearSvmOptions options;
  options.c = 0.0;
  expect_field(options, "LinearSvmOptions.c");
  options = {};
  options.max_iterations = 0;
  expect_field(options, "LinearSvmOptions.max_iterations");
  options = {};
  options.epsilon = -1.0;
  expect_field(options, "LinearSvmOptions.epsilon");
  // Rows of another length, and a training set with one side only, are internal errors.
  FeatureMatrix features;
  features.AppendRow({1.0f, 2.0f});
  EXPECT_THROW(features.AppendRow({1.0f}), InternalError);
  features.AppendRow({2.0f, 3.0f});
  EXPECT_THROW(TrainLinearSvm(features, {true, true}, {}), InternalError);
  EXPECT_THROW(LinearSvm{}.Score({1.0f}), InternalError);
}

}  // namespace
}  // namespace meshgrasp
