#pragma once
// Convex decomposition of a closed mesh for its collision shape: split the solid by axis-aligned
// planes into cells until each cell's piece is convex enough, then merge back what the cuts split
// needlessly. A piece's hull is the hull of the mesh surface clipped to its cell plus the cell
// corners inside the solid, which is exactly the hull of solid ∩ cell: parts follow the real
// surface (no voxel staircase) and meet without gaps at the cut planes. Voxels only judge
// concavity: the deepest empty cell centre inside a piece's hull.

#include <vector>

#include "perception/model/triangle_mesh.h"
#include "sim/physics/collision_shapes.h"
#include "sim/physics/convex_hull.h"

namespace meshgrasp::sim {

/// One convex part of a decomposition, in the mesh's frame O.
struct DecompositionPart {
  Hull hull;
  /// The estimated deepest gap between the hull and the solid (m): how far a finger touching
  /// the hull would be held off the real surface.
  double depth_m = 0.0;
};

/// Decomposes `mesh` (closed, outward-oriented) into at most options.max_parts parts, each
/// within options.max_concavity_m where the part budget allows; reads options.voxel_size_m and
/// options.max_voxels for the concavity estimate. Deterministic: the same mesh and options give
/// bit-identical parts, in the same order.
std::vector<DecompositionPart> DecomposeConvex(const TriangleMesh& mesh,
                                               const CollisionShapeOptions& options);

}  // namespace meshgrasp::sim
