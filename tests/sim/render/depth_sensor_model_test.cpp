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

// The residual of a 7 x 7 plane fit (the local noise a registration sees) against the spread about
// the truth (sigma_z), on a slanted plane: independent noise leaves both about sigma_z; a field
// correlated over 6 px keeps sigma_z per pixel but leaves a fraction of it in the window, and a
// smooth lateral displacement keeps the plane a plane.
struct PlaneNoise {
  double spread_m = 0.0;
  double window_residual_m = 0.0;
};

PlaneNoise MeasurePlaneNoise(double correlation_px) {
  const CameraIntrinsics k = Vga();
  const int w = k.width_px, h = k.height_px;
  std::vector<float> clean(static_cast<size_t>(w) * h), cos_incidence(clean.size(), 0.9f);
  // z = 1 m rising 1 mm per column: a plane the lateral noise would roughen if read per pixel.
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) clean[static_cast<size_t>(v) * w + u] = 0.8f + 0.001f * u;
  }
  DepthSensorSpec spec;
  spec.max_range_m = 2.0;
  spec.depth_unit_m = 0.00001;
  spec.noise_correlation_px = correlation_px;
  const std::vector<float> measured =
      ApplyDepthSensorModel(spec, k, clean, cos_incidence, {true, 5});
  PlaneNoise noise;
  double sum_sq = 0.0, residual_sum = 0.0;
  int count = 0, windows = 0;
  for (size_t i = 0; i < measured.size(); ++i) {
    if (measured[i] <= 0.0f) continue;
    sum_sq += (measured[i] - clean[i]) * (measured[i] - clean[i]);
    ++count;
  }
  noise.spread_m = std::sqrt(sum_sq / count);
  for (int v = 20; v + 20 < h; v += 16) {
    for (int u = 20; u + 20 < w; u += 16) {
      // z = a du + b dv + c over the symmetric window: the three fits decouple.
      double c = 0.0, a = 0.0, b = 0.0, du2 = 0.0;
      bool all = true;
      for (int dv = -3; dv <= 3; ++dv) {
        for (int du = -3; du <= 3; ++du) {
          const float z = measured[static_cast<size_t>(v + dv) * w + u + du];
          all = all && z > 0.0f;
          c += z;
          a += du * z;
          b += dv * z;
          du2 += du * du;
        }
      }
      if (!all) continue;
      c /= 49.0;
      a /= du2;
      b /= du2;
      double r2 = 0.0;
      for (int dv = -3; dv <= 3; ++dv) {
        for (int du = -3; du <= 3; ++du) {
          const double r =
              measured[static_cast<size_t>(v + dv) * w + u + du] - (a * du + b * dv + c);
          r2 += r * r;
        }
      }
      residual_sum += std::sqrt(r2 / 46.0);
      ++windows;
    }
  }
  noise.window_residual_m = residual_sum / windows;
  return noise;
}

TEST(DepthSensorModelTest, CorrelatedNoiseKeepsSigmaZButLeavesLittleInAWindow) {
  const PlaneNoise independent = MeasurePlaneNoise(0.0);
  const PlaneNoise correlated = MeasurePlaneNoise(6.0);
  const double sigma = AxialNoiseSigma(1.0, std::acos(0.9));
  // Independent: lateral reads of a 1 mm/px slope add to sigma_z in the window as everywhere.
  EXPECT_GT(independent.window_residual_m, 0.8 * sigma);
  // Correlated: about sigma_z per pixel (the plane's depth runs 0.8-1.44 m, so sigma_z varies).
  EXPECT_GT(correlated.spread_m, 0.6 * sigma);
  EXPECT_LT(correlated.spread_m, 1.6 * sigma);
  EXPECT_LT(correlated.window_residual_m, 0.25 * correlated.spread_m);
}

// With a disparity step, a depth reading is fx b / (k step) for a whole k.
TEST(DepthSensorModelTest, DisparityStepsMakeDepthLevelsGrowAsZSquared) {
  const CameraIntrinsics k = Vga();
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  std::vector<float> clean(n), cos_incidence(n, 1.0f);
  for (size_t i = 0; i < n; ++i) clean[i] = 1.0f + 1.0f * static_cast<float>(i) / n;
  DepthSensorSpec spec;
  spec.max_range_m = 3.0;
  spec.depth_unit_m = 1e-6;
  spec.baseline_m = 0.075;
  spec.disparity_step_px = 0.125;
  const std::vector<float> measured =
      ApplyDepthSensorModel(spec, k, clean, cos_incidence, {false, 0});
  const double fb = k.fx_px * spec.baseline_m;
  for (size_t i = 0; i < n; i += 997) {
    ASSERT_GT(measured[i], 0.0f);
    const double steps = fb / measured[i] / spec.disparity_step_px;
    EXPECT_NEAR(steps, std::round(steps), 1e-3) << measured[i];
    // Within half a step of the truth: a step is z^2 step / (fx b), 4.2 mm at 1.5 m.
    const double z = clean[i];
    EXPECT_LE(std::abs(measured[i] - z), 0.5 * z * z * spec.disparity_step_px / fb * 1.01 + 1e-6);
  }
  spec.baseline_m = 0.0;
  try {
    spec.Validate("cam.json");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "disparity_step_px");
  }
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
