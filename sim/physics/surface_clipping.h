#pragma once
// A mesh surface cut by axis-aligned planes, for the convex decomposition: the surface as a soup
// of polygons clipped to a cell, its unique points and edges, and the points on each side of a
// candidate plane. Cut points are computed so that two polygons sharing an edge get the
// bit-identical point.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace meshgrasp::sim {

/// Polygons (clipped mesh triangles) stored flat.
struct PolygonSoup {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<int> starts{0};  ///< polygon p is vertices[starts[p], starts[p + 1])
  int size() const { return static_cast<int>(starts.size()) - 1; }
  /// Ends the polygon whose vertices were appended since the last Close.
  void Close() { starts.push_back(static_cast<int>(vertices.size())); }
};

/// A surface as unique points and unique edges: what the hulls on each side of a candidate plane
/// need (kept vertices and edge crossings), without the copies of every vertex that the polygon
/// soup holds (one per polygon using it).
struct Wireframe {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::pair<int, int>> edges;  ///< indices into points, lower first, sorted, unique
};

Wireframe MakeWireframe(const PolygonSoup& surface);

/// Where segment a-b crosses x[axis] = position, computed from the lexicographically smaller end
/// so that both polygons sharing the edge get the bit-identical point.
Eigen::Vector3d IntersectAxisPlane(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int axis,
                                   double position);

/// Surface points on each side of the plane x[axis] = position (points on it go to both), with
/// the points where edges cross it.
void SplitPoints(const Wireframe& surface, int axis, double position,
                 std::vector<Eigen::Vector3d>* below, std::vector<Eigen::Vector3d>* above);

/// Sutherland-Hodgman clip of every polygon to both sides of the plane x[axis] = position,
/// appended to `below` and `above`; polygons left with fewer than three vertices are dropped.
void ClipSurface(const PolygonSoup& surface, int axis, double position, PolygonSoup* below,
                 PolygonSoup* above);

}  // namespace meshgrasp::sim
