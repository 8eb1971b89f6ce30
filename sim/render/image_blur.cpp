#include "sim/render/image_blur.h"

#include <algorithm>
#include <cmath>

#include "perception/core/error.h"

namespace meshgrasp::sim {

void GaussianBlurPlane(float sigma_px, int width, int height, std::vector<float>* plane) {
  MESHGRASP_DEMAND(sigma_px > 0.0f && plane != nullptr &&
                   plane->size() == static_cast<size_t>(width) * height);
  const int radius = std::max(1, static_cast<int>(std::ceil(2.5f * sigma_px)));
  std::vector<float> kernel(2 * radius + 1);
  float sum = 0.0f;
  for (int k = -radius; k <= radius; ++k) {
    kernel[k + radius] = std::exp(-0.5f * k * k / (sigma_px * sigma_px));
    sum += kernel[k + radius];
  }
  for (float& w : kernel) w /= sum;
  std::vector<float> tmp(plane->size());
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      float acc = 0.0f;
      for (int k = -radius; k <= radius; ++k) {
        acc += kernel[k + radius] * (*plane)[v * width + std::clamp(u + k, 0, width - 1)];
      }
      tmp[v * width + u] = acc;
    }
  }
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      float acc = 0.0f;
      for (int k = -radius; k <= radius; ++k) {
        acc += kernel[k + radius] * tmp[std::clamp(v + k, 0, height - 1) * width + u];
      }
      (*plane)[v * width + u] = acc;
    }
  }
}

}  // namespace meshgrasp::sim
