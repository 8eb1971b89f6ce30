#pragma once
// Convex hulls of point sets as vertices, outward face planes and volume (Bullet's exact hull
// computer in double precision, kept in the .cpp file), and their simplification to a vertex cap.

#include <Eigen/Core>
#include <vector>

namespace meshgrasp::sim {

/// A convex hull. Frames: whatever frame the points were given in.
struct Hull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector4d> planes;  ///< unit outward normal n and d: inside is n·x <= d
  double volume_m3 = 0.0;
};

/// Sets `hull` to the hull of `points`, optionally shrunk by `shrink_m` (faces moved inwards,
/// clamped to half the inner radius so thin parts keep some volume). Returns the shrink actually
/// applied. Fewer than four points give those points and no planes; points spanning no volume
/// give no planes.
double ComputeHull(const std::vector<Eigen::Vector3d>& points, double shrink_m, Hull* hull);

/// The unshrunk hull of `points`.
Hull MakeHull(const std::vector<Eigen::Vector3d>& points);

/// Keeps at most `max_vertices` of the hull's vertices, chosen greedily until every dropped
/// vertex lies within `tolerance_m` of the kept hull. The kept hull is inside the original: it
/// never makes a shape bigger than the mesh. Deterministic: ties go to the lower index.
std::vector<Eigen::Vector3d> ReduceHullVertices(const std::vector<Eigen::Vector3d>& vertices,
                                                int max_vertices, double tolerance_m);

/// Outward face planes (n, d) with n·x <= d inside, of the convex hull of `points`; empty when
/// the points span no volume. For tests and diagnostics.
std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points);

}  // namespace meshgrasp::sim
