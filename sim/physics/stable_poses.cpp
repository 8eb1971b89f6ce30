#include "sim/physics/stable_poses.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "perception/core/error.h"
#include "sim/physics/convex_hull.h"

namespace meshgrasp::sim {
namespace {

// Andrew's monotone chain: the convex hull of 2-D points, counter-clockwise, as indices.
std::vector<int> ConvexHull2d(const std::vector<Eigen::Vector2d>& points) {
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return points[a].x() < points[b].x() ||
           (points[a].x() == points[b].x() && points[a].y() < points[b].y());
  });
  const auto cross = [&](int o, int a, int b) {
    const Eigen::Vector2d oa = points[a] - points[o], ob = points[b] - points[o];
    return oa.x() * ob.y() - oa.y() * ob.x();
  };
  std::vector<int> hull(2 * order.size());
  int k = 0;
  for (int i : order) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], i) <= 0) --k;
    hull[k++] = i;
  }
  for (int j = static_cast<int>(order.size()) - 2, lower = k + 1; j >= 0; --j) {
    const int i = order[j];
    while (k >= lower && cross(hull[k - 2], hull[k - 1], i) <= 0) --k;
    hull[k++] = i;
  }
  hull.resize(std::max(0, k - 1));
  return hull;
}

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee 1983).
double TriangleSolidAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = std::abs(a.dot(b.cross(c)));
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

// A face of the hull: its plane and its polygon (hull vertices, counter-clockwise about n).
struct Facet {
  Eigen::Vector3d n;
  double d = 0.0;
  std::vector<Eigen::Vector3d> polygon;
  double solid_angle = 0.0;
  bool stable = false;
  int tips_to = -1;  // the facet it tips onto, when unstable
};

}  // namespace

std::vector<StablePose> ComputeStablePoses(const TriangleMesh& mesh, const Eigen::Vector3d& p_OC,
                                           const StablePoseOptions& options) {
  const Hull hull = MakeHull(mesh.vertices_O);
  if (hull.planes.empty()) {
    throw InputError("", "mesh", "spans no volume: no stable pose on a table");
  }
  const double size = ComputeBoundingBox(mesh).Size().norm();
  const double tolerance = 1e-5 + 1e-4 * size;
  // Coplanar planes are one facet.
  std::vector<Facet> facets;
  for (const Eigen::Vector4d& plane : hull.planes) {
    const Eigen::Vector3d n = plane.head<3>();
    bool merged = false;
    for (const Facet& f : facets) {
      if (f.n.dot(n) > std::cos(0.2 * M_PI / 180.0) && std::abs(f.d - plane[3]) < tolerance) {
        merged = true;
        break;
      }
    }
    if (!merged) facets.push_back({n, plane[3], {}, 0.0, false, -1});
  }
  double total_angle = 0.0;
  for (Facet& f : facets) {
    const Eigen::Vector3d u = f.n.unitOrthogonal();
    const Eigen::Vector3d w = f.n.cross(u);
    std::vector<Eigen::Vector3d> on;
    for (const Eigen::Vector3d& v : hull.vertices) {
      if (std::abs(f.n.dot(v) - f.d) < tolerance) on.push_back(v);
    }
    std::vector<Eigen::Vector2d> flat;
    for (const Eigen::Vector3d& v : on) flat.emplace_back(u.dot(v), w.dot(v));
    for (int i : ConvexHull2d(flat)) f.polygon.push_back(on[i]);
    if (f.polygon.size() < 3) continue;
    for (size_t i = 1; i + 1 < f.polygon.size(); ++i) {
      f.solid_angle +=
          TriangleSolidAngle(f.polygon[0] - p_OC, f.polygon[i] - p_OC, f.polygon[i + 1] - p_OC);
    }
    total_angle += f.solid_angle;
    // Stable when the centre of mass projects inside the polygon (counter-clockwise in (u, w),
    // whose normal u x w = n).
    const Eigen::Vector3d q = p_OC - (f.n.dot(p_OC) - f.d) * f.n;
    double worst = -1.0;  // the largest distance of q outside an edge
    int worst_edge = -1;
    for (size_t i = 0; i < f.polygon.size(); ++i) {
      const Eigen::Vector3d& a = f.polygon[i];
      const Eigen::Vector3d& b = f.polygon[(i + 1) % f.polygon.size()];
      const Eigen::Vector3d edge = (b - a).normalized();
      const Eigen::Vector3d outward = edge.cross(f.n);  // in the plane, away from the polygon
      const double outside = outward.dot(q - a);
      if (outside > worst) {
        worst = outside;
        worst_edge = static_cast<int>(i);
      }
    }
    f.stable = worst <= 0.0;
    f.tips_to = f.stable ? -1 : worst_edge;  // an edge for now; the facet below
  }
  if (!(total_angle > 0.0)) throw InputError("", "mesh", "its convex hull has no faces");
  // The neighbour across the tipping edge: the other facet holding both of its ends.
  for (size_t i = 0; i < facets.size(); ++i) {
    Facet& f = facets[i];
    if (f.stable || f.polygon.size() < 3) continue;
    const Eigen::Vector3d& a = f.polygon[f.tips_to];
    const Eigen::Vector3d& b = f.polygon[(f.tips_to + 1) % f.polygon.size()];
    int best = -1;
    double best_dot = -2.0;
    for (size_t j = 0; j < facets.size(); ++j) {
      if (j == i) continue;
      const Facet& g = facets[j];
      if (std::abs(g.n.dot(a) - g.d) < tolerance && std::abs(g.n.dot(b) - g.d) < tolerance &&
          g.n.dot(f.n) > best_dot) {
        best_dot = g.n.dot(f.n);
        best = static_cast<int>(j);
      }
    }
    f.tips_to = best;
  }
  // Pass each unstable facet's share on until it reaches a stable facet; a cycle (the centre of
  // mass balanced over an edge) ends on the facet where it closes.
  std::vector<double> share(facets.size(), 0.0);
  for (size_t i = 0; i < facets.size(); ++i) {
    int at = static_cast<int>(i);
    std::vector<int> visited;
    while (at >= 0 && !facets[at].stable &&
           std::find(visited.begin(), visited.end(), at) == visited.end() && visited.size() < 256) {
      visited.push_back(at);
      at = facets[at].tips_to;
    }
    if (at < 0) continue;  // tips onto nothing found: lost (a hull-tolerance artefact)
    share[at] += facets[i].solid_angle / total_angle;
  }
  std::vector<int> order;
  for (size_t i = 0; i < facets.size(); ++i) {
    if (share[i] > 0.0) order.push_back(static_cast<int>(i));
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return share[a] > share[b]; });
  std::vector<StablePose> poses;
  const double merge_cos = std::cos(options.merge_deg * M_PI / 180.0);
  for (int i : order) {
    bool merged = false;
    for (StablePose& pose : poses) {
      if (pose.down_O.dot(facets[i].n) > merge_cos) {
        pose.probability += share[i];
        merged = true;
        break;
      }
    }
    if (!merged) poses.push_back({facets[i].n, share[i]});
  }
  poses.erase(
      std::remove_if(poses.begin(), poses.end(),
                     [&](const StablePose& p) { return p.probability < options.min_probability; }),
      poses.end());
  double sum = 0.0;
  for (const StablePose& p : poses) sum += p.probability;
  for (StablePose& p : poses) p.probability /= sum;
  std::stable_sort(poses.begin(), poses.end(), [](const StablePose& a, const StablePose& b) {
    return a.probability > b.probability;
  });
  return poses;
}

Eigen::Matrix3d RestingRotation(const StablePose& pose) {
  return Eigen::Quaterniond::FromTwoVectors(pose.down_O.normalized(), -Eigen::Vector3d::UnitZ())
      .toRotationMatrix();
}

}  // namespace meshgrasp::sim
