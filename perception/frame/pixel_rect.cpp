#include "perception/frame/pixel_rect.h"

#include "perception/core/error.h"

namespace meshgrasp {

PixelRect MaskBoundingRect(const std::vector<std::uint16_t>& mask, int width, int height,
                           std::uint16_t label) {
  MESHGRASP_DEMAND(mask.size() == static_cast<size_t>(width) * height);
  PixelBounds bounds;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      if (mask[static_cast<size_t>(v) * width + u] == label) bounds.Include(u, v);
    }
  }
  return bounds.Rect();
}

}  // namespace meshgrasp
