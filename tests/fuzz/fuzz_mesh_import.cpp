// Mesh import (LoadMesh: the header checks, then assimp in a child process) on any bytes, named
// by what they start with: "ply" a PLY file, "solid" or a binary STL's size an STL file, anything
// else an OBJ file (each import forks, so one name per input keeps the rate up). Seeds:
// scenes/objects/*.ply, tests/data/corrupt_meshes.
#include <cstdint>
#include <cstring>

#include "perception/core/error.h"
#include "perception/model/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto starts = [&](const char* prefix) {
    return size >= std::strlen(prefix) && std::memcmp(data, prefix, std::strlen(prefix)) == 0;
  };
  const char* name = starts("ply")                                        ? "mesh.ply"
                     : starts("solid") || (size >= 84 && size % 50 == 34) ? "mesh.stl"
                                                                          : "mesh.obj";
  meshgrasp::MeshImportLimits limits;
  limits.timeout_s = 10.0;
  limits.memory_bytes = std::size_t{1} << 30;
  try {
    meshgrasp::LoadMesh(meshgrasp::fuzz::WriteInput(name, data, size), 1.0, limits);
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
