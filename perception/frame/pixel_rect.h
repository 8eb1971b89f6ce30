#pragma once
// Axis-aligned pixel rectangles: bounding boxes of masks and of projected points.

#include <algorithm>
#include <climits>
#include <cstdint>
#include <vector>

namespace meshgrasp {

/// An axis-aligned pixel rectangle: columns [x, x + w), rows [y, y + h).
struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
  bool Empty() const { return w <= 0 || h <= 0; }
  long Area() const { return Empty() ? 0 : static_cast<long>(w) * h; }
};

/// The bounding rectangle of the pixels included so far (empty before the first).
struct PixelBounds {
  int min_u = INT_MAX, min_v = INT_MAX, max_u = -1, max_v = -1;

  void Include(int u, int v) {
    min_u = std::min(min_u, u);
    min_v = std::min(min_v, v);
    max_u = std::max(max_u, u);
    max_v = std::max(max_v, v);
  }
  PixelRect Rect() const {
    if (max_u < min_u || max_v < min_v) return {};
    return {min_u, min_v, max_u - min_u + 1, max_v - min_v + 1};
  }
};

/// Bounding rectangle of the pixels (u, v) with mask[v * width + u] == label.
PixelRect MaskBoundingRect(const std::vector<std::uint16_t>& mask, int width, int height,
                           std::uint16_t label);

}  // namespace meshgrasp
