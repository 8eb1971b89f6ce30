#pragma once
// Scan-like copies of a clean mesh, for testing what a user's scanned meshes bring: the surface
// subdivided to tens of thousands of triangles, noise along the surface normals, holes, a bulge,
// zero-area and repeated triangles, millimetre units and an origin off the body (the file's frame
// turned and shifted). What `meshgrasp annotate` must repair, re-express and still grasp.

#include <cstdint>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp::objectgen {

struct ScanLikeOptions {
  int subdivisions = 1;     ///< each halves the edges: 4x the triangles
  double noise_m = 0.0004;  ///< standard deviation along the vertex normal
  int holes = 3;            ///< discs of triangles removed
  double hole_radius_m = 0.004;
  double bulge_radius_m = 0.015;  ///< one bump, pushed out along the normal
  double bulge_height_m = 0.002;
  int zero_area_triangles = 16;  ///< appended: a vertex repeated
  int repeated_triangles = 16;   ///< appended: copies of existing triangles
  int fins = 2;                  ///< appended: a 1 mm fin on an edge, which becomes non-manifold
  /// The file's frame: the object frame turned by these angles (degrees, about x then z) and
  /// shifted by `offset_m`.
  double tilt_deg = 0.0;
  double yaw_deg = 30.0;
  Eigen::Vector3d offset_m = Eigen::Vector3d(0.12, -0.07, 0.03);
  std::uint64_t seed = 0;
};

/// A scan-like copy of `mesh` (metres, object frame), in metres in the turned and shifted file
/// frame (write it with SaveMesh after scaling by 1000 for a millimetre file).
TriangleMesh MakeScanLike(const TriangleMesh& mesh, const ScanLikeOptions& options);

}  // namespace meshgrasp::objectgen
