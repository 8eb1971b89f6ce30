// The colour camera's effects (ApplyColorCameraEffects): off changes nothing; gains scale and
// clamp; the shift moves the image against the depth image; noise is the seed's; blur keeps a
// flat image flat.
#include "sim/render/color_camera_model.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace meshgrasp::sim {
namespace {

constexpr int kWidth = 8, kHeight = 6;

std::vector<std::uint8_t> Gradient() {
  std::vector<std::uint8_t> rgb(kWidth * kHeight * 3);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      for (int c = 0; c < 3; ++c) rgb[(v * kWidth + u) * 3 + c] = 20 * u + 10 * v + c;
    }
  }
  return rgb;
}

TEST(ColorCameraModelTest, OffChangesNothing) {
  std::vector<std::uint8_t> rgb = Gradient();
  ColorCameraEffects effects;
  effects.exposure = 2.0f;  // ignored while not enabled
  ApplyColorCameraEffects(effects, kWidth, kHeight, &rgb);
  EXPECT_EQ(rgb, Gradient());
}

TEST(ColorCameraModelTest, GainsScaleAndClamp) {
  std::vector<std::uint8_t> rgb = Gradient();
  ColorCameraEffects effects;
  effects.enabled = true;
  effects.exposure = 2.0f;
  effects.white_balance = {1.0f, 0.5f, 1.0f};
  ApplyColorCameraEffects(effects, kWidth, kHeight, &rgb);
  const std::vector<std::uint8_t> before = Gradient();
  for (size_t i = 0; i < rgb.size(); i += 3) {
    EXPECT_EQ(rgb[i], std::min(255, 2 * before[i]));
    EXPECT_EQ(rgb[i + 1], before[i + 1]);  // 2 x 0.5
  }
}

TEST(ColorCameraModelTest, ShiftMovesTheImageAndRepeatsTheEdge) {
  std::vector<std::uint8_t> rgb = Gradient();
  ColorCameraEffects effects;
  effects.enabled = true;
  effects.shift_u_px = 2;
  effects.shift_v_px = -1;
  ApplyColorCameraEffects(effects, kWidth, kHeight, &rgb);
  const std::vector<std::uint8_t> before = Gradient();
  const auto at = [](const std::vector<std::uint8_t>& image, int u, int v) {
    return image[(v * kWidth + u) * 3];
  };
  EXPECT_EQ(at(rgb, 5, 2), at(before, 3, 3));
  EXPECT_EQ(at(rgb, 0, 0), at(before, 0, 1));  // uncovered: the nearest edge pixel
  EXPECT_EQ(at(rgb, 3, kHeight - 1), at(before, 1, kHeight - 1));
}

TEST(ColorCameraModelTest, NoiseIsTheSeedsAndBlurKeepsFlatFlat) {
  std::vector<std::uint8_t> flat(kWidth * kHeight * 3, 100);
  ColorCameraEffects effects;
  effects.enabled = true;
  effects.blur_sigma_px = 1.0f;
  std::vector<std::uint8_t> blurred = flat;
  ApplyColorCameraEffects(effects, kWidth, kHeight, &blurred);
  EXPECT_EQ(blurred, flat);

  effects.noise_sigma = 5.0f;
  effects.seed = 7;
  std::vector<std::uint8_t> a = flat, b = flat, c = flat;
  ApplyColorCameraEffects(effects, kWidth, kHeight, &a);
  ApplyColorCameraEffects(effects, kWidth, kHeight, &b);
  effects.seed = 8;
  ApplyColorCameraEffects(effects, kWidth, kHeight, &c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_NE(a, flat);
}

}  // namespace
}  // namespace meshgrasp::sim
