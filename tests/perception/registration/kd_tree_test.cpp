#include "perception/registration/kd_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "perception/core/random.h"

namespace meshgrasp {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Random points in a 10 cm cube, every 50th one non-finite.
std::vector<Eigen::Vector3f> RandomPoints(int count, std::uint64_t seed) {
  Random random(seed);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < count; ++i) {
    points.emplace_back(random.Uniform(0.0, 0.1), random.Uniform(0.0, 0.1),
                        random.Uniform(0.0, 0.1));
    if (i % 50 == 7) points.back().y() = kNaN;
  }
  return points;
}

// The reference: every finite point (of `indices`, if given) by distance, ties by index.
std::vector<std::pair<float, int>> BruteForce(const std::vector<Eigen::Vector3f>& points,
                                              const Eigen::Vector3f& q,
                                              const std::vector<int>* indices = nullptr) {
  std::vector<std::pair<float, int>> out;
  const size_t count = indices != nullptr ? indices->size() : points.size();
  for (size_t k = 0; k < count; ++k) {
    const int i = indices != nullptr ? (*indices)[k] : static_cast<int>(k);
    if (!points[i].allFinite()) continue;
    const Eigen::Vector3f d = points[i] - q;
    out.push_back({d.x() * d.x() + d.y() * d.y() + d.z() * d.z(), i});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Exact search: the tree's answers are the brute-force ones (distances to float rounding), on
// queries inside and outside the cloud.
TEST(PointKdTreeTest, QueriesMatchBruteForce) {
  const std::vector<Eigen::Vector3f> points = RandomPoints(2000, 1);
  PointKdTree tree;
  tree.Build(points);
  EXPECT_EQ(tree.size(), 2000 - 40);  // the 40 non-finite points are left out
  Random random(2);
  std::vector<int> indices;
  std::vector<float> squared;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3f q(random.Uniform(-0.02, 0.12), random.Uniform(-0.02, 0.12),
                            random.Uniform(-0.02, 0.12));
    const std::vector<std::pair<float, int>> truth = BruteForce(points, q);
    int nearest = -1;
    float nearest_squared = 0.0f;
    ASSERT_TRUE(tree.Nearest(q, &nearest, &nearest_squared));
    EXPECT_FLOAT_EQ(nearest_squared, truth[0].first);
    EXPECT_EQ(nearest, truth[0].second);  // random floats: no ties in practice

    ASSERT_EQ(tree.KNearest(q, 5, &indices, &squared), 5);
    for (int k = 0; k < 5; ++k) {
      EXPECT_FLOAT_EQ(squared[k], truth[k].first) << k;
      EXPECT_EQ(indices[k], truth[k].second) << k;
    }

    const double radius = 0.015;
    const int found = tree.Radius(q, radius, &indices, &squared);
    std::vector<int> expected;
    for (const auto& [d, i] : truth) {
      if (d <= static_cast<float>(radius * radius)) expected.push_back(i);
    }
    ASSERT_EQ(found, static_cast<int>(expected.size()));
    std::vector<int> sorted = indices;
    std::sort(sorted.begin(), sorted.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(sorted, expected);
    ASSERT_EQ(squared.size(), indices.size());
    for (size_t k = 0; k < indices.size(); ++k) {
      EXPECT_FLOAT_EQ(squared[k], (points[indices[k]] - q).squaredNorm());
    }
  }
}

TEST(PointKdTreeTest, IndicesSelectTheBuiltPoints) {
  const std::vector<Eigen::Vector3f> points = RandomPoints(500, 3);
  std::vector<int> every_third;
  for (int i = 0; i < 500; i += 3) every_third.push_back(i);
  PointKdTree tree;
  tree.Build(points, &every_third);
  const Eigen::Vector3f q(0.05f, 0.05f, 0.05f);
  const std::vector<std::pair<float, int>> truth = BruteForce(points, q, &every_third);
  EXPECT_EQ(tree.size(), static_cast<int>(truth.size()));
  int nearest = -1;
  float squared = 0.0f;
  ASSERT_TRUE(tree.Nearest(q, &nearest, &squared));
  EXPECT_EQ(nearest, truth[0].second);
  EXPECT_EQ(nearest % 3, 0);
}

TEST(PointKdTreeTest, EmptyTreesAndNonFiniteQueriesFindNothing) {
  PointKdTree empty;
  empty.Build({});
  std::vector<int> indices = {1};
  std::vector<float> squared = {1.0f};
  int index = 7;
  float distance = 3.0f;
  EXPECT_FALSE(empty.Nearest(Eigen::Vector3f::Zero(), &index, &distance));
  EXPECT_EQ(index, 7);
  EXPECT_EQ(empty.KNearest(Eigen::Vector3f::Zero(), 3, &indices, &squared), 0);
  EXPECT_TRUE(indices.empty());

  PointKdTree tree;
  tree.Build(RandomPoints(100, 4));
  const Eigen::Vector3f nan_query(kNaN, 0.0f, 0.0f);
  EXPECT_FALSE(tree.Nearest(nan_query, &index, &distance));
  EXPECT_EQ(tree.KNearest(nan_query, 3, &indices, &squared), 0);
  EXPECT_EQ(tree.Radius(nan_query, 0.05, &indices, &squared), 0);
  EXPECT_EQ(tree.Radius(Eigen::Vector3f::Zero(), -1.0, &indices, nullptr), 0);
  // More neighbours asked for than there are points: all of them.
  EXPECT_EQ(tree.KNearest(Eigen::Vector3f::Zero(), 500, &indices, &squared), tree.size());
  EXPECT_TRUE(std::is_sorted(squared.begin(), squared.end()));
}

// CloudKdTree indexes the finite points only (a NaN normal counts as non-finite) and answers in
// the original cloud's indices.
TEST(CloudKdTreeTest, AnswersInTheOriginalIndicesOfFinitePoints) {
  PointCloud cloud;
  for (int i = 0; i < 10; ++i) {
    cloud.points.emplace_back(0.01 * i, 0.0, 0.5);
    cloud.normals.emplace_back(0.0, 0.0, -1.0);
  }
  cloud.points[2].x() = std::numeric_limits<double>::quiet_NaN();
  cloud.normals[5].z() = std::numeric_limits<double>::quiet_NaN();
  const CloudKdTree tree(cloud);
  EXPECT_EQ(tree.size(), 8);
  EXPECT_TRUE(tree.has_normals());
  EXPECT_EQ(tree.kept(), (std::vector<int>{0, 1, 3, 4, 6, 7, 8, 9}));
  int index = -1;
  double squared = 0.0;
  ASSERT_TRUE(tree.Nearest({0.051, 0.0, 0.5}, &index, &squared));  // 5 is left out: 6 is nearest
  EXPECT_EQ(index, 6);
  EXPECT_NEAR(squared, 0.009 * 0.009, 1e-9);  // float coordinates: ~1e-9 m^2 of rounding
  std::vector<int> near;
  EXPECT_EQ(tree.RadiusSearch({0.02, 0.0, 0.5}, 0.0105, &near), 2);  // 1 and 3; 2 is NaN
  std::sort(near.begin(), near.end());
  EXPECT_EQ(near, (std::vector<int>{1, 3}));
  EXPECT_FALSE(tree.Nearest({NAN, 0.0, 0.5}, &index, &squared));
  EXPECT_EQ(tree.RadiusSearch({NAN, 0.0, 0.5}, 0.1, &near), 0);
  EXPECT_TRUE(near.empty());
}

}  // namespace
}  // namespace meshgrasp
