#include "tools/objectgen/teapot.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "perception/core/error.h"

namespace meshgrasp::objectgen {
namespace {

// Extents of Newell's surface in its own units. All but the spout's are control points that the
// surface passes through (patch corners, so grid vertices at every patch_divisions) with the
// surface on one side of them: rim/body/lid/bottom quarter circles use the 0.56 handle ratio, for
// which |y| <= r holds along the whole arc, and the handle's and bottom's Bezier profiles are
// monotone towards -3.0 and 0.
constexpr double kMinX = -3.0;  // handle, outer side (-3, 0, 1.8)
constexpr double kMaxY = 2.0;   // body, widest ring at z = 0.9
constexpr double kMaxZ = 3.15;  // lid knob pole
constexpr double kMinZ = 0.0;   // bottom centre

// The spout's outer lip is the cubic with x controls 3.3, 3.525, 3.45, 3.2 (x rises monotonically
// across each spout row, so the lip is where x is largest). Its maximum, at t = 0.41, is
// 3.4340751 units. A grid of n steps samples t = j / n, so the measured maximum lies below the
// true one by at most (1/2) max|x''| (1 / (2n))^2, and max|x''| <= 6 * 0.3 units (6 times the
// largest second difference of the controls).
double SpoutLipX(double t) {
  const double s = 1.0 - t;
  return 3.3 * s * s * s + 3.0 * 3.525 * t * s * s + 3.0 * 3.45 * t * t * s + 3.2 * t * t * t;
}
double MaxSpoutLipX() {
  double best = 0.0;
  for (int i = 0; i <= 100000; ++i) best = std::max(best, SpoutLipX(i / 100000.0));
  return best;
}
double SpoutLipSamplingBound(int n) { return 0.5 * 6.0 * 0.3 / (4.0 * n * n); }

// Exact extents come from exact Bernstein weights (0 or 1) times one scale factor: rounding only.
constexpr double kExactTolerance_m = 1e-12;

std::map<TeapotPart, int> CountParts(const TeapotMesh& teapot) {
  std::map<TeapotPart, int> counts;
  for (TeapotPart part : teapot.parts) ++counts[part];
  return counts;
}

TEST(TeapotTest, WatertightAndOutwardAtSeveralResolutions) {
  for (int n : {2, 3, 7, 10, 16}) {
    SCOPED_TRACE("patch_divisions = " + std::to_string(n));
    TeapotParams params;
    params.patch_divisions = n;
    const TeapotMesh teapot = MakeUtahTeapot(params);
    const WatertightReport report = CheckWatertight(teapot.mesh);
    EXPECT_TRUE(report.watertight);
    EXPECT_EQ(report.boundary_edges, 0);
    EXPECT_EQ(report.non_manifold_edges, 0);
    EXPECT_EQ(report.inconsistent_edges, 0);
    EXPECT_GT(ComputeSignedVolume(teapot.mesh), 0.0);
    for (int t = 0; t < static_cast<int>(teapot.mesh.triangles.size()); ++t) {
      ASSERT_GT(TriangleNormal(teapot.mesh, t).norm(), 0.5) << "degenerate triangle " << t;
    }
  }
}

TEST(TeapotTest, DefaultMeshSizeAndVolume) {
  const TeapotParams params;
  const TeapotMesh teapot = MakeUtahTeapot(params);
  // Small enough for an ASCII PLY well under 1 MB.
  EXPECT_LT(teapot.mesh.triangles.size(), 20000u);
  EXPECT_GT(teapot.mesh.triangles.size(), 1000u);
  // Measured: 26.01 cubic units at 10 steps (body and lid 25.12, handle 0.26, spout 0.64; the
  // tube ends inside the body are counted twice, as the shells overlap), converging to 26.17 at
  // 100 steps. The bounds leave room for the tessellation and would catch a lost or flipped part.
  const double units3 = std::pow(params.scale_m_per_unit, 3);
  const double volume_units = ComputeSignedVolume(teapot.mesh) / units3;
  EXPECT_GT(volume_units, 25.0);
  EXPECT_LT(volume_units, 26.5);
}

TEST(TeapotTest, BoundingBoxMatchesNewellData) {
  const double max_lip = MaxSpoutLipX();
  EXPECT_NEAR(max_lip, 3.4340751, 1e-6);
  for (int n : {2, 5, 10, 13}) {
    SCOPED_TRACE("patch_divisions = " + std::to_string(n));
    TeapotParams params;
    params.patch_divisions = n;
    const double s = params.scale_m_per_unit;
    const AxisAlignedBox box = ComputeBoundingBox(MakeUtahTeapot(params).mesh);
    EXPECT_NEAR(box.min.x(), kMinX * s, kExactTolerance_m);
    EXPECT_NEAR(box.min.y(), -kMaxY * s, kExactTolerance_m);
    EXPECT_NEAR(box.max.y(), kMaxY * s, kExactTolerance_m);
    EXPECT_NEAR(box.min.z(), kMinZ * s, kExactTolerance_m);
    EXPECT_NEAR(box.max.z(), kMaxZ * s, kExactTolerance_m);
    EXPECT_LE(box.max.x(), max_lip * s + kExactTolerance_m);
    EXPECT_GE(box.max.x(), (max_lip - SpoutLipSamplingBound(n)) * s);
  }
  // At the default 10 steps the lip is sampled at t = 0.4, where it is exactly 3.434 units.
  const AxisAlignedBox box = ComputeBoundingBox(MakeUtahTeapot().mesh);
  EXPECT_NEAR(box.max.x(), 3.434 * TeapotParams().scale_m_per_unit, kExactTolerance_m);
}

TEST(TeapotTest, EveryPartLabelledWithExpectedTriangleCounts) {
  for (int n : {2, 3, 10}) {
    SCOPED_TRACE("patch_divisions = " + std::to_string(n));
    TeapotParams params;
    params.patch_divisions = n;
    const TeapotMesh teapot = MakeUtahTeapot(params);
    ASSERT_EQ(teapot.parts.size(), teapot.mesh.triangles.size());
    std::map<TeapotPart, int> counts = CountParts(teapot);
    // Each patch gives 2 n^2 triangles; the n cells touching a pole (bottom centre, knob top) in
    // each of the 4 bottom and 4 knob patches lose one degenerate triangle. The closure is a
    // rim-to-lid ring joining two loops of 4n vertices each (8n triangles) plus four fans over
    // tube-end loops of 2n vertices each.
    EXPECT_EQ(counts[TeapotPart::kBody], 16 * 2 * n * n - 4 * n);
    EXPECT_EQ(counts[TeapotPart::kLid], 8 * 2 * n * n - 4 * n);
    EXPECT_EQ(counts[TeapotPart::kHandle], 4 * 2 * n * n);
    EXPECT_EQ(counts[TeapotPart::kSpout], 4 * 2 * n * n);
    EXPECT_EQ(counts[TeapotPart::kClosure], 8 * n + 4 * 2 * n);
  }
}

TEST(TeapotTest, ClosureFacesPointOutwards) {
  const TeapotParams params;
  const TeapotMesh teapot = MakeUtahTeapot(params);
  const double s = params.scale_m_per_unit;
  int ring = 0;
  int spout_tip = 0;
  for (int t = 0; t < static_cast<int>(teapot.mesh.triangles.size()); ++t) {
    if (teapot.parts[t] != TeapotPart::kClosure) continue;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) centroid += teapot.mesh.vertices_O[teapot.mesh.triangles[t][k]];
    centroid /= 3.0;
    const Eigen::Vector3d normal = TriangleNormal(teapot.mesh, t);
    const double radius = std::hypot(centroid.x(), centroid.y()) / s;
    // The ring between the rim's inner edge (r = 1.4) and the lid's lower edge (r = 1.3) lies in
    // z = 2.4 and closes the solid from above; so does the fan over the spout tip (x in 2.8..3.2).
    if (std::abs(centroid.z() / s - 2.4) < 1e-9 && radius > 1.3 && radius < 1.4) {
      ++ring;
      EXPECT_GT(normal.z(), 0.999) << "ring triangle " << t;
    }
    if (std::abs(centroid.z() / s - 2.4) < 1e-9 && centroid.x() / s > 2.7) {
      ++spout_tip;
      EXPECT_GT(normal.z(), 0.999) << "spout tip triangle " << t;
    }
  }
  EXPECT_EQ(ring, 8 * params.patch_divisions);
  EXPECT_EQ(spout_tip, 2 * params.patch_divisions);
}

TEST(TeapotTest, ScaleOnlyScalesVertices) {
  TeapotParams unit;
  unit.scale_m_per_unit = 1.0;
  const TeapotMesh a = MakeUtahTeapot(unit);
  const TeapotMesh b = MakeUtahTeapot();
  ASSERT_EQ(a.mesh.vertices_O.size(), b.mesh.vertices_O.size());
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.parts, b.parts);
  const double s = TeapotParams().scale_m_per_unit;
  for (size_t i = 0; i < a.mesh.vertices_O.size(); ++i) {
    EXPECT_LT((a.mesh.vertices_O[i] * s - b.mesh.vertices_O[i]).norm(), kExactTolerance_m);
  }
}

TEST(TeapotTest, Deterministic) {
  const TeapotMesh a = MakeUtahTeapot();
  const TeapotMesh b = MakeUtahTeapot();
  EXPECT_EQ(a.mesh.vertices_O, b.mesh.vertices_O);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.parts, b.parts);
}

void ExpectInputError(const TeapotParams& params, const std::string& field) {
  try {
    MakeUtahTeapot(params);
    ADD_FAILURE() << "expected InputError for " << field;
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), field);
    EXPECT_EQ(error.file(), "");
  }
}

TEST(TeapotTest, InvalidParamsThrow) {
  for (double scale : {0.0, -0.04, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
    TeapotParams params;
    params.scale_m_per_unit = scale;
    ExpectInputError(params, "TeapotParams.scale_m_per_unit");
  }
  for (int divisions : {1, 0, -4, 1001}) {
    TeapotParams params;
    params.patch_divisions = divisions;
    ExpectInputError(params, "TeapotParams.patch_divisions");
  }
}

}  // namespace
}  // namespace meshgrasp::objectgen
