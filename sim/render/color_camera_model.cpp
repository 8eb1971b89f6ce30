#include "sim/render/color_camera_model.h"

#include <algorithm>
#include <cmath>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "sim/render/image_blur.h"

namespace meshgrasp::sim {

void ApplyColorCameraEffects(const ColorCameraEffects& effects, int width, int height,
                             std::vector<std::uint8_t>* rgb) {
  MESHGRASP_DEMAND(rgb != nullptr && rgb->size() == static_cast<size_t>(width) * height * 3);
  if (!effects.enabled || width == 0 || height == 0) return;
  const size_t pixels = static_cast<size_t>(width) * height;
  // Gaussian deviates for the noise: a table drawn from the seed, read at positions a xorshift of
  // the seed picks. A full draw per pixel and channel (Box-Muller) costs more than the render.
  constexpr int kTable = 1 << 14;
  std::vector<float> deviates;
  std::uint64_t state = effects.seed * 0x9e3779b97f4a7c15ULL + 1;
  if (effects.noise_sigma > 0.0f) {
    Random random(effects.seed);
    deviates.resize(kTable);
    for (float& d : deviates) d = effects.noise_sigma * static_cast<float>(random.Normal());
  }
  for (int c = 0; c < 3; ++c) {
    std::vector<float> plane(pixels);
    const float gain = effects.exposure * effects.white_balance[c];
    for (int v = 0; v < height; ++v) {
      // The shift: pixel (u, v) shows what the renderer put at (u - shift_u, v - shift_v).
      const int from_v = std::clamp(v - effects.shift_v_px, 0, height - 1);
      for (int u = 0; u < width; ++u) {
        const int from_u = std::clamp(u - effects.shift_u_px, 0, width - 1);
        plane[static_cast<size_t>(v) * width + u] =
            gain * (*rgb)[(static_cast<size_t>(from_v) * width + from_u) * 3 + c];
      }
    }
    if (effects.blur_sigma_px > 0.0f)
      GaussianBlurPlane(effects.blur_sigma_px, width, height, &plane);
    for (size_t i = 0; i < pixels; ++i) {
      float value = plane[i];
      if (!deviates.empty()) {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        value += deviates[state & (kTable - 1)];
      }
      (*rgb)[i * 3 + c] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
}

}  // namespace meshgrasp::sim
