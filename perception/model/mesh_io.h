#pragma once
// Mesh files in and out through assimp (OBJ, PLY, STL, glTF and the rest of assimp's formats).

#include <cstddef>
#include <string>

#include "perception/model/triangle_mesh.h"

namespace meshgrasp {

/// Bounds on one mesh import. The import runs in a child process (fork) under these limits, so that
/// whatever a file holds, a crash (Debian's assimp is built with assertions), a stall or a runaway
/// allocation in the importer ends that process with an InputError here, never this one.
struct MeshImportLimits {
  double timeout_s = 60.0;                          ///< wall-clock time, then the import is killed
  std::size_t memory_bytes = std::size_t{4} << 30;  ///< address space the import may add
};

/// Loads every mesh of the file's scene, node transforms applied, into one triangle mesh with
/// identical vertices joined, scaled by `unit_m` (1 for metres, 0.001 for millimetres). Face order
/// is the file's, so face indices in annotations stay valid. The file is checked first
/// (CheckMeshFile: PLY/STL/OBJ headers against the file's size), then imported by assimp with its
/// validation step, in a child process under `limits`. Throws InputError naming the file for a
/// file that does not exist, fails a check, does not load, crashes or stalls the importer, has
/// zero faces or non-finite vertices.
TriangleMesh LoadMesh(const std::string& path, double unit_m = 1.0,
                      const MeshImportLimits& limits = {});

/// Writes `mesh` (metres) to `path`; the format follows the extension (.ply, .obj, .stl, .glb,
/// .gltf). Writes a temporary file first, so a failure leaves no half-written file. Throws
/// InputError naming the file on failure.
void SaveMesh(const TriangleMesh& mesh, const std::string& path);

}  // namespace meshgrasp
