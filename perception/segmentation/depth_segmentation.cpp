#include "perception/segmentation/depth_segmentation.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "perception/core/error.h"
#include "perception/segmentation/support_plane.h"

namespace meshgrasp {
namespace {

using internal::CleanDepth;

// Per-pixel state of region growing.
constexpr std::uint8_t kUnvisited = 0;
constexpr std::uint8_t kVisited = 1;
constexpr std::uint8_t kRemoved = 2;  // support plane or below it: in no region

// Values of SegmentationResult::plane_mask.
constexpr std::uint8_t kOnPlane = 1;
constexpr std::uint8_t kBelowPlane = 2;

// Region growing's criterion: two neighbouring readings are depth-connected when they differ by
// less than depth_jump_m plus depth_jump_per_m per metre of the nearer one. Symmetric in the two
// pixels, so it generates an equivalence and the regions do not depend on the scan order.
bool DepthConnected(float zi, float zj, float jump_m, float jump_per_m) {
  return std::abs(zi - zj) < jump_m + jump_per_m * std::min(zi, zj);
}

// One connected region of Algorithm 1; its pixels are order[begin, begin + count) of the
// region-growing queue, which is never rewound and so doubles as the per-region pixel list.
struct Region {
  int begin = 0;
  int count = 0;
  bool black = false;  // a BCR (depth 0) rather than a DCR
  double depth_sum_m = 0.0;
  int min_u = INT_MAX, max_u = INT_MIN, min_v = INT_MAX, max_v = INT_MIN;

  double Distance() const { return black ? 0.0 : depth_sum_m / count; }
};

}  // namespace

struct SegmentationWorkspace::Buffers {
  std::vector<std::uint8_t> state;  // kUnvisited, kVisited or kRemoved per pixel
  // The BFS queue, left uninitialised: only the pages region growing writes are ever touched
  // (plane pixels never enter it), which matters for a cold call.
  std::unique_ptr<int[]> order;
  size_t order_capacity = 0;
  std::vector<Region> regions;
  std::vector<Eigen::Vector3f> plane_points;
  std::vector<double> column_term;
  std::vector<int> main_regions;
  std::vector<std::int32_t> main_index;
  std::vector<int> row_min, row_max, span_lo, span_hi;
  std::vector<cv::Point> extremes, hull;
  std::vector<std::pair<double, int>> ranked;
  std::vector<double> heights;             // FinishSegments' heights above the plane
  cv::Mat surface_pixels, surface_labels;  // RemoveFurtherSupportSurfaces' patches
  std::vector<double> patch_area;
  std::vector<int> patch_standing;
};

SegmentationWorkspace::SegmentationWorkspace() : buffers_(std::make_unique<Buffers>()) {}
SegmentationWorkspace::~SegmentationWorkspace() = default;
SegmentationWorkspace::SegmentationWorkspace(SegmentationWorkspace&&) noexcept = default;
SegmentationWorkspace& SegmentationWorkspace::operator=(SegmentationWorkspace&&) noexcept = default;

namespace {

using Buffers = SegmentationWorkspace::Buffers;

// Classifies every pixel against `plane` into result->plane_mask. When the plane holds at least
// plane_min_fraction of the valid pixels, marks the plane and the pixels below it kRemoved in
// `state` and fills in the plane fields of `result`; otherwise leaves no trace and returns false.
bool RemoveSupportPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                        const Eigen::Vector4d& plane, Buffers* buffers,
                        SegmentationResult* result) {
  const CameraIntrinsics& intrinsics = frame.intrinsics;
  const int width = intrinsics.width_px;
  const int height = intrinsics.height_px;
  // Signed distance of pixel (u, v) at depth z: z (nx (u - cx) / fx + ny (v - cy) / fy + nz) + d;
  // the column term is tabulated once so that classification costs a few flops per pixel.
  std::vector<double>& column_term = buffers->column_term;
  column_term.resize(static_cast<size_t>(width));
  for (int u = 0; u < width; ++u) {
    column_term[u] = plane[0] * (u - intrinsics.cx_px) / intrinsics.fx_px;
  }
  const double threshold = options.plane_distance_m;
  std::vector<std::uint8_t>& mask = result->plane_mask;
  mask.assign(frame.depth_m.size(), 0);
  int on_plane = 0;
  int below = 0;
  for (int v = 0; v < height; ++v) {
    const double row_term = plane[1] * (v - intrinsics.cy_px) / intrinsics.fy_px + plane[2];
    const size_t row = static_cast<size_t>(v) * width;
    for (int u = 0; u < width; ++u) {
      const float z = CleanDepth(frame.depth_m[row + u]);
      if (z == 0.0f) continue;
      const double signed_distance = z * (column_term[u] + row_term) + plane[3];
      if (std::abs(signed_distance) < threshold) {
        mask[row + u] = kOnPlane;
        ++on_plane;
      } else if (signed_distance < 0.0) {
        // Below the table (its far side seen from the camera). Seen from above, nothing that
        // stands on the table can be there: such readings are the floor, the table's legs or a
        // wall below the table top seen past its edge, or multipath through the surface. Left
        // in, the floor past the table edge would be a large DCR that takes a main-segment slot
        // (topk) from an object, and its hull would swallow black points near the objects. The
        // price is that objects on a lower surface are lost, which a table-top testbed accepts.
        mask[row + u] = kBelowPlane;
        ++below;
      }
    }
  }
  if (on_plane < options.plane_min_fraction * result->valid_pixels) {
    mask.clear();
    return false;
  }
  std::vector<std::uint8_t>& state = buffers->state;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != 0) state[i] = kRemoved;
  }
  result->plane = plane;
  result->plane_found = true;
  result->support_planes.assign(1, plane);
  result->plane_pixels = on_plane;
  result->below_plane_pixels = below;
  return true;
}

// Region growing (Algorithm 1, first line): 4-connected components of the valid pixels under
// the depth-jump criterion (DCR) and of the zero pixels (BCR), by breadth-first search. Every
// region's pixels end up contiguous in buffers->order.
void GrowRegions(const RgbdFrame& frame, const SegmentationOptions& options, Buffers* buffers) {
  const float* depth_m = frame.depth_m.data();
  const int width = frame.width();
  const int height = frame.height();
  const int pixels = width * height;
  std::uint8_t* state = buffers->state.data();
  int* queue = buffers->order.get();
  std::vector<Region>& regions = buffers->regions;
  regions.clear();
  const float jump_m = static_cast<float>(options.depth_jump_m);
  const float jump_per_m = static_cast<float>(options.depth_jump_per_m);
  int tail = 0;
  for (int seed = 0; seed < pixels; ++seed) {
    if (state[seed] != kUnvisited) continue;
    Region region;
    region.begin = tail;
    region.black = CleanDepth(depth_m[seed]) == 0.0f;
    state[seed] = kVisited;
    queue[tail++] = seed;
    for (int head = region.begin; head < tail; ++head) {
      const int i = queue[head];
      const int v = i / width;
      const int u = i - v * width;
      const float zi = CleanDepth(depth_m[i]);
      region.min_u = std::min(region.min_u, u);
      region.max_u = std::max(region.max_u, u);
      region.min_v = std::min(region.min_v, v);
      region.max_v = std::max(region.max_v, v);
      region.depth_sum_m += zi;
      const auto visit = [&](int j) {
        if (state[j] != kUnvisited) return;
        const float zj = CleanDepth(depth_m[j]);
        const bool connected =
            region.black ? zj == 0.0f : zj > 0.0f && DepthConnected(zi, zj, jump_m, jump_per_m);
        if (!connected) return;
        state[j] = kVisited;
        queue[tail++] = j;
      };
      if (u > 0) visit(i - 1);
      if (u + 1 < width) visit(i + 1);
      if (v > 0) visit(i - width);
      if (v + 1 < height) visit(i + width);
    }
    region.count = tail - region.begin;
    regions.push_back(region);
  }
}

// Row spans of a convex polygon with integer vertices: pixel (u, v) is inside or on it exactly
// when lo[v] <= u <= hi[v]. A convex polygon meets each row in one interval, so point-in-hull
// costs two comparisons instead of a polygon test per pixel.
void RasterizeConvexPolygon(const std::vector<cv::Point>& polygon, int height, int* lo, int* hi) {
  std::fill(lo, lo + height, INT_MAX);
  std::fill(hi, hi + height, INT_MIN);
  const size_t n = polygon.size();
  for (size_t e = 0; e < n; ++e) {
    const cv::Point& a = polygon[e];
    const cv::Point& b = polygon[(e + 1) % n];
    if (a.y == b.y) {
      lo[a.y] = std::min({lo[a.y], a.x, b.x});
      hi[a.y] = std::max({hi[a.y], a.x, b.x});
      continue;
    }
    const int y0 = std::min(a.y, b.y);
    const int y1 = std::max(a.y, b.y);
    const double slope = static_cast<double>(b.x - a.x) / (b.y - a.y);
    for (int y = y0; y <= y1; ++y) {
      const double x = a.x + (y - a.y) * slope;
      // The margin absorbs rounding of exact crossings (x is rational with denominator < h).
      lo[y] = std::min(lo[y], static_cast<int>(std::ceil(x - 1e-9)));
      hi[y] = std::max(hi[y], static_cast<int>(std::floor(x + 1e-9)));
    }
  }
}

void CheckFrame(const RgbdFrame& frame, const SegmentationOptions& options) {
  const CameraIntrinsics& intrinsics = frame.intrinsics;
  const std::string size =
      std::to_string(intrinsics.width_px) + "x" + std::to_string(intrinsics.height_px);
  if (intrinsics.width_px < 0 || intrinsics.height_px < 0) {
    throw InputError("RgbdFrame", "intrinsics", "negative image size " + size);
  }
  const size_t expected = static_cast<size_t>(intrinsics.width_px) * intrinsics.height_px;
  if (expected > static_cast<size_t>(INT_MAX)) {
    throw InputError("RgbdFrame", "intrinsics", "image too large: " + size);
  }
  if (frame.depth_m.size() != expected) {
    throw InputError(
        "RgbdFrame", "depth_m",
        "has " + std::to_string(frame.depth_m.size()) + " pixels, the intrinsics say " + size);
  }
  // Only the plane fit back-projects; the paper's version needs nothing but the image size.
  if (expected > 0 && options.remove_support_plane) intrinsics.Validate("RgbdFrame.intrinsics");
}

// Empties `result` for a new frame but keeps its buffers (the segment masks, the plane mask) for
// reuse.
void ResetKeepingBuffers(SegmentationResult* result) {
  std::vector<Segment> segments = std::move(result->segments);
  std::vector<std::uint8_t> plane_mask = std::move(result->plane_mask);
  *result = SegmentationResult();
  result->segments = std::move(segments);
  result->plane_mask = std::move(plane_mask);
  result->plane_mask.clear();
}

// Every pixel unvisited, and a region-growing queue of at least `pixels` entries.
void PrepareWorkspace(int pixels, Buffers* buffers) {
  buffers->state.assign(static_cast<size_t>(pixels), kUnvisited);
  if (buffers->order_capacity < static_cast<size_t>(pixels)) {
    buffers->order.reset(new int[static_cast<size_t>(pixels)]);
    buffers->order_capacity = static_cast<size_t>(pixels);
  }
}

// The further support surfaces (SegmentationOptions::further_support_planes): planes parallel to
// the dominant one among the pixels left; of each, the 4-connected patches of its pixels with at
// least support_min_area_m2 of surface and support_min_standing_px pixels standing on them are
// removed as the dominant plane is. Stops at the first plane without such a patch.
void RemoveFurtherSupportSurfaces(const RgbdFrame& frame, const SegmentationOptions& options,
                                  Buffers* buffers, SegmentationResult* result) {
  const CameraIntrinsics& intrinsics = frame.intrinsics;
  const int width = intrinsics.width_px;
  const int height = intrinsics.height_px;
  const Eigen::Vector3d normal = result->plane.head<3>();
  const double pixel_solid_angle = 1.0 / (intrinsics.fx_px * intrinsics.fy_px);
  for (int k = 0; k < options.further_support_planes; ++k) {
    Eigen::Vector4d plane;
    if (!internal::FitParallelPlane(frame, options, buffers->state, normal,
                                    options.seed + 1 + static_cast<std::uint64_t>(k),
                                    &buffers->plane_points, &plane)) {
      return;
    }
    cv::Mat& on = buffers->surface_pixels;
    on.create(height, width, CV_8U);
    on.setTo(0);
    for (int v = 0; v < height; ++v) {
      std::uint8_t* row_on = on.ptr<std::uint8_t>(v);
      const size_t row = static_cast<size_t>(v) * width;
      for (int u = 0; u < width; ++u) {
        if (buffers->state[row + u] == kRemoved) continue;
        const float z = CleanDepth(frame.depth_m[row + u]);
        if (z == 0.0f) continue;
        const Eigen::Vector3d p = intrinsics.BackProject(u, v, z);
        row_on[u] = std::abs(plane.head<3>().dot(p) + plane[3]) < options.plane_distance_m;
      }
    }
    const int labels = cv::connectedComponents(on, buffers->surface_labels, 4, CV_32S);
    // A pixel's patch of surface: z^2 / (fx fy |r| cos) for the ray r = (x, y, 1) and the cosine
    // between it and the normal (clamped at grazing views).
    std::vector<double>& area = buffers->patch_area;
    area.assign(static_cast<size_t>(labels), 0.0);
    for (int v = 0; v < height; ++v) {
      const std::int32_t* row_label = buffers->surface_labels.ptr<std::int32_t>(v);
      for (int u = 0; u < width; ++u) {
        if (row_label[u] == 0) continue;
        const Eigen::Vector3d ray = intrinsics.BackProject(u, v, 1.0);
        const double z = CleanDepth(frame.depth_m[static_cast<size_t>(v) * width + u]);
        const double length = ray.norm();
        const double cosine = std::max(0.1, std::abs(plane.head<3>().dot(ray)) / length);
        area[row_label[u]] += pixel_solid_angle * z * z / (length * cosine);
      }
    }
    // Evidence that things stand on a patch: pixels beside it, depth-connected to it under
    // region growing's criterion, that rise above the plane. A box's top face has its own sides
    // below it and nothing above; a seat has the objects on it.
    std::vector<int>& standing = buffers->patch_standing;
    standing.assign(static_cast<size_t>(labels), 0);
    const float jump_m = static_cast<float>(options.depth_jump_m);
    const float jump_per_m = static_cast<float>(options.depth_jump_per_m);
    for (int v = 1; v + 1 < height; ++v) {
      const std::int32_t* row_label = buffers->surface_labels.ptr<std::int32_t>(v);
      for (int u = 1; u + 1 < width; ++u) {
        if (row_label[u] != 0) continue;
        const size_t i = static_cast<size_t>(v) * width + u;
        if (buffers->state[i] == kRemoved) continue;
        const float zi = CleanDepth(frame.depth_m[i]);
        if (zi == 0.0f) continue;
        const double rise = plane.head<3>().dot(intrinsics.BackProject(u, v, zi)) + plane[3];
        if (!(rise > options.plane_distance_m)) continue;
        int touched = 0;
        for (const auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int label = buffers->surface_labels.ptr<std::int32_t>(v + dv)[u + du];
          if (label == 0 || label == touched) continue;
          const float zj = CleanDepth(frame.depth_m[i + dv * width + du]);
          if (!DepthConnected(zi, zj, jump_m, jump_per_m)) continue;
          ++standing[label];
          touched = label;
        }
      }
    }
    int removed = 0;
    for (int v = 0; v < height; ++v) {
      const std::int32_t* row_label = buffers->surface_labels.ptr<std::int32_t>(v);
      const size_t row = static_cast<size_t>(v) * width;
      for (int u = 0; u < width; ++u) {
        const int label = row_label[u];
        if (label == 0 || area[label] < options.support_min_area_m2 ||
            standing[label] < options.support_min_standing_px) {
          continue;
        }
        buffers->state[row + u] = kRemoved;
        result->plane_mask[row + u] = kOnPlane;
        ++removed;
      }
    }
    if (removed == 0) return;
    result->plane_pixels += removed;
    result->support_planes.push_back(plane);
  }
}

// The extension, before Algorithm 1: fits the support plane and, when it holds enough of the
// image, takes it and the pixels below it out of region growing.
void FitAndRemoveSupportPlane(const RgbdFrame& frame, const SegmentationOptions& options,
                              Buffers* buffers, SegmentationResult* result) {
  Eigen::Vector4d plane;
  if (internal::FitSupportPlane(frame, options, &buffers->plane_points, &plane) &&
      RemoveSupportPlane(frame, options, plane, buffers, result)) {
    RemoveFurtherSupportSurfaces(frame, options, buffers, result);
  }
}

// Algorithm 1, "sort DCR according to the number of points, select topk segmentations as MS":
// the topk largest DCR of at least min_region_pixels, into buffers->main_regions (indices into
// buffers->regions, largest first). Ties go to the region met first in raster order, so the
// choice never depends on the sort implementation. Returns |MS|.
int SelectMainSegments(const SegmentationOptions& options, Buffers* buffers) {
  const std::vector<Region>& regions = buffers->regions;
  std::vector<int>& main_regions = buffers->main_regions;
  main_regions.clear();
  for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
    if (!regions[r].black && regions[r].count >= options.min_region_pixels) {
      main_regions.push_back(r);
    }
  }
  const int main_count = std::min<int>(options.topk, static_cast<int>(main_regions.size()));
  std::partial_sort(
      main_regions.begin(), main_regions.begin() + main_count, main_regions.end(),
      [&regions](int a, int b) {
        return regions[a].count != regions[b].count ? regions[a].count > regions[b].count : a < b;
      });
  main_regions.resize(static_cast<size_t>(main_count));
  return main_count;
}

// Each main segment ms of MS from its DCR: its mask, box and Distance(ms) (mean depth), and
// ConvexHull(ms) in image coordinates, rasterised into row spans (buffers->span_lo / span_hi,
// `height` rows per segment) for merging's point-in-hull test. The leftmost and rightmost pixel
// of each row span the same hull as all pixels, at a fraction of cv::convexHull's input.
void BuildMainSegmentHulls(int width, int height, Buffers* buffers, SegmentationResult* result) {
  const std::vector<Region>& regions = buffers->regions;
  const std::vector<int>& main_regions = buffers->main_regions;
  const int main_count = static_cast<int>(main_regions.size());
  const int pixels = width * height;
  const int* order = buffers->order.get();
  buffers->row_min.resize(static_cast<size_t>(height));
  buffers->row_max.resize(static_cast<size_t>(height));
  buffers->span_lo.resize(static_cast<size_t>(main_count) * height);
  buffers->span_hi.resize(static_cast<size_t>(main_count) * height);
  buffers->main_index.assign(regions.size(), -1);
  std::vector<int>& row_min = buffers->row_min;
  std::vector<int>& row_max = buffers->row_max;
  std::vector<cv::Point>& extremes = buffers->extremes;
  std::vector<cv::Point>& hull = buffers->hull;
  for (int k = 0; k < main_count; ++k) {
    const Region& region = regions[main_regions[k]];
    buffers->main_index[main_regions[k]] = k;
    std::fill(row_min.begin() + region.min_v, row_min.begin() + region.max_v + 1, INT_MAX);
    std::fill(row_max.begin() + region.min_v, row_max.begin() + region.max_v + 1, INT_MIN);
    Segment& segment = result->segments[k];
    segment.mask.assign(static_cast<size_t>(pixels), 0);
    for (int q = region.begin; q < region.begin + region.count; ++q) {
      const int i = order[q];
      const int v = i / width;
      const int u = i - v * width;
      row_min[v] = std::min(row_min[v], u);
      row_max[v] = std::max(row_max[v], u);
      segment.mask[i] = 1;
    }
    extremes.clear();
    for (int v = region.min_v; v <= region.max_v; ++v) {
      if (row_min[v] > row_max[v]) continue;
      extremes.emplace_back(row_min[v], v);
      if (row_max[v] != row_min[v]) extremes.emplace_back(row_max[v], v);
    }
    cv::convexHull(extremes, hull, /*clockwise=*/false, /*returnPoints=*/true);
    MESHGRASP_DEMAND(!hull.empty());
    segment.hull.clear();
    for (const cv::Point& p : hull) segment.hull.emplace_back(p.x, p.y);
    RasterizeConvexPolygon(hull, height, &buffers->span_lo[static_cast<size_t>(k) * height],
                           &buffers->span_hi[static_cast<size_t>(k) * height]);
    segment.region_pixel_count = region.count;
    segment.pixel_count = region.count;
    segment.distance_m = region.Distance();
    segment.x = region.min_u;
    segment.y = region.min_v;
    segment.w = region.max_u;  // the max corner until FinishSegments converts it to a size
    segment.h = region.max_v;
  }
}

// Algorithm 1's loops: each point p of (DCR - MS) u BCR joins, among the main segments whose
// ConvexHull holds p (CS), the one of closest Distance (0 for a black region, so the nearest
// segment). The segments whose box meets the region's box are ranked by that key once per region
// (ties to the larger segment); the first one whose hull holds a point is then its argmin.
// Returns the pixels in some segment, the main segments' own included.
int MergeIntoMainSegments(int width, int height, Buffers* buffers, SegmentationResult* result) {
  const std::vector<Region>& regions = buffers->regions;
  const std::vector<int>& main_regions = buffers->main_regions;
  const int main_count = static_cast<int>(main_regions.size());
  const int* order = buffers->order.get();
  std::vector<std::pair<double, int>>& ranked = buffers->ranked;
  int assigned = 0;
  for (int r = 0; r < static_cast<int>(regions.size()); ++r) {
    const Region& region = regions[r];
    if (buffers->main_index[r] >= 0) {
      assigned += region.count;
      continue;
    }
    ranked.clear();
    for (int k = 0; k < main_count; ++k) {
      const Region& main = regions[main_regions[k]];
      if (region.max_u < main.min_u || region.min_u > main.max_u || region.max_v < main.min_v ||
          region.min_v > main.max_v) {
        continue;  // a hull lies inside its segment's bounding box
      }
      ranked.emplace_back(std::abs(region.Distance() - main.Distance()), k);
    }
    if (ranked.empty()) continue;
    std::sort(ranked.begin(), ranked.end());
    for (int q = region.begin; q < region.begin + region.count; ++q) {
      const int i = order[q];
      const int v = i / width;
      const int u = i - v * width;
      for (const auto& [key, k] : ranked) {
        const size_t row = static_cast<size_t>(k) * height + v;
        if (u < buffers->span_lo[row] || u > buffers->span_hi[row]) continue;
        Segment& segment = result->segments[k];
        segment.mask[i] = 1;
        ++segment.pixel_count;
        segment.x = std::min(segment.x, u);
        segment.y = std::min(segment.y, v);
        segment.w = std::max(segment.w, u);
        segment.h = std::max(segment.h, v);
        ++assigned;
        break;
      }
    }
  }
  return assigned;
}

// Per merged segment: its box as a size, the support surface it stands on and its top height
// above it (the 98th percentile of its points' heights n.p + d, n towards the camera) when a plane
// was found. The surface is the one the segment's lowest points (2nd percentile of heights) are
// closest to: a can on a seat stands 0 above the seat and half a metre above the floor.
void FinishSegments(const RgbdFrame& frame, Buffers* buffers, SegmentationResult* result) {
  const int width = frame.width();
  std::vector<double>& heights = buffers->heights;
  for (Segment& segment : result->segments) {
    segment.w = segment.w - segment.x + 1;
    segment.h = segment.h - segment.y + 1;
    segment.top_height_m = std::numeric_limits<double>::quiet_NaN();
    segment.support_plane = -1;
    double best_low = std::numeric_limits<double>::infinity();
    for (size_t p = 0; p < result->support_planes.size(); ++p) {
      const Eigen::Vector4d& plane = result->support_planes[p];
      heights.clear();
      for (int v = segment.y; v < segment.y + segment.h; ++v) {
        for (int u = segment.x; u < segment.x + segment.w; ++u) {
          const size_t i = static_cast<size_t>(v) * width + u;
          const float z = CleanDepth(frame.depth_m[i]);
          if (!segment.mask[i] || !IsValidDepth(z)) continue;
          heights.push_back(plane.head<3>().dot(frame.intrinsics.BackProject(u, v, z)) + plane[3]);
        }
      }
      if (heights.empty()) break;
      const size_t low_at = static_cast<size_t>(0.02 * (heights.size() - 1));
      std::nth_element(heights.begin(), heights.begin() + low_at, heights.end());
      const double low = std::abs(heights[low_at]);
      if (!(low < best_low)) continue;
      best_low = low;
      segment.support_plane = static_cast<int>(p);
      const size_t at = static_cast<size_t>(0.98 * (heights.size() - 1));
      std::nth_element(heights.begin(), heights.begin() + at, heights.end());
      segment.top_height_m = heights[at];
    }
  }
}

}  // namespace

void SegmentationOptions::Validate() const {
  const auto check = [](bool ok, const char* field, const std::string& value) {
    if (!ok) throw InputError("SegmentationOptions", field, "invalid value " + value);
  };
  const auto finite = [](double value) { return std::isfinite(value); };
  check(topk >= 1, "topk", std::to_string(topk));
  check(finite(depth_jump_m) && depth_jump_m > 0.0, "depth_jump_m", std::to_string(depth_jump_m));
  check(finite(depth_jump_per_m) && depth_jump_per_m >= 0.0, "depth_jump_per_m",
        std::to_string(depth_jump_per_m));
  check(min_region_pixels >= 1, "min_region_pixels", std::to_string(min_region_pixels));
  check(finite(plane_distance_m) && plane_distance_m > 0.0, "plane_distance_m",
        std::to_string(plane_distance_m));
  check(plane_iterations >= 1, "plane_iterations", std::to_string(plane_iterations));
  check(plane_confidence > 0.0 && plane_confidence < 1.0, "plane_confidence",
        std::to_string(plane_confidence));
  check(plane_min_fraction >= 0.0 && plane_min_fraction <= 1.0, "plane_min_fraction",
        std::to_string(plane_min_fraction));
  check(further_support_planes >= 0, "further_support_planes",
        std::to_string(further_support_planes));
  check(finite(support_max_tilt_rad) && support_max_tilt_rad > 0.0 &&
            support_max_tilt_rad <= M_PI / 2,
        "support_max_tilt_rad", std::to_string(support_max_tilt_rad));
  check(finite(support_min_area_m2) && support_min_area_m2 > 0.0, "support_min_area_m2",
        std::to_string(support_min_area_m2));
  check(support_min_standing_px >= 1, "support_min_standing_px",
        std::to_string(support_min_standing_px));
}

SegmentationResult SegmentDepth(const RgbdFrame& frame, const SegmentationOptions& options) {
  SegmentationWorkspace workspace;
  SegmentationResult result;
  SegmentDepthInto(frame, options, &workspace, &result);
  return result;
}

void SegmentDepthInto(const RgbdFrame& frame, const SegmentationOptions& options,
                      SegmentationWorkspace* workspace, SegmentationResult* result) {
  MESHGRASP_DEMAND(workspace != nullptr && result != nullptr);
  options.Validate();
  CheckFrame(frame, options);
  Buffers& buffers = *workspace->buffers_;
  ResetKeepingBuffers(result);

  const int width = frame.width();
  const int height = frame.height();
  const int pixels = width * height;
  for (const float z : frame.depth_m) result->valid_pixels += IsValidDepth(z);
  if (result->valid_pixels == 0) {  // all black or empty: no DCR, hence no main segment
    result->segments.clear();
    result->unassigned_pixels = pixels;
    result->black_regions = pixels > 0 ? 1 : 0;  // all pixels are one 4-connected BCR
    return;
  }

  PrepareWorkspace(pixels, &buffers);
  if (options.remove_support_plane) FitAndRemoveSupportPlane(frame, options, &buffers, result);

  // <BCR, DCR> <- Region-Growing(Depth).
  GrowRegions(frame, options, &buffers);
  for (const Region& region : buffers.regions) {
    ++(region.black ? result->black_regions : result->depth_regions);
  }

  const int main_count = SelectMainSegments(options, &buffers);  // MS, the topk largest DCR
  result->segments.resize(static_cast<size_t>(main_count));
  const int removed = result->plane_pixels + result->below_plane_pixels;
  if (main_count == 0) {
    result->unassigned_pixels = pixels - removed;
    return;
  }
  BuildMainSegmentHulls(width, height, &buffers, result);  // ConvexHull(ms), Distance(ms)
  const int assigned = MergeIntoMainSegments(width, height, &buffers, result);
  FinishSegments(frame, &buffers, result);
  result->unassigned_pixels = pixels - removed - assigned;
}

}  // namespace meshgrasp
