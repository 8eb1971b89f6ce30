#include "perception/model/triangle_mesh.h"

#include <gtest/gtest.h>

#include <cmath>

namespace meshgrasp {
namespace {

// A unit-edge tetrahedron with outward faces: volume 1/6, hand-computed.
TriangleMesh Tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices_O = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return mesh;
}

TEST(TriangleMeshTest, TetrahedronVolumeAreaAndBox) {
  const TriangleMesh mesh = Tetrahedron();
  EXPECT_NEAR(ComputeSignedVolume(mesh), 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(ComputeSurfaceArea(mesh), 1.5 + std::sqrt(3.0) / 2.0, 1e-12);
  const AxisAlignedBox box = ComputeBoundingBox(mesh);
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(box.max, Eigen::Vector3d(1, 1, 1));
  EXPECT_NEAR(ComputeDiameter(mesh), std::sqrt(2.0), 1e-12);
}

TEST(TriangleMeshTest, WatertightDetectsHolesAndFlips) {
  TriangleMesh mesh = Tetrahedron();
  EXPECT_TRUE(CheckWatertight(mesh).watertight);

  TriangleMesh holed = mesh;
  holed.triangles.pop_back();
  const WatertightReport hole = CheckWatertight(holed);
  EXPECT_FALSE(hole.watertight);
  EXPECT_EQ(hole.boundary_edges, 3);

  TriangleMesh flipped = mesh;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  const WatertightReport flip = CheckWatertight(flipped);
  EXPECT_FALSE(flip.watertight);
  EXPECT_EQ(flip.inconsistent_edges, 3);
}

TEST(TriangleMeshTest, WeldMergesCoincidentVerticesAndDropsDegenerates) {
  TriangleMesh mesh;
  mesh.vertices_O = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1e-12, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};  // the second collapses onto an edge after the weld
  std::vector<int> kept;
  EXPECT_EQ(WeldVertices(&mesh, 1e-9, &kept), 1);
  EXPECT_EQ(mesh.vertices_O.size(), 3u);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0], 0);
}

TEST(TriangleMeshTest, SamplesLieOnTheSurfaceAndRepeatWithTheSeed) {
  const TriangleMesh mesh = Tetrahedron();
  const auto a = SampleSurfaceUniform(mesh, 500, 7);
  const auto b = SampleSurfaceUniform(mesh, 500, 7);
  const auto c = SampleSurfaceUniform(mesh, 500, 8);
  ASSERT_EQ(a.size(), 500u);
  int on_slanted_face = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p_O, b[i].p_O);
    const Eigen::Vector3d& p = a[i].p_O;
    // Every sample is on one of the four planes, inside the tetrahedron's closure.
    const double on_plane =
        std::min({std::abs(p.x()), std::abs(p.y()), std::abs(p.z()), std::abs(p.sum() - 1.0)});
    EXPECT_LT(on_plane, 1e-12);
    EXPECT_GE(p.minCoeff(), -1e-12);
    if (a[i].triangle == 3) ++on_slanted_face;
  }
  EXPECT_NE(a[0].p_O, c[0].p_O);
  // Area-uniform: the slanted face holds sqrt(3)/2 / (1.5 + sqrt(3)/2) = 36.6% of the area;
  // 500 draws put the count within +-5 binomial sigmas (~54) of 183.
  EXPECT_NEAR(on_slanted_face, 183, 54);
}

}  // namespace
}  // namespace meshgrasp
