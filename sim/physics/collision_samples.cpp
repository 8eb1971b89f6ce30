#include "sim/physics/collision_samples.h"

#include <algorithm>
#include <cmath>

#include "perception/core/random.h"
#include "sim/physics/collision_shapes.h"
#include "sim/physics/convex_hull.h"

namespace meshgrasp::sim {

CollisionVolumeSamples SampleCollisionVolume(const TriangleMesh& mesh, int count,
                                             std::uint64_t seed, const PhysicsOptions& physics) {
  CollisionShapeOptions options;
  options.collision_margin_m = physics.collision_margin_m;
  const CollisionGeometry geometry = BuildCollisionGeometry(mesh, options);
  CollisionVolumeSamples samples;
  samples.kind = geometry.kind;
  samples.build_seconds = geometry.build_time_s;
  Random random(seed);
  // Each part as vertices (B) and planes; a box as its eight corners.
  std::vector<std::vector<Eigen::Vector3d>> parts;
  if (geometry.kind == CollisionShapeKind::kBox) {
    std::vector<Eigen::Vector3d> corners;
    for (int k = 0; k < 8; ++k) {
      corners.push_back(geometry.box_half_extents_m.cwiseProduct(
          Eigen::Vector3d((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1)));
    }
    parts.push_back(corners);
  } else {
    for (const ConvexPart& part : geometry.parts) parts.push_back(part.vertices_B);
  }
  samples.parts = static_cast<int>(parts.size());
  std::vector<Hull> hulls;
  double total = 0.0;
  for (const auto& vertices : parts) {
    hulls.push_back(MakeHull(vertices));
    total += hulls.back().volume_m3;
  }
  for (size_t p = 0; p < hulls.size(); ++p) {
    const Hull& hull = hulls[p];
    for (const Eigen::Vector3d& v : parts[p]) samples.points_O.push_back(geometry.X_OB * v);
    if (hull.planes.empty() || !(total > 0.0)) continue;
    Eigen::Vector3d low = parts[p].front(), high = parts[p].front();
    for (const Eigen::Vector3d& v : parts[p]) {
      low = low.cwiseMin(v);
      high = high.cwiseMax(v);
    }
    const int wanted = static_cast<int>(std::ceil(count * hull.volume_m3 / total));
    // Rejection from the part's box: a hull fills at least a few percent of its box, so a
    // bounded number of tries suffices.
    for (int tries = 0, kept = 0; kept < wanted && tries < 50 * wanted; ++tries) {
      const Eigen::Vector3d q(random.Uniform(low.x(), high.x()), random.Uniform(low.y(), high.y()),
                              random.Uniform(low.z(), high.z()));
      const bool inside = std::all_of(
          hull.planes.begin(), hull.planes.end(),
          [&](const Eigen::Vector4d& plane) { return plane.head<3>().dot(q) <= plane[3]; });
      if (!inside) continue;
      samples.points_O.push_back(geometry.X_OB * q);
      ++kept;
    }
  }
  return samples;
}

}  // namespace meshgrasp::sim
