#include "perception/registration/fpfh_features.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "perception/core/error.h"
#include "perception/model/mesh_primitives.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {
namespace {

// A box and a small block 2 cm beside it: corners, edges and faces give varied histograms.
PointCloud VariedModel() {
  LabelledMesh mesh = GridBox({0.08, 0.05, 0.12}, {0.0, 0.0, 0.06}, 0.01);
  mesh.Append(GridBox({0.02, 0.02, 0.05}, {0.07, 0.0, 0.08}, 0.01));
  return SampleModelCloud(mesh.mesh, CloudOptions(), 20000, 9);
}

TEST(FpfhFeaturesTest, DescriptorsAreInvariantToARigidTransform) {
  const PointCloud model = VariedModel();
  ASSERT_GT(model.size(), 500u);
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.linear() =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.8, 0.5).normalized()).toRotationMatrix();
  X_CM.translation() = Eigen::Vector3d(0.1, -0.05, 0.7);
  PointCloud moved;
  for (size_t i = 0; i < model.size(); ++i) {
    moved.points.push_back(X_CM * model.points[i]);
    moved.normals.push_back(X_CM.linear() * model.normals[i]);
  }
  const FpfhOptions options;
  const std::vector<FpfhDescriptor> a = ComputeFpfh(model, options);
  const std::vector<FpfhDescriptor> b = ComputeFpfh(moved, options);
  ASSERT_EQ(a.size(), model.size());
  ASSERT_EQ(b.size(), model.size());
  int non_zero = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].allFinite()) << i;
    ASSERT_TRUE(b[i].allFinite()) << i;
    if (a[i].isZero()) continue;
    ++non_zero;
    // FPFH depends only on distances and angles between points and normals; only float
    // rounding of the moved coordinates differs (neighbourhoods at the radius boundary may
    // gain or lose a point), so 0.99 leaves room for that.
    EXPECT_GT(CosineSimilarity(a[i], b[i]), 0.99) << i;
  }
  EXPECT_EQ(non_zero, static_cast<int>(a.size()));  // every model point has neighbours
  // Histograms are percentages: each of the three 11-bin sub-histograms sums to 100.
  EXPECT_NEAR(a[0].sum(), 300.0, 1e-2);
}

TEST(FpfhFeaturesTest, DistinctGeometryGivesDistinctDescriptors) {
  const PointCloud model = VariedModel();
  const std::vector<FpfhDescriptor> features = ComputeFpfh(model, FpfhOptions());
  // A face centre against a box corner: (0, 0.025, 0.06) is mid-face, (-0.04, -0.025, 0) a corner.
  const auto closest = [&model](const Eigen::Vector3d& p) {
    size_t best = 0;
    for (size_t i = 0; i < model.size(); ++i) {
      if ((model.points[i] - p).squaredNorm() < (model.points[best] - p).squaredNorm()) best = i;
    }
    return best;
  };
  const size_t face = closest({-0.02, 0.025, 0.04});
  const size_t corner = closest({-0.04, -0.025, 0.0});
  EXPECT_LT(CosineSimilarity(features[face], features[corner]), 0.95);
  EXPECT_NEAR(CosineSimilarity(features[face], features[face]), 1.0, 1e-12);
}

TEST(FpfhFeaturesTest, IsolatedAndNonFinitePointsGetZeroDescriptors) {
  PointCloud cloud = VariedModel();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cloud.points.emplace_back(1.0, 1.0, 1.0);  // far from everything
  cloud.normals.emplace_back(0.0, 0.0, 1.0);
  cloud.points.emplace_back(nan, 0.0, 0.0);
  cloud.normals.emplace_back(0.0, 0.0, 1.0);
  cloud.points.emplace_back(0.0, 0.0, 0.0);
  cloud.normals.emplace_back(nan, 0.0, 1.0);
  const std::vector<FpfhDescriptor> features = ComputeFpfh(cloud, FpfhOptions());
  ASSERT_EQ(features.size(), cloud.size());
  for (const FpfhDescriptor& f : features) ASSERT_TRUE(f.allFinite());
  const size_t n = cloud.size();
  EXPECT_TRUE(features[n - 3].isZero());
  EXPECT_TRUE(features[n - 2].isZero());
  EXPECT_TRUE(features[n - 1].isZero());
  EXPECT_EQ(CosineSimilarity(features[n - 3], features[0]), 0.0);
}

TEST(FpfhFeaturesTest, InputsAreChecked) {
  PointCloud no_normals;
  no_normals.points = {{0, 0, 0}, {0.01, 0, 0}};
  EXPECT_THROW(ComputeFpfh(no_normals, FpfhOptions()), InputError);
  FpfhOptions options;
  options.feature_radius_m = 0.0;
  try {
    options.Validate();
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "FpfhOptions.feature_radius_m");
  }
  EXPECT_TRUE(ComputeFpfh(PointCloud(), FpfhOptions()).empty());
}

// Exact FPFH whatever is asked for: every point's SPFH from every neighbour.
FpfhOptions ExactOptions() {
  FpfhOptions options;
  options.spfh_points = 0;
  options.spfh_neighbours = 0;
  return options;
}

// Indices 0, k, 2k, ... below n.
std::vector<int> EveryKth(size_t n, int k) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(n); i += k) out.push_back(i);
  return out;
}

// ComputeFpfhAt, exact form: the requested points get ComputeFpfh's descriptors (their
// neighbourhoods still reach into the whole cloud); the rest stay zero.
TEST(FpfhFeaturesTest, ExactDescriptorsAtRequestedPointsMatchTheWholeCloud) {
  const PointCloud model = VariedModel();
  const FpfhOptions options = ExactOptions();
  const std::vector<FpfhDescriptor> all = ComputeFpfh(model, options);
  const std::vector<int> at = EveryKth(model.size(), 7);
  const std::vector<FpfhDescriptor> some = ComputeFpfhAt(model, options, &at);
  ASSERT_EQ(some.size(), model.size());
  for (size_t i = 0; i < model.size(); ++i) {
    if (i % 7 == 0) {
      EXPECT_LT((some[i] - all[i]).cwiseAbs().maxCoeff(), 1e-3f) << i;
    } else {
      EXPECT_TRUE(some[i].isZero()) << i;
    }
  }
}

// ComputeFpfhAt, sampled form (the default on a cloud larger than spfh_points): the SPFH of the
// requested points and strided others, spfh_points in all, and each descriptor weights its
// neighbours among them. Requested at a sixth of the points, with SPFH at a fifth, they still
// resemble the exact ones: median cosine above 0.98, tenth percentile above 0.95 (the test
// prints the figures).
TEST(FpfhFeaturesTest, SampledDescriptorsResembleTheExactOnes) {
  const PointCloud model = VariedModel();
  const FpfhOptions exact_options = ExactOptions();
  const std::vector<FpfhDescriptor> exact = ComputeFpfh(model, exact_options);
  const std::vector<int> at = EveryKth(model.size(), 6);
  FpfhOptions sampled_options;
  sampled_options.spfh_points = static_cast<int>(model.size() / 5);
  sampled_options.spfh_neighbours = 0;  // the sample alone (CappedNeighbours... adds the cap)
  ASSERT_LT(sampled_options.spfh_points, static_cast<int>(model.size()));
  const std::vector<FpfhDescriptor> sampled = ComputeFpfhAt(model, sampled_options, &at);
  std::vector<double> similarity;
  for (size_t i = 0; i < model.size(); ++i) {
    if (i % 6 != 0) {
      EXPECT_TRUE(sampled[i].isZero()) << i;
      continue;
    }
    ASSERT_TRUE(sampled[i].allFinite()) << i;
    ASSERT_FALSE(sampled[i].isZero()) << i;
    EXPECT_NEAR(sampled[i].sum(), 300.0, 1e-2) << i;  // three sub-histograms of 100 each
    similarity.push_back(CosineSimilarity(sampled[i], exact[i]));
  }
  std::sort(similarity.begin(), similarity.end());
  const double median = similarity[similarity.size() / 2];
  const double tenth = similarity[similarity.size() / 10];
  std::printf("  sampled vs exact FPFH at 1/6 of %zu points: cosine median %.3f, 10th pct %.3f\n",
              model.size(), median, tenth);
  EXPECT_GT(median, 0.98);
  EXPECT_GT(tenth, 0.95);
}

// FpfhOptions::spfh_neighbours: each SPFH from an evenly strided share of at most that many
// neighbours, at every point of the cloud (spfh_points 0) or at the sample (the pipeline's
// default), still resembles the exact descriptor, and keeps its three sub-histograms' sums.
TEST(FpfhFeaturesTest, CappedNeighboursResembleTheExactOnes) {
  const PointCloud model = VariedModel();
  const FpfhOptions exact_options = ExactOptions();
  const std::vector<FpfhDescriptor> exact = ComputeFpfh(model, exact_options);
  const std::vector<int> at = EveryKth(model.size(), 6);
  for (const int spfh_points : {0, static_cast<int>(model.size() / 5)}) {
    for (const int cap : {16, 24, 32}) {
      FpfhOptions capped = exact_options;
      capped.spfh_points = spfh_points;
      capped.spfh_neighbours = cap;
      const std::vector<FpfhDescriptor> thinned = ComputeFpfhAt(model, capped, &at);
      std::vector<double> similarity;
      for (int i : at) {
        ASSERT_FALSE(thinned[i].isZero()) << i;
        EXPECT_NEAR(thinned[i].sum(), 300.0, 1e-2) << i;
        similarity.push_back(CosineSimilarity(thinned[i], exact[i]));
      }
      std::sort(similarity.begin(), similarity.end());
      const double median = similarity[similarity.size() / 2];
      const double tenth = similarity[similarity.size() / 10];
      std::printf(
          "  SPFH at %d points (0 = all), at most %d neighbours: cosine median %.3f, "
          "10th pct %.3f\n",
          spfh_points, cap, median, tenth);
      if (cap == 32) {
        EXPECT_GT(median, 0.98);
        EXPECT_GT(tenth, 0.95);
      }
    }
  }
  FpfhOptions bad;
  bad.spfh_neighbours = 1;
  EXPECT_THROW(bad.Validate(), InputError);
}

TEST(FpfhFeaturesTest, RequestedPointsOutsideTheCloudAreRefused) {
  const PointCloud model = VariedModel();
  const std::vector<int> outside = {0, static_cast<int>(model.size())};
  for (const int sampled : {0, 100}) {
    FpfhOptions options;
    options.spfh_points = sampled;
    options.spfh_neighbours = sampled == 0 ? 0 : 32;  // the exact form, then the sampled one
    EXPECT_THROW(ComputeFpfhAt(model, options, &outside), InputError) << sampled;
  }
}

// 500 points of a scene-like partial view: one descriptor per point, each a histogram (three
// sub-histograms of 11 bins, each summing to 100 as PCL normalises them) or zero.
TEST(FpfhFeaturesTest, DescriptorsOfAPartialViewAreHistograms) {
  const PointCloud model = VariedModel();
  PointCloud view;  // the side facing -y and -x: a partial view as a camera would see it
  for (size_t i = 0; i < model.size() && view.size() < 500; ++i) {
    if (model.normals[i].dot(Eigen::Vector3d(-1, -1, 0.3).normalized()) > 0.0) {
      view.points.push_back(model.points[i]);
      view.normals.push_back(model.normals[i]);
    }
  }
  ASSERT_EQ(view.size(), 500u);
  const std::vector<FpfhDescriptor> features = ComputeFpfh(view, FpfhOptions());
  ASSERT_EQ(features.size(), view.size());
  int zero = 0;
  for (const FpfhDescriptor& f : features) {
    if (f.isZero()) {
      ++zero;
      continue;
    }
    EXPECT_GE(f.minCoeff(), 0.0f);
    for (int part = 0; part < 3; ++part) EXPECT_NEAR(f.segment<11>(11 * part).sum(), 100.0f, 1e-2f);
  }
  EXPECT_LT(zero, 5);  // a 25 mm neighbourhood of a dense view is never empty but at stray points
}

}  // namespace
}  // namespace meshgrasp
