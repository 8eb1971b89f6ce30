#include "tools/objectgen/scan_like.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "perception/core/random.h"

namespace meshgrasp::objectgen {
namespace {

TriangleMesh Subdivide(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.vertices_O = mesh.vertices_O;
  std::map<std::pair<int, int>, int> midpoints;
  const auto midpoint = [&](int a, int b) {
    const std::pair<int, int> key = std::minmax(a, b);
    const auto found = midpoints.find(key);
    if (found != midpoints.end()) return found->second;
    out.vertices_O.push_back(0.5 * (mesh.vertices_O[a] + mesh.vertices_O[b]));
    const int index = static_cast<int>(out.vertices_O.size()) - 1;
    midpoints.emplace(key, index);
    return index;
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
    out.triangles.emplace_back(t[0], ab, ca);
    out.triangles.emplace_back(ab, t[1], bc);
    out.triangles.emplace_back(ca, bc, t[2]);
    out.triangles.emplace_back(ab, bc, ca);
  }
  return out;
}

std::vector<Eigen::Vector3d> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices_O.size(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.vertices_O[t[1]] - mesh.vertices_O[t[0]])
                                  .cross(mesh.vertices_O[t[2]] - mesh.vertices_O[t[0]]);
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;  // area-weighted
  }
  for (Eigen::Vector3d& n : normals) {
    if (n.norm() > 0.0) n.normalize();
  }
  return normals;
}

}  // namespace

TriangleMesh MakeScanLike(const TriangleMesh& clean, const ScanLikeOptions& options) {
  Random random(options.seed);
  TriangleMesh mesh = clean;
  WeldVertices(&mesh, 1e-7);
  for (int k = 0; k < options.subdivisions; ++k) mesh = Subdivide(mesh);
  const std::vector<Eigen::Vector3d> normals = VertexNormals(mesh);
  // The bulge's centre and the holes' centres: surface points, drawn first.
  const std::vector<SurfaceSample> centres =
      SampleSurfaceUniform(mesh, options.holes + 1, random.Fork());
  for (size_t i = 0; i < mesh.vertices_O.size(); ++i) {
    Eigen::Vector3d& v = mesh.vertices_O[i];
    const double distance = (v - centres.back().p_O).norm();
    double push = options.noise_m * random.Normal();
    if (distance < options.bulge_radius_m) {
      const double s = distance / options.bulge_radius_m;
      push += options.bulge_height_m * 0.5 * (1.0 + std::cos(M_PI * s));
    }
    v += push * normals[i];
  }
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d c =
        (mesh.vertices_O[t[0]] + mesh.vertices_O[t[1]] + mesh.vertices_O[t[2]]) / 3.0;
    bool in_hole = false;
    for (int h = 0; h < options.holes; ++h) {
      in_hole |= (c - centres[h].p_O).norm() < options.hole_radius_m;
    }
    if (!in_hole) kept.push_back(t);
  }
  mesh.triangles = std::move(kept);
  const int count = static_cast<int>(mesh.triangles.size());
  for (int k = 0; k < options.zero_area_triangles; ++k) {  // on an edge's midpoint: no area
    const Eigen::Vector3i t = mesh.triangles[random.Index(count)];
    mesh.vertices_O.push_back(0.5 * (mesh.vertices_O[t[0]] + mesh.vertices_O[t[1]]));
    mesh.triangles.emplace_back(t[0], t[1], static_cast<int>(mesh.vertices_O.size()) - 1);
  }
  for (int k = 0; k < options.fins; ++k) {  // a third triangle on an edge: non-manifold
    const Eigen::Vector3i t = mesh.triangles[random.Index(count)];
    const Eigen::Vector3d& a = mesh.vertices_O[t[0]];
    const Eigen::Vector3d& b = mesh.vertices_O[t[1]];
    const Eigen::Vector3d n = (b - a).cross(mesh.vertices_O[t[2]] - a).normalized();
    mesh.vertices_O.push_back(0.5 * (a + b) + 0.001 * n);
    mesh.triangles.emplace_back(t[1], t[0], static_cast<int>(mesh.vertices_O.size()) - 1);
  }
  for (int k = 0; k < options.repeated_triangles; ++k) {
    mesh.triangles.push_back(mesh.triangles[random.Index(count)]);
  }
  Eigen::Isometry3d X_SO = Eigen::Isometry3d::Identity();
  X_SO.linear() = (Eigen::AngleAxisd(options.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(options.tilt_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  X_SO.translation() = options.offset_m;
  for (Eigen::Vector3d& v : mesh.vertices_O) v = X_SO * v;
  return mesh;
}

}  // namespace meshgrasp::objectgen
