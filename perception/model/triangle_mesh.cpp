#include "perception/model/triangle_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>

#include "perception/core/error.h"
#include "perception/core/random.h"

namespace meshgrasp {

AxisAlignedBox ComputeBoundingBox(const TriangleMesh& mesh) {
  MESHGRASP_DEMAND(!mesh.vertices_O.empty());
  AxisAlignedBox box{mesh.vertices_O.front(), mesh.vertices_O.front()};
  for (const Eigen::Vector3d& v : mesh.vertices_O) {
    box.min = box.min.cwiseMin(v);
    box.max = box.max.cwiseMax(v);
  }
  return box;
}

double ComputeSignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
    const Eigen::Vector3d& b = mesh.vertices_O[t[1]];
    const Eigen::Vector3d& c = mesh.vertices_O[t[2]];
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

double ComputeSurfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
    area += 0.5 * (mesh.vertices_O[t[1]] - a).cross(mesh.vertices_O[t[2]] - a).norm();
  }
  return area;
}

Eigen::Vector3d TriangleNormal(const TriangleMesh& mesh, int index) {
  const Eigen::Vector3i& t = mesh.triangles.at(index);
  const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
  const Eigen::Vector3d n = (mesh.vertices_O[t[1]] - a).cross(mesh.vertices_O[t[2]] - a);
  const double norm = n.norm();
  return norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
}

WatertightReport CheckWatertight(const TriangleMesh& mesh) {
  // For each undirected edge (lo, hi): how often it is traversed lo->hi and hi->lo.
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k];
      const int b = t[(k + 1) % 3];
      auto& count = edges[{std::min(a, b), std::max(a, b)}];
      (a < b ? count.first : count.second) += 1;
    }
  }
  WatertightReport report;
  for (const auto& [edge, count] : edges) {
    const int uses = count.first + count.second;
    if (uses == 1) ++report.boundary_edges;
    if (uses > 2) ++report.non_manifold_edges;
    if (uses == 2 && count.first != 1) ++report.inconsistent_edges;
  }
  report.watertight = !mesh.triangles.empty() && report.boundary_edges == 0 &&
                      report.non_manifold_edges == 0 && report.inconsistent_edges == 0;
  return report;
}

double ComputeDiameter(const TriangleMesh& mesh) {
  double max_squared = 0.0;
  const auto& v = mesh.vertices_O;
  for (size_t i = 0; i < v.size(); ++i) {
    for (size_t j = i + 1; j < v.size(); ++j) {
      max_squared = std::max(max_squared, (v[i] - v[j]).squaredNorm());
    }
  }
  return std::sqrt(max_squared);
}

std::vector<SurfaceSample> SampleSurfaceUniform(const TriangleMesh& mesh, int count,
                                                std::uint64_t seed) {
  MESHGRASP_DEMAND(count >= 0);
  std::vector<double> cumulative_area;
  cumulative_area.reserve(mesh.triangles.size());
  double total = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
    total += 0.5 * (mesh.vertices_O[t[1]] - a).cross(mesh.vertices_O[t[2]] - a).norm();
    cumulative_area.push_back(total);
  }
  std::vector<SurfaceSample> samples;
  if (total <= 0.0) return samples;
  samples.reserve(count);
  Random random(seed);
  const auto uniform01 = [&random]() { return random.Uniform(); };
  for (int i = 0; i < count; ++i) {
    const double pick = uniform01() * total;
    const int index =
        static_cast<int>(std::upper_bound(cumulative_area.begin(), cumulative_area.end(), pick) -
                         cumulative_area.begin());
    const int triangle = std::min(index, static_cast<int>(mesh.triangles.size()) - 1);
    const Eigen::Vector3i& t = mesh.triangles[triangle];
    double r1 = std::sqrt(uniform01());
    double r2 = uniform01();
    const Eigen::Vector3d p = (1.0 - r1) * mesh.vertices_O[t[0]] +
                              r1 * (1.0 - r2) * mesh.vertices_O[t[1]] +
                              r1 * r2 * mesh.vertices_O[t[2]];
    samples.push_back({p, TriangleNormal(mesh, triangle), triangle});
  }
  return samples;
}

int WeldVertices(TriangleMesh* mesh, double tolerance_m, std::vector<int>* kept_triangles) {
  MESHGRASP_DEMAND(mesh != nullptr && tolerance_m > 0.0);
  // Snap to a grid of cell `tolerance_m`; vertices in the same or a neighbouring cell within the
  // tolerance are merged into the first one seen (so the result is deterministic).
  using Key = std::tuple<long long, long long, long long>;
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<long long>()(std::get<0>(k)) * 73856093u ^
             std::hash<long long>()(std::get<1>(k)) * 19349663u ^
             std::hash<long long>()(std::get<2>(k)) * 83492791u;
    }
  };
  std::unordered_map<Key, std::vector<int>, KeyHash> grid;
  std::vector<int> remap(mesh->vertices_O.size());
  std::vector<Eigen::Vector3d> kept;
  for (size_t i = 0; i < mesh->vertices_O.size(); ++i) {
    const Eigen::Vector3d& v = mesh->vertices_O[i];
    const Key key{std::llround(v.x() / tolerance_m), std::llround(v.y() / tolerance_m),
                  std::llround(v.z() / tolerance_m)};
    int found = -1;
    for (long long dx = -1; dx <= 1 && found < 0; ++dx) {
      for (long long dy = -1; dy <= 1 && found < 0; ++dy) {
        for (long long dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it =
              grid.find({std::get<0>(key) + dx, std::get<1>(key) + dy, std::get<2>(key) + dz});
          if (it == grid.end()) continue;
          for (int candidate : it->second) {
            if ((kept[candidate] - v).norm() <= tolerance_m) {
              found = candidate;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      found = static_cast<int>(kept.size());
      kept.push_back(v);
      grid[key].push_back(found);
    }
    remap[i] = found;
  }
  std::vector<Eigen::Vector3i> triangles;
  triangles.reserve(mesh->triangles.size());
  int dropped = 0;
  if (kept_triangles != nullptr) kept_triangles->clear();
  for (size_t i = 0; i < mesh->triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh->triangles[i];
    const Eigen::Vector3i r(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) {
      ++dropped;
      continue;
    }
    triangles.push_back(r);
    if (kept_triangles != nullptr) kept_triangles->push_back(static_cast<int>(i));
  }
  mesh->vertices_O = std::move(kept);
  mesh->triangles = std::move(triangles);
  return dropped;
}

int AppendMesh(const TriangleMesh& part, TriangleMesh* mesh) {
  MESHGRASP_DEMAND(mesh != nullptr);
  const int offset = static_cast<int>(mesh->vertices_O.size());
  const int first = static_cast<int>(mesh->triangles.size());
  mesh->vertices_O.insert(mesh->vertices_O.end(), part.vertices_O.begin(), part.vertices_O.end());
  for (const Eigen::Vector3i& t : part.triangles) {
    mesh->triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  }
  return first;
}

}  // namespace meshgrasp
