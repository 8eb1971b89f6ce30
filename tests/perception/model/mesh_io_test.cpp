#include "perception/model/mesh_io.h"

#include <gtest/gtest.h>

#include "perception/core/error.h"
#include "tests/support/temp_dir.h"

namespace meshgrasp {
namespace {

// An octahedron: closed, 6 vertices, 8 faces, with distinct coordinates per vertex.
TriangleMesh Octahedron() {
  TriangleMesh mesh;
  mesh.vertices_O = {{0.1, 0, 0},  {-0.1, 0, 0}, {0, 0.2, 0},
                     {0, -0.2, 0}, {0, 0, 0.3},  {0, 0, -0.3}};
  mesh.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return mesh;
}

class MeshRoundTripTest : public ::testing::TestWithParam<std::string> {};

// Through assimp and back: same faces in the same order, same corners, vertices shared again
// (STL stores each face's corners separately; the loader joins them).
TEST_P(MeshRoundTripTest, SameTrianglesInTheSameOrder) {
  testing::TempDir dir;
  const TriangleMesh mesh = Octahedron();
  const std::string file = dir.File("octahedron" + GetParam());
  SaveMesh(mesh, file);
  const TriangleMesh loaded = LoadMesh(file);
  ASSERT_EQ(loaded.triangles.size(), mesh.triangles.size());
  EXPECT_EQ(loaded.vertices_O.size(), mesh.vertices_O.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      // Files store single-precision floats: 1e-7 m is far above their rounding at 0.3 m.
      EXPECT_LT((loaded.vertices_O[loaded.triangles[t][k]] - mesh.vertices_O[mesh.triangles[t][k]])
                    .norm(),
                1e-7)
          << "triangle " << t << " corner " << k;
    }
  }
  EXPECT_NEAR(ComputeSignedVolume(loaded), ComputeSignedVolume(mesh), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshRoundTripTest,
                         ::testing::Values(".ply", ".obj", ".stl", ".glb", ".gltf"));

TEST(MeshIoTest, MillimetreFilesAreScaled) {
  testing::TempDir dir;
  const std::string file = dir.File("octahedron.ply");
  SaveMesh(Octahedron(), file);
  const TriangleMesh loaded = LoadMesh(file, 0.001);
  EXPECT_NEAR(ComputeBoundingBox(loaded).Size().z(), 0.6e-3, 1e-9);
}

void ExpectInputError(const std::string& file, const std::string& expected_text) {
  try {
    LoadMesh(file);
    FAIL() << "no error for " << file;
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), file);
    EXPECT_NE(std::string(error.what()).find(expected_text), std::string::npos) << error.what();
  }
}

TEST(MeshIoTest, BadFilesNameTheFile) {
  testing::TempDir dir;
  ExpectInputError(dir.File("missing.ply"), "does not exist");
  ExpectInputError(dir.Write("garbage.ply", "this is not a mesh\n"), "does not load");
  ExpectInputError(dir.Write("no_faces.ply",
                             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 0\n"
                             "property list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n"),
                   "");
  ExpectInputError(dir.Write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "non-finite");
}

TEST(MeshIoTest, UnsupportedExtensionIsRefused) {
  testing::TempDir dir;
  EXPECT_THROW(SaveMesh(Octahedron(), dir.File("mesh.xyz")), InputError);
}

}  // namespace
}  // namespace meshgrasp
