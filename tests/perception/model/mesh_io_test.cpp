#include "perception/model/mesh_io.h"

#include <gtest/gtest.h>

#include <filesystem>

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

void ExpectRefused(const std::string& file, const std::string& field,
                   const std::string& expected_text, const MeshImportLimits& limits = {}) {
  try {
    LoadMesh(file, 1.0, limits);
    FAIL() << "no error for " << file;
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), file);
    EXPECT_EQ(error.field(), field) << error.what();
    EXPECT_NE(std::string(error.what()).find(expected_text), std::string::npos) << error.what();
  }
}

const char* kAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\n";

// The header checks refuse by name what the importer would stall on or read past: a file cut
// inside its header (this one stalled assimp for over a minute), bodies shorter than the
// counts, unknown types, a binary STL that overstates its triangles.
TEST(MeshIoTest, HeaderChecksRefuseCutAndOverstatedFiles) {
  testing::TempDir dir;
  ExpectRefused(dir.Write("cut.ply", std::string(kAsciiHeader) + "element face 4608"), "header",
                "no end_header");
  ExpectRefused(dir.Write("short.ply", std::string(kAsciiHeader) +
                                           "element face 1000\nproperty list uchar int "
                                           "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                                           "3 0 1 2\n"),
                "element face", "a cut file");
  ExpectRefused(dir.Write("type.ply",
                          "ply\nformat ascii 1.0\nelement vertex 3\n"
                          "property quad x\nend_header\n"),
                "element vertex", "'quad' unknown");
  ExpectRefused(dir.Write("count.ply",
                          "ply\nformat ascii 1.0\nelement vertex -3\n"
                          "property float x\nend_header\n"),
                "element vertex", "not a whole number");
  ExpectRefused(dir.Write("binary.ply",
                          "ply\nformat binary_little_endian 1.0\n"
                          "element vertex 100\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n" +
                              std::string(120, '\0')),
                "element vertex", "1200 bytes");
  std::string stl(84, '\0');
  stl[80] = 10;  // 10 triangles claimed, none present
  ExpectRefused(dir.Write("short.stl", stl), "triangle count", "needs 584 bytes");
  ExpectRefused(dir.Write("binary.obj", std::string("v 0 0 0\0\0\1", 11)), "", "NUL bytes");
}

// Files that aborted the process inside assimp (an assertion in TriangulateProcess) or stalled
// it, found by mutating the built-in can.ply, each now an InputError naming it; the process
// lives on.
TEST(MeshIoTest, FilesThatCrashedTheImporterAreInputErrors) {
  const std::filesystem::path corpus =
      std::filesystem::path(MESHGRASP_SOURCE_DIR) / "tests" / "data" / "corrupt_meshes";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    if (entry.path().extension() != ".ply") continue;
    ++files;
    MeshImportLimits limits;
    limits.timeout_s = 10.0;
    EXPECT_THROW(LoadMesh(entry.path().string(), 1.0, limits), InputError) << entry.path();
  }
  EXPECT_GE(files, 1);
}

// The limits end the child, not this process: an import given no time is stopped, one given no
// memory fails; both as InputErrors naming the file. The same file loads with the defaults.
TEST(MeshIoTest, ImportLimitsStopTheChildNotTheProcess) {
  const std::string can = std::string(MESHGRASP_SOURCE_DIR) + "/scenes/objects/can.ply";
  MeshImportLimits no_time;
  no_time.timeout_s = 1e-4;
  ExpectRefused(can, "", "did not finish within", no_time);
  MeshImportLimits no_memory;
  no_memory.memory_bytes = 0;
  try {
    LoadMesh(can, 1.0, no_memory);
    FAIL() << "loaded without memory";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), can);
  }
  EXPECT_EQ(LoadMesh(can).triangles.size(), 4608u);
}

}  // namespace
}  // namespace meshgrasp
