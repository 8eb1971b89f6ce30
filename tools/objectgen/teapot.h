#pragma once
// The Utah teapot from Martin Newell's 1975 Bezier patch data (32 bicubic patches, 306 control
// points), tessellated and closed into a watertight, outward-oriented triangle mesh.

#include <vector>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp::objectgen {

struct TeapotParams {
  double scale_m_per_unit = 0.04;  ///< metres per unit of Newell's data (height 3.15 units)
  int patch_divisions = 10;        ///< grid steps along each patch parameter, >= 2
};

/// Which part of the teapot a triangle belongs to.
enum class TeapotPart : int { kBody = 0, kLid = 1, kHandle = 2, kSpout = 3, kClosure = 4 };

struct TeapotMesh {
  TriangleMesh mesh;              ///< metres, z up, base on z = 0, body axis along z
  std::vector<TeapotPart> parts;  ///< one per triangle of `mesh`
};

/// Throws InputError naming the field for invalid params.
TeapotMesh MakeUtahTeapot(const TeapotParams& params = {});

}  // namespace meshgrasp::objectgen
