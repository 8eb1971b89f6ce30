#include "perception/transfer/grasp_region_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "perception/core/error.h"

namespace meshgrasp {
namespace {

// A hash grid over points with cells of size d: a query looks at the 27 cells around it.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell_m)
      : points_(points), cell_m_(cell_m) {
    for (size_t i = 0; i < points.size(); ++i)
      cells_[Key(Cell(points[i]))].push_back(static_cast<int>(i));
  }

  /// Squared distance to the nearest point in the 27 cells around `p` (infinity when none): exact
  /// up to one cell size, enough to compare against d.
  double NearestSquared(const Eigen::Vector3d& p) const {
    const int i = Nearest(p);
    return i < 0 ? std::numeric_limits<double>::infinity() : (points_[i] - p).squaredNorm();
  }

  /// Index of the nearest point in the 27 cells around `p`, or -1 when none.
  int Nearest(const Eigen::Vector3d& p) const {
    double best = std::numeric_limits<double>::infinity();
    int nearest = -1;
    ForEachNear(p, [&](int i) {
      const double squared = (points_[i] - p).squaredNorm();
      if (squared < best) best = squared, nearest = i;
      return true;
    });
    return nearest;
  }

  bool AnyWithin(const Eigen::Vector3d& p, double distance_m) const {
    const double squared = distance_m * distance_m;
    bool found = false;
    ForEachNear(p, [&](int i) {
      found = (points_[i] - p).squaredNorm() <= squared;
      return !found;
    });
    return found;
  }

 private:
  // Calls visit(i) for each point in the 27 cells around p until it returns false.
  template <typename Visit>
  void ForEachNear(const Eigen::Vector3d& p, Visit visit) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (int i : it->second) {
            if (!visit(i)) return;
          }
        }
      }
    }
  }

  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return (p / cell_m_).array().floor().cast<int>();
  }
  static std::int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c.x()) * 73856093) ^
           (static_cast<std::int64_t>(c.y()) * 19349663) ^
           (static_cast<std::int64_t>(c.z()) * 83492791);
  }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_m_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

// The pixel a camera-frame point projects to; false behind the camera or outside the image.
bool PixelOf(const CameraIntrinsics& k, const Eigen::Vector3d& p_C, int* u, int* v) {
  if (!(p_C.z() > 0.0)) return false;
  const Eigen::Vector2d uv = k.Project(p_C);
  *u = static_cast<int>(std::lround(uv.x()));
  *v = static_cast<int>(std::lround(uv.y()));
  return *u >= 0 && *v >= 0 && *u < k.width_px && *v < k.height_px;
}

}  // namespace

double Jaccard(const PixelRect& predicted, const PixelRect& truth) {
  if (predicted.Empty() || truth.Empty()) return 0.0;
  const int x0 = std::max(predicted.x, truth.x);
  const int y0 = std::max(predicted.y, truth.y);
  const int x1 = std::min(predicted.x + predicted.w, truth.x + truth.w);
  const int y1 = std::min(predicted.y + predicted.h, truth.y + truth.h);
  const long intersection = (x1 > x0 && y1 > y0) ? static_cast<long>(x1 - x0) * (y1 - y0) : 0;
  const long union_area = predicted.Area() + truth.Area() - intersection;
  return static_cast<double>(intersection) / static_cast<double>(union_area);
}

// A region sample behind its nearest rest sample's tangent plane by more than kBuriedDepthM is
// inside the object. Sampling lets an exposed sample near a curved rest surface fall behind it by
// about spacing^2 / (2 R): 0.14 mm for 1.2 mm spacing on a 5 mm radius.
constexpr double kBuriedSearchM = 0.003, kBuriedDepthM = 0.0003;

// The generalised winding number of `mesh` at p (Jacobson et al. 2013): the signed solid angle
// of its triangles seen from p over 4 pi (Van Oosterom and Strackee's formula). 1 inside a
// closed, outward-oriented surface, 0 outside.
double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_O[t[0]] - p, b = mesh.vertices_O[t[1]] - p,
                          c = mesh.vertices_O[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * M_PI);
}

std::vector<RegionSamples> SampleGraspRegions(const ObjectModel& model, int count,
                                              std::uint64_t seed) {
  std::vector<RegionSamples> regions;
  for (size_t r = 0; r < model.grasp_regions.size(); ++r) {
    TriangleMesh part;
    part.vertices_O = model.mesh.vertices_O;
    for (int t : model.grasp_regions[r].triangles)
      part.triangles.push_back(model.mesh.triangles[t]);
    RegionSamples samples;
    samples.name = model.grasp_regions[r].name;
    for (const SurfaceSample& s : SampleSurfaceUniform(part, count, seed + r)) {
      samples.points_O.push_back(s.p_O);
      samples.normals_O.push_back(s.n_O);
    }
    // The rest of the surface, as densely: where the region meets it (a handle's roots on a cup's
    // body), a scene point goes to whichever is nearer.
    TriangleMesh rest;
    rest.vertices_O = model.mesh.vertices_O;
    const std::vector<int>& in_region = model.grasp_regions[r].triangles;  // sorted
    for (size_t t = 0; t < model.mesh.triangles.size(); ++t) {
      if (!std::binary_search(in_region.begin(), in_region.end(), static_cast<int>(t))) {
        rest.triangles.push_back(model.mesh.triangles[t]);
      }
    }
    if (!rest.triangles.empty()) {
      const double density = count / std::max(1e-12, ComputeSurfaceArea(part));
      const int rest_count =
          static_cast<int>(std::min(20.0 * count, std::ceil(density * ComputeSurfaceArea(rest))));
      for (const SurfaceSample& s :
           SampleSurfaceUniform(rest, std::max(1, rest_count), seed + 1000 + r)) {
        samples.rest_points_O.push_back(s.p_O);
        samples.rest_normals_O.push_back(s.n_O);
      }
      // Samples buried in the rest of the object are never seen: the capped ends of a cup's
      // handle sit inside its wall, close to the inner wall, and would claim the inner wall's
      // points beside the roots. Candidates lie behind the outward normal of their
      // nearest rest sample (within kBuriedSearchM) by more than kBuriedDepthM; that also holds
      // beside a convex edge (a can's side just below its lid), so a candidate is buried only
      // when the rest of the surface winds round it (generalised winding number > 0.75: about 1
      // inside a closed body, at most about 0.5 beside an edge).
      const PointGrid rest_grid(samples.rest_points_O, kBuriedSearchM);
      size_t kept = 0;
      for (size_t i = 0; i < samples.points_O.size(); ++i) {
        const Eigen::Vector3d& p = samples.points_O[i];
        const int q = rest_grid.Nearest(p);
        const bool candidate =
            q >= 0 &&
            (p - samples.rest_points_O[q]).squaredNorm() < kBuriedSearchM * kBuriedSearchM &&
            (p - samples.rest_points_O[q]).dot(samples.rest_normals_O[q]) < -kBuriedDepthM;
        if (candidate && WindingNumber(rest, p) > 0.75) continue;
        samples.points_O[kept] = samples.points_O[i];
        samples.normals_O[kept] = samples.normals_O[i];
        ++kept;
      }
      samples.points_O.resize(kept);
      samples.normals_O.resize(kept);
    }
    regions.push_back(std::move(samples));
  }
  return regions;
}

void RegionTransferOptions::Validate() const {
  if (!(std::isfinite(d_m) && d_m > 0.0)) {
    throw InputError("", "RegionTransferOptions.d_m",
                     "must be positive, got " + std::to_string(d_m));
  }
  if (!(std::isfinite(occlusion_m) && occlusion_m > 0.0)) {
    throw InputError("", "RegionTransferOptions.occlusion_m",
                     "must be positive, got " + std::to_string(occlusion_m));
  }
  if (min_scene_pixels < 1) {
    throw InputError("", "RegionTransferOptions.min_scene_pixels", "must be at least 1");
  }
  if (!(std::isfinite(self_occlusion_m) && self_occlusion_m > 0.0)) {
    throw InputError("", "RegionTransferOptions.self_occlusion_m",
                     "must be positive, got " + std::to_string(self_occlusion_m));
  }
}

PixelRect ProjectedBoundingRect(const std::vector<Eigen::Vector3d>& points_C,
                                const CameraIntrinsics& intrinsics) {
  PixelBounds bounds;
  int u = 0, v = 0;
  for (const Eigen::Vector3d& p : points_C) {
    if (PixelOf(intrinsics, p, &u, &v)) bounds.Include(u, v);
  }
  return bounds.Rect();
}

namespace {

// Bounding box of the projections of `facing_C` that the depth image does not show to be behind
// something: a reading more than occlusion_m in front of a sample hides it; no reading (a thin
// or grazing surface the sensor dropped) does not.
PixelRect VisibleProjectionRect(const std::vector<Eigen::Vector3d>& facing_C,
                                const RgbdFrame& frame, const RegionTransferOptions& options) {
  const CameraIntrinsics& k = frame.intrinsics;
  PixelBounds bounds;
  int u = 0, v = 0;
  for (const Eigen::Vector3d& p : facing_C) {
    if (!PixelOf(k, p, &u, &v)) continue;
    const float z = frame.depth_m[static_cast<size_t>(v) * k.width_px + u];
    if (IsValidDepth(z) && z < p.z() - options.occlusion_m) continue;  // behind something
    bounds.Include(u, v);
  }
  return bounds.Rect();
}

// The samples of `region_C` that the rest of the posed model does not hide: a z-buffer of the
// rest's facing samples (`rest_C`), each splatted over 3 x 3 pixels, and a sample more than
// `tolerance_m` behind it is hidden. Facing the camera is not enough: a cup's handle behind the
// cup faces the camera through its opening, and its lower root, behind the back wall, would
// claim the inner wall's points under a small pose error. Neither the region nor the rest
// within kSeamM of it hides: on a surface seen at a grazing angle (a can's side from above,
// where its body band meets the walls above it) the depth changes by more than the tolerance
// from one pixel to the next, and the splats would hide a band of the region along the seam.
constexpr double kSeamM = 0.004;

std::vector<Eigen::Vector3d> UnoccludedByModel(const std::vector<Eigen::Vector3d>& region_C,
                                               const std::vector<Eigen::Vector3d>& rest_C,
                                               const CameraIntrinsics& k, double tolerance_m) {
  const PixelRect window = ProjectedBoundingRect(region_C, k);
  if (window.Empty()) return region_C;
  const int x0 = window.x - 1, y0 = window.y - 1, w = window.w + 2, h = window.h + 2;
  std::vector<double> depth(static_cast<size_t>(w) * h, std::numeric_limits<double>::infinity());
  const PointGrid region_grid(region_C, kSeamM);
  int u = 0, v = 0;
  for (const Eigen::Vector3d& p : rest_C) {
    if (!PixelOf(k, p, &u, &v) || region_grid.AnyWithin(p, kSeamM)) continue;
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int x = u + du - x0, y = v + dv - y0;
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        double& z = depth[static_cast<size_t>(y) * w + x];
        z = std::min(z, p.z());
      }
    }
  }
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : region_C) {
    if (PixelOf(k, p, &u, &v) &&
        p.z() > depth[static_cast<size_t>(v - y0) * w + (u - x0)] + tolerance_m) {
      continue;
    }
    out.push_back(p);
  }
  return out;
}

// Eq. 3 for one region: its samples moved by X_CO into transferred->points_C, and those of them
// (and, for nearest_surface, of the rest of the surface) that face the camera.
void PoseRegionSamples(const RegionSamples& region, const Eigen::Isometry3d& X_CO,
                       const RegionTransferOptions& options, TransferredRegion* transferred,
                       std::vector<Eigen::Vector3d>* facing_C,
                       std::vector<Eigen::Vector3d>* rest_facing_C) {
  transferred->points_C.reserve(region.points_O.size());
  MESHGRASP_DEMAND(region.normals_O.empty() || region.normals_O.size() == region.points_O.size());
  for (size_t s = 0; s < region.points_O.size(); ++s) {
    const Eigen::Vector3d p_C = X_CO * region.points_O[s];
    transferred->points_C.push_back(p_C);
    if (region.normals_O.empty() || (X_CO.linear() * region.normals_O[s]).dot(p_C) < 0.0) {
      facing_C->push_back(p_C);
    }
  }
  if (!options.nearest_surface) return;
  MESHGRASP_DEMAND(region.rest_normals_O.empty() ||
                   region.rest_normals_O.size() == region.rest_points_O.size());
  for (size_t s = 0; s < region.rest_points_O.size(); ++s) {
    const Eigen::Vector3d p_C = X_CO * region.rest_points_O[s];
    if (region.rest_normals_O.empty() ||
        (X_CO.linear() * region.rest_normals_O[s]).dot(p_C) < 0.0) {
      rest_facing_C->push_back(p_C);
    }
  }
}

// Fig. 4d: the rectangle of the segment's pixels whose back-projected point lies within d of the
// region's facing samples (and nearer to them than to the rest's), counted in
// transferred->supporting_pixels; with unread_pixels_join, the unread pixels under the facing
// samples join it. Leaves `transferred` untouched when no facing sample projects into the image.
void ClaimScenePixels(const std::vector<Eigen::Vector3d>& facing_C,
                      const std::vector<Eigen::Vector3d>& rest_facing_C, const RgbdFrame& frame,
                      const std::vector<std::uint8_t>& segment_mask,
                      const RegionTransferOptions& options, TransferredRegion* transferred) {
  const CameraIntrinsics& k = frame.intrinsics;
  // Only pixels near the region's projection can be within d of it: search that window.
  const PixelRect window = ProjectedBoundingRect(facing_C, k);
  if (window.Empty()) return;
  const PointGrid rest_grid(rest_facing_C, options.d_m);
  const PointGrid grid(facing_C, options.d_m);
  const int margin = 10;
  PixelBounds bounds;
  for (int v = std::max(0, window.y - margin);
       v < std::min(k.height_px, window.y + window.h + margin); ++v) {
    for (int u = std::max(0, window.x - margin);
         u < std::min(k.width_px, window.x + window.w + margin); ++u) {
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      if (!segment_mask.empty() && segment_mask[i] == 0) continue;
      const float z = frame.depth_m[i];
      if (!IsValidDepth(z)) continue;
      const Eigen::Vector3d p_C = k.BackProject(u, v, z);
      const double squared = grid.NearestSquared(p_C);
      if (squared > options.d_m * options.d_m) continue;
      if (!rest_facing_C.empty() && rest_grid.NearestSquared(p_C) < squared) continue;
      bounds.Include(u, v);
      ++transferred->supporting_pixels;
    }
  }
  if (options.unread_pixels_join && transferred->supporting_pixels >= options.min_scene_pixels) {
    // Pixels without a reading under the region's facing samples: the sensor dropped them
    // (a shadow band, a grazing or thin surface) and nothing contradicts the region there.
    int u = 0, v = 0;
    for (const Eigen::Vector3d& p : facing_C) {
      if (PixelOf(k, p, &u, &v) &&
          !IsValidDepth(frame.depth_m[static_cast<size_t>(v) * k.width_px + u])) {
        bounds.Include(u, v);
      }
    }
  }
  transferred->rect = bounds.Rect();
}

}  // namespace

std::vector<TransferredRegion> TransferGraspRegions(const std::vector<RegionSamples>& regions,
                                                    const Eigen::Isometry3d& X_CO,
                                                    const RgbdFrame& frame,
                                                    const std::vector<std::uint8_t>& segment_mask,
                                                    const RegionTransferOptions& options) {
  options.Validate();
  const CameraIntrinsics& k = frame.intrinsics;
  MESHGRASP_DEMAND(segment_mask.empty() ||
                   segment_mask.size() == static_cast<size_t>(k.width_px) * k.height_px);
  std::vector<TransferredRegion> out;
  for (const RegionSamples& region : regions) {
    TransferredRegion transferred;
    transferred.region = region.name;
    std::vector<Eigen::Vector3d> facing_C, rest_facing_C;
    PoseRegionSamples(region, X_CO, options, &transferred, &facing_C, &rest_facing_C);
    if (options.rule == RegionTransferOptions::Rule::kProjection) {
      transferred.rect = ProjectedBoundingRect(facing_C, k);
      transferred.hidden = transferred.rect.Empty();
      out.push_back(std::move(transferred));
      continue;
    }
    if (options.self_occlusion && !rest_facing_C.empty() && !facing_C.empty()) {
      facing_C = UnoccludedByModel(facing_C, rest_facing_C, k, options.self_occlusion_m);
    }
    ClaimScenePixels(facing_C, rest_facing_C, frame, segment_mask, options, &transferred);
    if (transferred.supporting_pixels < options.min_scene_pixels) {
      transferred.hidden = true;
      transferred.rect =
          options.visible_fallback ? VisibleProjectionRect(facing_C, frame, options) : PixelRect();
    }
    out.push_back(std::move(transferred));
  }
  return out;
}

PixelRect GroundTruthRegionRect(const std::vector<std::uint16_t>& region_mask,
                                const std::vector<std::uint16_t>& instance_mask,
                                std::uint16_t instance, int region_index, int width,
                                int min_visible_pixels, bool* hidden) {
  MESHGRASP_DEMAND(width > 0 && region_mask.size() % width == 0 &&
                   instance_mask.size() == region_mask.size());
  const int height = static_cast<int>(region_mask.size() / width);
  PixelBounds bounds;
  int visible = 0;
  const std::uint16_t label = static_cast<std::uint16_t>(region_index + 1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (instance_mask[i] != instance || region_mask[i] != label) continue;
      bounds.Include(u, v);
      ++visible;
    }
  }
  *hidden = visible < min_visible_pixels;
  return *hidden ? PixelRect() : bounds.Rect();
}

}  // namespace meshgrasp
