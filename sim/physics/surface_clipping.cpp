#include "sim/physics/surface_clipping.h"

#include <algorithm>

namespace meshgrasp::sim {

Wireframe MakeWireframe(const PolygonSoup& surface) {
  const std::vector<Eigen::Vector3d>& v = surface.vertices;
  std::vector<int> order(v.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const auto less = [&v](int a, int b) {
    return std::lexicographical_compare(v[a].data(), v[a].data() + 3, v[b].data(), v[b].data() + 3);
  };
  std::sort(order.begin(), order.end(), less);
  Wireframe wireframe;
  std::vector<int> id(v.size());
  for (size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || v[order[i]] != v[order[i - 1]]) wireframe.points.push_back(v[order[i]]);
    id[order[i]] = static_cast<int>(wireframe.points.size()) - 1;
  }
  for (int p = 0; p < surface.size(); ++p) {
    const int first = surface.starts[p], end = surface.starts[p + 1];
    for (int i = first; i < end; ++i) {
      const int a = id[i], b = id[i + 1 < end ? i + 1 : first];
      if (a != b) wireframe.edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(wireframe.edges.begin(), wireframe.edges.end());
  wireframe.edges.erase(std::unique(wireframe.edges.begin(), wireframe.edges.end()),
                        wireframe.edges.end());
  return wireframe;
}

Eigen::Vector3d IntersectAxisPlane(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int axis,
                                   double position) {
  const bool swap = std::lexicographical_compare(b.data(), b.data() + 3, a.data(), a.data() + 3);
  const Eigen::Vector3d& p = swap ? b : a;
  const Eigen::Vector3d& q = swap ? a : b;
  const double sp = p[axis] - position, sq = q[axis] - position;
  Eigen::Vector3d x = p + (sp / (sp - sq)) * (q - p);
  x[axis] = position;
  return x;
}

void SplitPoints(const Wireframe& surface, int axis, double position,
                 std::vector<Eigen::Vector3d>* below, std::vector<Eigen::Vector3d>* above) {
  below->clear();
  above->clear();
  for (const Eigen::Vector3d& p : surface.points) {
    if (p[axis] <= position) below->push_back(p);
    if (p[axis] >= position) above->push_back(p);
  }
  for (const auto& [ia, ib] : surface.edges) {
    const Eigen::Vector3d& a = surface.points[ia];
    const Eigen::Vector3d& b = surface.points[ib];
    const double sa = a[axis] - position, sb = b[axis] - position;
    if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) {
      const Eigen::Vector3d x = IntersectAxisPlane(a, b, axis, position);
      below->push_back(x);
      above->push_back(x);
    }
  }
}

void ClipSurface(const PolygonSoup& surface, int axis, double position, PolygonSoup* below,
                 PolygonSoup* above) {
  for (int p = 0; p < surface.size(); ++p) {
    const int first = surface.starts[p], end = surface.starts[p + 1];
    for (int side = 0; side < 2; ++side) {
      PolygonSoup* out = side == 0 ? below : above;
      const double sign = side == 0 ? 1.0 : -1.0;  // keep sign * (x - position) <= 0
      const size_t before = out->vertices.size();
      for (int i = first; i < end; ++i) {
        const Eigen::Vector3d& a = surface.vertices[i];
        const Eigen::Vector3d& b = surface.vertices[i + 1 < end ? i + 1 : first];
        const double sa = sign * (a[axis] - position), sb = sign * (b[axis] - position);
        if (sa <= 0.0) out->vertices.push_back(a);
        if ((sa < 0.0 && sb > 0.0) || (sa > 0.0 && sb < 0.0)) {
          out->vertices.push_back(IntersectAxisPlane(a, b, axis, position));
        }
      }
      if (out->vertices.size() - before >= 3) {
        out->Close();
      } else {
        out->vertices.resize(before);
      }
    }
  }
}

}  // namespace meshgrasp::sim
