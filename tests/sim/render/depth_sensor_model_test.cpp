#include "sim/render/depth_sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "perception/core/error.h"

namespace meshgrasp::sim {
namespace {

CameraIntrinsics Vga() {
  CameraIntrinsics k;
  k.fx_px = k.fy_px = 500.0;
  k.cx_px = 319.5;
  k.cy_px = 239.5;
  return k;
}

TEST(DepthSensorModelTest, NoiseFormulasAgainstHandComputedValues) {
  // sigma_z at 1 m, head-on: 0.0012 + 0.0019 * 0.36 = 0.001884 m.
  EXPECT_NEAR(AxialNoiseSigma(1.0, 0.0), 0.001884, 1e-12);
  // At 0.4 m and 60 deg: 0.0012 + 0.0001/sqrt(0.4) * (pi/3)^2 / (pi/6)^2 = 0.0012 + 0.00063246.
  EXPECT_NEAR(AxialNoiseSigma(0.4, M_PI / 3), 0.0012 + 0.0001 / std::sqrt(0.4) * 4.0, 1e-12);
  EXPECT_NEAR(LateralNoiseSigmaPx(0.0), 0.8, 1e-12);
  EXPECT_NEAR(LateralNoiseSigmaPx(M_PI / 4), 0.8 + 0.035, 1e-12);
}

// A fronto-parallel plane at 1 m: the spread of measured minus true depth is sigma_z(1 m, 0).
// 307k pixels estimate a standard deviation to well under 1%; the tolerance is 20%.
TEST(DepthSensorModelTest, AxialSpreadAtOneMetreMatchesSigmaZ) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  const std::vector<float> clean(n, 1.0f), cos_incidence(n, 1.0f);
  DepthSensorSpec spec;
  spec.max_range_m = 2.0;
  spec.depth_unit_m = 0.0001;
  const std::vector<float> measured =
      ApplyDepthSensorModel(spec, k, clean, cos_incidence, {true, 3});
  double sum = 0.0, sum_sq = 0.0;
  int count = 0;
  for (size_t i = 0; i < n; ++i) {
    if (measured[i] <= 0.0f) continue;
    const double e = measured[i] - 1.0;
    sum += e;
    sum_sq += e * e;
    ++count;
  }
  ASSERT_GT(count, static_cast<int>(0.9 * n));  // only the image border is an "edge"
  const double mean = sum / count;
  const double sigma = std::sqrt(sum_sq / count - mean * mean);
  EXPECT_NEAR(sigma, AxialNoiseSigma(1.0, 0.0), 0.2 * AxialNoiseSigma(1.0, 0.0));
  EXPECT_NEAR(mean, 0.0, 1e-4);
}

TEST(DepthSensorModelTest, OutOfRangeReadsZeroAndValuesAreQuantised) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  std::vector<float> clean(n, 0.5f);
  const std::vector<float> cos_incidence(n, 1.0f);
  for (size_t i = 0; i < n / 2; ++i) clean[i] = 1.5f;  // top half beyond the 1 m range
  DepthSensorSpec spec;                                // 0.2-1.0 m, 1 mm unit
  for (bool noise : {false, true}) {
    const std::vector<float> measured =
        ApplyDepthSensorModel(spec, k, clean, cos_incidence, {noise, 5});
    for (size_t i = 0; i < n / 2; ++i) ASSERT_EQ(measured[i], 0.0f);
    for (size_t i = n / 2; i < n; i += 97) {
      if (measured[i] == 0.0f) continue;
      const double units = measured[i] / spec.depth_unit_m;
      EXPECT_NEAR(units, std::round(units), 1e-3) << i;
    }
    if (!noise) {
      EXPECT_FLOAT_EQ(measured[n - 1], 0.5f);
    }
  }
}

TEST(DepthSensorModelTest, GrazingSurfacesDropOut) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  const std::vector<float> clean(n, 0.6f), grazing(n, std::cos(85.0 * M_PI / 180.0));
  const std::vector<float> measured = ApplyDepthSensorModel({}, k, clean, grazing, {true, 1});
  EXPECT_EQ(std::count(measured.begin(), measured.end(), 0.0f), static_cast<long>(n));
}

// A near box in front of a far wall: the projector, 5 cm to the camera's right (+x), lights the
// scene from the right, so the box casts a shadow on the wall beside its LEFT edge, where the
// wall's projector column u - fx b / z falls behind the box's: fx * b * (1/z_near - 1/z_far) =
// 500 * 0.05 * (1/0.5 - 1/0.8) = 18.75 px wide. Its right edge casts none.
TEST(DepthSensorModelTest, ProjectorShadowBesideDepthEdges) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  std::vector<float> clean(n, 0.8f);
  const std::vector<float> cos_incidence(n, 1.0f);
  for (int v = 200; v < 280; ++v) {
    for (int u = 200; u < 300; ++u) clean[static_cast<size_t>(v) * k.width_px + u] = 0.5f;
  }
  DepthSensorSpec spec;
  spec.lateral_noise_scale = 0.0;
  spec.edge_dropout_probability = 0.0;
  const std::vector<float> measured =
      ApplyDepthSensorModel(spec, k, clean, cos_incidence, {true, 2});
  const int row = 240 * k.width_px;
  int shadowed = 0;
  for (int u = 170; u < 200; ++u) shadowed += measured[row + u] == 0.0f;
  EXPECT_GE(shadowed, 17);
  EXPECT_LE(shadowed, 20);
  for (int u = 300; u < 330; ++u) EXPECT_GT(measured[row + u], 0.0f) << u;
}

TEST(DepthSensorModelTest, SameSeedSameImageOtherSeedOther) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  const std::vector<float> clean(n, 0.7f), cos_incidence(n, 0.9f);
  const auto a = ApplyDepthSensorModel({}, k, clean, cos_incidence, {true, 10});
  const auto b = ApplyDepthSensorModel({}, k, clean, cos_incidence, {true, 10});
  const auto c = ApplyDepthSensorModel({}, k, clean, cos_incidence, {true, 11});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(DepthSensorModelTest, InvalidSpecNamesTheField) {
  DepthSensorSpec spec;
  spec.depth_unit_m = 0.0;
  try {
    spec.Validate();
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "depth_unit_m");
  }
}

}  // namespace
}  // namespace meshgrasp::sim
