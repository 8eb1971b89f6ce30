#include "sim/physics/convex_hull.h"

// Bullet's hull computer: exact and robust, in double precision.
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <utility>

namespace meshgrasp::sim {

double ComputeHull(const std::vector<Eigen::Vector3d>& points, double shrink_m, Hull* hull) {
  *hull = Hull();
  if (points.size() < 4) {
    hull->vertices = points;
    return 0.0;
  }
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "packed Vector3d expected");
  btConvexHullComputer computer;
  double applied =
      computer.compute(points[0].data(), static_cast<int>(sizeof(Eigen::Vector3d)),
                       static_cast<int>(points.size()), shrink_m, shrink_m > 0.0 ? 0.5 : 0.0);
  if (applied < 0.0) {  // shrinking emptied it (cannot happen with the clamp, but be safe)
    computer.compute(points[0].data(), static_cast<int>(sizeof(Eigen::Vector3d)),
                     static_cast<int>(points.size()), 0.0, 0.0);
    applied = 0.0;
  }
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const btVector3& v = computer.vertices[i];
    hull->vertices.emplace_back(v.x(), v.y(), v.z());
  }
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : hull->vertices) center += v;
  if (!hull->vertices.empty()) center /= static_cast<double>(hull->vertices.size());
  double volume = 0.0;
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    const btConvexHullComputer::Edge* edge = first;
    // Newell's normal: robust for the planar n-gons the computer returns.
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    Eigen::Vector3d face_center = Eigen::Vector3d::Zero();
    int count = 0;
    do {
      const Eigen::Vector3d& a = hull->vertices[edge->getSourceVertex()];
      const Eigen::Vector3d& b = hull->vertices[edge->getTargetVertex()];
      newell += (a - center).cross(b - center);
      face_center += a;
      ++count;
      edge = edge->getNextEdgeOfFace();
    } while (edge != first);
    const double twice_area = newell.norm();
    if (count < 3 || twice_area <= 0.0) continue;
    Eigen::Vector3d n = newell / twice_area;
    face_center /= count;
    if (n.dot(face_center - center) < 0.0) n = -n;  // outward, whatever the traversal sense
    const double d = n.dot(face_center);
    hull->planes.emplace_back(n.x(), n.y(), n.z(), d);
    volume += 0.5 * twice_area * n.dot(face_center - center) / 3.0;
  }
  hull->volume_m3 = volume;
  return applied;
}

Hull MakeHull(const std::vector<Eigen::Vector3d>& points) {
  Hull hull;
  ComputeHull(points, 0.0, &hull);
  return hull;
}

// Quickhull-like rounds: each face of the kept hull takes the vertex farthest outside it if that
// is at least half the round's worst distance, so rounds are few but the choice stays close to
// one-vertex-at-a-time greedy.
std::vector<Eigen::Vector3d> ReduceHullVertices(const std::vector<Eigen::Vector3d>& vertices,
                                                int max_vertices, double tolerance_m) {
  if (static_cast<int>(vertices.size()) <= max_vertices) return vertices;
  std::vector<bool> kept(vertices.size(), false);
  std::vector<Eigen::Vector3d> selection;
  const auto keep = [&](size_t index) {
    if (!kept[index]) {
      kept[index] = true;
      selection.push_back(vertices[index]);
    }
  };
  // Seed with the extremes along the axes and the diagonals: a well-spread start.
  const Eigen::Vector3d directions[] = {{1, 0, 0},   {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
                                        {0, 0, 1},   {0, 0, -1}, {1, 1, 1}, {-1, -1, 1},
                                        {1, -1, -1}, {-1, 1, -1}};
  for (const Eigen::Vector3d& direction : directions) {
    size_t best = 0;
    for (size_t i = 1; i < vertices.size(); ++i) {
      if (vertices[i].dot(direction) > vertices[best].dot(direction)) best = i;
    }
    keep(best);
  }
  while (static_cast<int>(selection.size()) < max_vertices) {
    const Hull hull = MakeHull(selection);
    if (hull.planes.empty()) break;  // degenerate (flat) selection: give up reducing
    // Per face, the vertex farthest outside it (among those for which it is the worst face).
    std::vector<std::pair<double, size_t>> farthest(hull.planes.size(), {tolerance_m, 0});
    std::vector<bool> found(hull.planes.size(), false);
    for (size_t i = 0; i < vertices.size(); ++i) {
      if (kept[i]) continue;
      double worst = -std::numeric_limits<double>::infinity();
      size_t face = 0;
      for (size_t f = 0; f < hull.planes.size(); ++f) {
        const double distance = hull.planes[f].head<3>().dot(vertices[i]) - hull.planes[f][3];
        if (distance > worst) {
          worst = distance;
          face = f;
        }
      }
      if (worst > farthest[face].first) {
        farthest[face] = {worst, i};
        found[face] = true;
      }
    }
    std::vector<std::pair<double, size_t>> additions;
    for (size_t f = 0; f < farthest.size(); ++f) {
      if (found[f]) additions.push_back(farthest[f]);
    }
    if (additions.empty()) break;
    std::sort(additions.begin(), additions.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    // Only those nearly as far out as the farthest: close to one-at-a-time greedy quality.
    const double cutoff = 0.5 * additions.front().first;
    for (const auto& addition : additions) {
      if (static_cast<int>(selection.size()) >= max_vertices || addition.first < cutoff) break;
      keep(addition.second);
    }
  }
  return selection;
}

std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points) {
  return MakeHull(points).planes;
}

}  // namespace meshgrasp::sim
