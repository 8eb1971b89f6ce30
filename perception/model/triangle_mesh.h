#pragma once
// A triangle mesh as a plain value, and the geometric facts about it that the rest of the project
// checks or needs: bounding box, signed volume, watertightness, area-uniform surface samples.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace meshgrasp {

/// Vertices in metres in the mesh's own frame (the object frame O); triangles index `vertices_O`
/// counter-clockwise seen from outside, so that normals point outwards.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_O;
  std::vector<Eigen::Vector3i> triangles;
};

struct AxisAlignedBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d Size() const { return max - min; }
  Eigen::Vector3d Center() const { return 0.5 * (min + max); }
};

/// Bounding box of the vertices (all of them, referenced or not). Requires a non-empty mesh.
AxisAlignedBox ComputeBoundingBox(const TriangleMesh& mesh);

/// Signed volume in m^3 by the divergence theorem; positive for a closed, outward-oriented mesh.
double ComputeSignedVolume(const TriangleMesh& mesh);

/// Total surface area in m^2.
double ComputeSurfaceArea(const TriangleMesh& mesh);

/// Unit normal of triangle `index` (zero vector for a degenerate triangle).
Eigen::Vector3d TriangleNormal(const TriangleMesh& mesh, int index);

/// Watertightness in the edge sense used throughout the project: every undirected edge is shared by
/// exactly two triangles, and they traverse it in opposite directions (consistent orientation).
struct WatertightReport {
  bool watertight = false;
  int boundary_edges = 0;      ///< edges used by one triangle only (holes)
  int non_manifold_edges = 0;  ///< edges used by more than two triangles
  int inconsistent_edges = 0;  ///< edges traversed twice in the same direction (flipped faces)
};
WatertightReport CheckWatertight(const TriangleMesh& mesh);

/// Largest distance between two vertices (the object's diameter, as in the BOP toolkit and ADD-S).
/// O(n^2) over vertices; fine for the model sizes here (a few thousand vertices).
double ComputeDiameter(const TriangleMesh& mesh);

/// A point on the surface, with the triangle it lies on and that triangle's outward normal.
struct SurfaceSample {
  Eigen::Vector3d p_O;
  Eigen::Vector3d n_O;
  int triangle = -1;
};

/// `count` points drawn area-uniformly over the surface from a generator seeded with `seed`
/// (the same seed gives the same samples). Degenerate triangles are never drawn.
std::vector<SurfaceSample> SampleSurfaceUniform(const TriangleMesh& mesh, int count,
                                                std::uint64_t seed);

/// Merges vertices closer than `tolerance_m`, remaps the triangles, and drops triangles that became
/// degenerate (two equal indices). The triangle order of the survivors is kept; where
/// `kept_triangles` is given it receives, for each surviving triangle, its index before the weld
/// (so per-triangle labels can follow). Returns the number of triangles dropped.
int WeldVertices(TriangleMesh* mesh, double tolerance_m = 1e-9,
                 std::vector<int>* kept_triangles = nullptr);

/// Appends `part` to `mesh`, offsetting its indices. Returns the index of the first new triangle.
int AppendMesh(const TriangleMesh& part, TriangleMesh* mesh);

}  // namespace meshgrasp
