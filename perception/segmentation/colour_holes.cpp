#include "perception/segmentation/colour_holes.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "perception/core/error.h"

namespace meshgrasp {

void ColourHoleOptions::Validate(const std::string& source) const {
  const auto fail = [&source](const char* field, const std::string& message) {
    throw InputError("", source + "." + field, message);
  };
  if (!(std::isfinite(reach_m) && reach_m > 0.0)) {
    fail("reach_m", "must be positive, got " + std::to_string(reach_m));
  }
  if (!(std::isfinite(max_share) && max_share > 0.0)) {
    fail("max_share", "must be positive, got " + std::to_string(max_share));
  }
  if (bins_per_channel < 2 || bins_per_channel > 64) {
    fail("bins_per_channel", "must be 2..64, got " + std::to_string(bins_per_channel));
  }
  if (!(min_object_share > 0.0 && min_object_share < 1.0)) {
    fail("min_object_share", "must be in (0, 1), got " + std::to_string(min_object_share));
  }
  if (!(min_ratio > 0.0)) fail("min_ratio", "must be positive, got " + std::to_string(min_ratio));
}

std::vector<std::uint8_t> ColourSupportedHoles(const RgbdFrame& frame, const Segment& segment,
                                               const ColourHoleOptions& options) {
  options.Validate();
  const int width = frame.width(), height = frame.height();
  const size_t count = static_cast<size_t>(width) * height;
  std::vector<std::uint8_t> holes;
  if (frame.color_rgb.size() != 3 * count || segment.mask.size() != count ||
      frame.depth_m.size() != count) {
    return holes;
  }
  const int bins = options.bins_per_channel;
  const auto bin = [&](size_t i) {
    const std::uint8_t* rgb = &frame.color_rgb[3 * i];
    const auto q = [bins](std::uint8_t c) { return c * bins / 256; };
    return (q(rgb[0]) * bins + q(rgb[1])) * bins + q(rgb[2]);
  };
  if (!(segment.distance_m > 0.0)) return holes;
  const double reach_px = options.reach_m * frame.intrinsics.fx_px / segment.distance_m;
  const int margin = static_cast<int>(std::ceil(std::min(reach_px, 1.0 * width)));
  const int x0 = std::max(0, segment.x - margin);
  const int y0 = std::max(0, segment.y - margin);
  const int x1 = std::min(width - 1, segment.x + segment.w - 1 + margin);
  const int y1 = std::min(height - 1, segment.y + segment.h - 1 + margin);
  std::vector<int> object(static_cast<size_t>(bins) * bins * bins, 0);
  std::vector<int> background(object.size(), 0);
  int object_total = 0, background_total = 0;
  for (int v = y0; v <= y1; ++v) {
    for (int u = x0; u <= x1; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (!IsValidDepth(frame.depth_m[i])) continue;
      if (segment.mask[i]) {
        ++object[bin(i)], ++object_total;
      } else {
        ++background[bin(i)], ++background_total;
      }
    }
  }
  if (object_total == 0) return holes;
  // Each hole pixel in the box tested once: object-coloured or not.
  std::vector<std::uint8_t> object_coloured(count, 0);
  for (int v = y0; v <= y1; ++v) {
    for (int u = x0; u <= x1; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (IsValidDepth(frame.depth_m[i]) || segment.mask[i]) continue;
      const int b = bin(i);
      const double p_object = static_cast<double>(object[b]) / object_total;
      // A background without a sample of this colour: one pseudo-count keeps the ratio finite.
      const double p_background =
          (background[b] + 1.0) / (background_total + static_cast<double>(object.size()));
      object_coloured[i] =
          p_object >= options.min_object_share && p_object >= options.min_ratio * p_background;
    }
  }
  // Breadth first from the segment through object-coloured hole pixels (8-connected), each
  // step's length its own (1 or sqrt 2), up to reach_px.
  holes.assign(count, 0);
  std::vector<float> distance(count, std::numeric_limits<float>::infinity());
  std::deque<size_t> queue;
  for (int v = y0; v <= y1; ++v) {
    for (int u = x0; u <= x1; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (segment.mask[i]) distance[i] = 0.0f, queue.push_back(i);
    }
  }
  int marked = 0;
  while (!queue.empty()) {
    const size_t i = queue.front();
    queue.pop_front();
    const int u = static_cast<int>(i % width), v = static_cast<int>(i / width);
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int nu = u + du, nv = v + dv;
        if ((du == 0 && dv == 0) || nu < x0 || nv < y0 || nu > x1 || nv > y1) continue;
        const size_t j = static_cast<size_t>(nv) * width + nu;
        const float d = distance[i] + (du != 0 && dv != 0 ? 1.4142f : 1.0f);
        if (d >= distance[j] || d > reach_px) continue;
        if (!object_coloured[j]) continue;  // a pixel with depth, the segment's or not its colour
        if (!holes[j]) holes[j] = kObjectHole, ++marked;
        distance[j] = d;
        queue.push_back(j);
      }
    }
  }
  if (marked > options.max_share * segment.pixel_count) {
    holes.assign(count, 0);
    return holes;
  }
  // The other holes around the segment whose colour is not the object's: the background seen in
  // colour where depth has a gap (the table in the projector's shadow). Those within
  // kBackgroundClearance_px of the object (the segment or its holes) stay unlabelled: where the
  // colour image's edge is, to a pixel or two, is not known.
  constexpr int kBackgroundClearance_px = 2;
  const auto near_object = [&](int u, int v) {
    for (int dv = -kBackgroundClearance_px; dv <= kBackgroundClearance_px; ++dv) {
      for (int du = -kBackgroundClearance_px; du <= kBackgroundClearance_px; ++du) {
        const int nu = u + du, nv = v + dv;
        if (nu < 0 || nv < 0 || nu >= width || nv >= height) continue;
        const size_t j = static_cast<size_t>(nv) * width + nu;
        if (segment.mask[j] || holes[j] == kObjectHole) return true;
      }
    }
    return false;
  };
  for (int v = y0; v <= y1; ++v) {
    for (int u = x0; u <= x1; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (!holes[i] && !segment.mask[i] && !IsValidDepth(frame.depth_m[i]) && !object_coloured[i] &&
          !near_object(u, v)) {
        holes[i] = kBackgroundHole;
      }
    }
  }
  return holes;
}

}  // namespace meshgrasp
