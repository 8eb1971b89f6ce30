#include "perception/model/mesh_primitives.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "perception/core/error.h"

namespace meshgrasp {

void LabelledMesh::Append(const LabelledMesh& part) {
  AppendMesh(part.mesh, &mesh);
  labels.insert(labels.end(), part.labels.begin(), part.labels.end());
}

std::vector<int> LabelledMesh::TrianglesWithLabel(int label) const {
  std::vector<int> triangles;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) triangles.push_back(static_cast<int>(i));
  }
  return triangles;
}

LabelledMesh RevolveProfile(const std::vector<ProfilePoint>& profile,
                            const std::vector<int>& segment_labels, int angular_segments) {
  MESHGRASP_DEMAND(profile.size() >= 3 && segment_labels.size() + 1 == profile.size());
  MESHGRASP_DEMAND(angular_segments >= 3);
  MESHGRASP_DEMAND(profile.front().r_m == 0.0 && profile.back().r_m == 0.0);
  LabelledMesh out;
  // ring[i][j]: vertex of profile point i at angle j (poles have one vertex, repeated).
  std::vector<std::vector<int>> ring(profile.size());
  for (size_t i = 0; i < profile.size(); ++i) {
    const ProfilePoint& p = profile[i];
    const bool pole = (i == 0 || i + 1 == profile.size());
    MESHGRASP_DEMAND(pole || p.r_m > 0.0);
    if (pole) {
      const int index = static_cast<int>(out.mesh.vertices_O.size());
      out.mesh.vertices_O.emplace_back(0.0, 0.0, p.z_m);
      ring[i].assign(angular_segments, index);
      continue;
    }
    for (int j = 0; j < angular_segments; ++j) {
      const double angle = 2.0 * M_PI * j / angular_segments;
      ring[i].push_back(static_cast<int>(out.mesh.vertices_O.size()));
      out.mesh.vertices_O.emplace_back(p.r_m * std::cos(angle), p.r_m * std::sin(angle), p.z_m);
    }
  }
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    for (int j = 0; j < angular_segments; ++j) {
      const int k = (j + 1) % angular_segments;
      const int a0 = ring[i][j], a1 = ring[i][k], b0 = ring[i + 1][j], b1 = ring[i + 1][k];
      // The quad (a0, a1, b1, b0) faces outwards when the profile goes up the outside wall and
      // the angle increases counter-clockwise; at a pole one of its triangles collapses.
      if (a0 != a1) {
        out.mesh.triangles.emplace_back(a0, a1, b1);
        out.labels.push_back(segment_labels[i]);
      }
      if (b0 != b1) {
        out.mesh.triangles.emplace_back(a0, b1, b0);
        out.labels.push_back(segment_labels[i]);
      }
    }
  }
  return out;
}

void RefineProfile(double max_length_m, std::vector<ProfilePoint>* profile,
                   std::vector<int>* segment_labels) {
  MESHGRASP_DEMAND(max_length_m > 0.0 && profile->size() == segment_labels->size() + 1);
  std::vector<ProfilePoint> points{profile->front()};
  std::vector<int> labels;
  for (size_t i = 0; i + 1 < profile->size(); ++i) {
    const ProfilePoint& a = (*profile)[i];
    const ProfilePoint& b = (*profile)[i + 1];
    const double length = std::hypot(b.r_m - a.r_m, b.z_m - a.z_m);
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / max_length_m - 1e-9)));
    for (int p = 1; p <= pieces; ++p) {
      const double s = static_cast<double>(p) / pieces;
      points.push_back({a.r_m + s * (b.r_m - a.r_m), a.z_m + s * (b.z_m - a.z_m)});
      labels.push_back((*segment_labels)[i]);
    }
  }
  *profile = std::move(points);
  *segment_labels = std::move(labels);
}

LabelledMesh SweepTube(const std::vector<Eigen::Vector3d>& centerline,
                       const Eigen::Vector3d& binormal, double radius_m, int sides, int tube_label,
                       int cap_label) {
  MESHGRASP_DEMAND(centerline.size() >= 2 && sides >= 3 && radius_m > 0.0);
  const Eigen::Vector3d b = binormal.normalized();
  LabelledMesh out;
  const int rings = static_cast<int>(centerline.size());
  for (int k = 0; k < rings; ++k) {
    // Tangent by central differences; the in-plane normal is perpendicular to it and to b.
    const Eigen::Vector3d& prev = centerline[std::max(0, k - 1)];
    const Eigen::Vector3d& next = centerline[std::min(rings - 1, k + 1)];
    const Eigen::Vector3d tangent = (next - prev).normalized();
    const Eigen::Vector3d normal = b.cross(tangent).normalized();
    for (int s = 0; s < sides; ++s) {
      const double angle = 2.0 * M_PI * s / sides;
      out.mesh.vertices_O.push_back(centerline[k] +
                                    radius_m * (std::cos(angle) * normal + std::sin(angle) * b));
    }
  }
  const auto vertex = [sides](int k, int s) { return k * sides + (s % sides); };
  for (int k = 0; k + 1 < rings; ++k) {
    for (int s = 0; s < sides; ++s) {
      out.mesh.triangles.emplace_back(vertex(k, s), vertex(k + 1, s), vertex(k + 1, s + 1));
      out.mesh.triangles.emplace_back(vertex(k, s), vertex(k + 1, s + 1), vertex(k, s + 1));
      out.labels.push_back(tube_label);
      out.labels.push_back(tube_label);
    }
  }
  // Flat caps as fans around the end points of the centerline.
  const int start_center = static_cast<int>(out.mesh.vertices_O.size());
  out.mesh.vertices_O.push_back(centerline.front());
  const int end_center = start_center + 1;
  out.mesh.vertices_O.push_back(centerline.back());
  for (int s = 0; s < sides; ++s) {
    // Winding opposite to the wall's along each rim edge, so every edge is used once each way.
    out.mesh.triangles.emplace_back(start_center, vertex(0, s), vertex(0, s + 1));
    out.mesh.triangles.emplace_back(end_center, vertex(rings - 1, s + 1), vertex(rings - 1, s));
    out.labels.push_back(cap_label);
    out.labels.push_back(cap_label);
  }
  OrientOutward(&out.mesh);
  return out;
}

LabelledMesh GridBox(const Eigen::Vector3d& size_m, const Eigen::Vector3d& center_m,
                     double cell_m) {
  MESHGRASP_DEMAND((size_m.array() > 0.0).all() && cell_m > 0.0);
  LabelledMesh out;
  const Eigen::Vector3d half = 0.5 * size_m;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u_axis = (axis + 1) % 3;
      const int v_axis = (axis + 2) % 3;
      const int nu = std::max(1, static_cast<int>(std::ceil(size_m[u_axis] / cell_m - 1e-9)));
      const int nv = std::max(1, static_cast<int>(std::ceil(size_m[v_axis] / cell_m - 1e-9)));
      const int first = static_cast<int>(out.mesh.vertices_O.size());
      for (int i = 0; i <= nu; ++i) {
        for (int j = 0; j <= nv; ++j) {
          Eigen::Vector3d p = center_m;
          p[axis] += side == 0 ? -half[axis] : half[axis];
          p[u_axis] += -half[u_axis] + size_m[u_axis] * i / nu;
          p[v_axis] += -half[v_axis] + size_m[v_axis] * j / nv;
          out.mesh.vertices_O.push_back(p);
        }
      }
      const auto index = [&](int i, int j) { return first + i * (nv + 1) + j; };
      for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
          // (u, v, axis) is right-handed, so (i,j)->(i+1,j)->(i+1,j+1) faces +axis.
          Eigen::Vector3i t0(index(i, j), index(i + 1, j), index(i + 1, j + 1));
          Eigen::Vector3i t1(index(i, j), index(i + 1, j + 1), index(i, j + 1));
          if (side == 0) {
            std::swap(t0[1], t0[2]);
            std::swap(t1[1], t1[2]);
          }
          out.mesh.triangles.push_back(t0);
          out.mesh.triangles.push_back(t1);
          out.labels.push_back(2 * axis + side);
          out.labels.push_back(2 * axis + side);
        }
      }
    }
  }
  // Faces share their border vertices only after welding (exact coordinates coincide up to
  // rounding, far below the tolerance).
  std::vector<int> kept;
  WeldVertices(&out.mesh, 1e-9, &kept);
  std::vector<int> labels;
  for (int k : kept) labels.push_back(out.labels[k]);
  out.labels = std::move(labels);
  return out;
}

TriangleMesh Icosphere(const Eigen::Vector3d& radii, int levels) {
  MESHGRASP_DEMAND(levels >= 0 && (radii.array() > 0.0).all());
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.vertices_O = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                     {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  mesh.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (Eigen::Vector3d& v : mesh.vertices_O) v.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      mesh.vertices_O.push_back((mesh.vertices_O[a] + mesh.vertices_O[b]).normalized());
      const int index = static_cast<int>(mesh.vertices_O.size()) - 1;
      midpoints[key] = index;
      return index;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const Eigen::Vector3i& tri : mesh.triangles) {
      const int ab = midpoint(tri[0], tri[1]);
      const int bc = midpoint(tri[1], tri[2]);
      const int ca = midpoint(tri[2], tri[0]);
      finer.emplace_back(tri[0], ab, ca);
      finer.emplace_back(tri[1], bc, ab);
      finer.emplace_back(tri[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    mesh.triangles = std::move(finer);
  }
  for (Eigen::Vector3d& v : mesh.vertices_O) v = v.cwiseProduct(radii);
  return mesh;
}

void OrientOutward(TriangleMesh* mesh) {
  if (ComputeSignedVolume(*mesh) >= 0.0) return;
  for (Eigen::Vector3i& t : mesh->triangles) std::swap(t[1], t[2]);
}

}  // namespace meshgrasp
