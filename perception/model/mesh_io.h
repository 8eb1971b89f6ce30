#pragma once
// Mesh files in and out through assimp (OBJ, PLY, STL, glTF and the rest of assimp's formats).

#include <string>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp {

/// Loads every mesh of the file's scene, node transforms applied, into one triangle mesh with
/// identical vertices joined, scaled by `unit_m` (1 for metres, 0.001 for millimetres). Face order
/// is the file's, so face indices in annotations stay valid. Throws InputError naming the file for
/// a file that does not exist or does not load, zero faces, or non-finite vertices.
TriangleMesh LoadMesh(const std::string& path, double unit_m = 1.0);

/// Writes `mesh` (metres) to `path`; the format follows the extension (.ply, .obj, .stl, .glb,
/// .gltf). Writes a temporary file first, so a failure leaves no half-written file. Throws
/// InputError naming the file on failure.
void SaveMesh(const TriangleMesh& mesh, const std::string& path);

}  // namespace meshgrasp
