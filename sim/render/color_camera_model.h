#pragma once
// What a real colour camera does to the image the renderer shades: exposure and white balance
// gains, blur (defocus, motion), per-pixel gain noise, and a colour image registered a pixel or
// two off the depth image. Seeded: the same effects and seed give the same bytes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace meshgrasp::sim {

struct ColorCameraEffects {
  bool enabled = false;                                ///< false: the rendered image as it is
  float exposure = 1.0f;                               ///< gain on every channel, > 0
  Eigen::Vector3f white_balance = {1.0f, 1.0f, 1.0f};  ///< per-channel gain, > 0
  float blur_sigma_px = 0.0f;                          ///< Gaussian blur, >= 0 (0 = none)
  float noise_sigma = 0.0f;  ///< Gaussian noise per pixel and channel, in 8-bit levels, >= 0
  int shift_u_px = 0;        ///< the colour image is moved this far against the depth image
  int shift_v_px = 0;
  std::uint64_t seed = 0;  ///< of the noise
};

/// Applies `effects` to a width x height RGB image (row-major, 3 bytes per pixel) in place. Pixels
/// the shift uncovers repeat the nearest edge pixel.
void ApplyColorCameraEffects(const ColorCameraEffects& effects, int width, int height,
                             std::vector<std::uint8_t>* rgb);

}  // namespace meshgrasp::sim
