#include "sim/render/rgbd_renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "perception/model/mesh_primitives.h"
#include "tests/sim/render/test_scenes.h"

namespace meshgrasp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

using render_test::Box;
using render_test::Rectangle;
using render_test::TestIntrinsics;

TriangleMesh Icosphere(double radius, int levels) {
  return meshgrasp::Icosphere(Eigen::Vector3d::Constant(radius), levels);
}

// The ray through pixel (u, v) in C, scaled to z = 1 (not unit length).
Eigen::Vector3d PixelRay(const CameraIntrinsics& k, int u, int v) {
  return k.BackProject(u, v, 1.0);
}

size_t Index(const RenderOutput& out, int u, int v) {
  return static_cast<size_t>(v) * out.width_px + u;
}

class RgbdRendererTest : public ::testing::Test {
 protected:
  // One context for the suite: creating one compiles the shaders (tens of ms on llvmpipe).
  static void SetUpTestSuite() { renderer_ = RgbdRenderer::Create().release(); }
  static void TearDownTestSuite() {
    delete renderer_;
    renderer_ = nullptr;
  }

  RenderScene SceneWith(std::vector<RenderInstance> instances) const {
    RenderScene scene;
    scene.intrinsics = TestIntrinsics();
    scene.instances = std::move(instances);
    return scene;
  }

  static RgbdRenderer* renderer_;
};
RgbdRenderer* RgbdRendererTest::renderer_ = nullptr;

TEST_F(RgbdRendererTest, DescribesPlatformAndRenderer) {
  const std::string description = renderer_->Description();
  EXPECT_TRUE(description.rfind("surfaceless: ", 0) == 0 || description.rfind("device ", 0) == 0)
      << description;
  EXPECT_NE(description.find("OpenGL"), std::string::npos) << description;
}

TEST_F(RgbdRendererTest, FrontoParallelPlaneDepthAndCosineAreExact) {
  const int plane = renderer_->AddMesh(Rectangle(20.0, 20.0), {});
  RenderInstance instance;
  instance.mesh = plane;
  instance.instance_id = 7;
  instance.X_WO.translation() = Eigen::Vector3d(0.3, -0.2, 1.25);  // camera at the world origin
  const RenderScene scene = SceneWith({instance});
  const RenderOutput out = renderer_->Render(scene);
  ASSERT_EQ(out.width_px, 640);
  ASSERT_EQ(out.height_px, 480);
  ASSERT_EQ(out.depth_m.size(), 640u * 480u);
  ASSERT_EQ(out.color_rgb.size(), 3u * 640u * 480u);
  double worst_depth = 0.0;
  double worst_cosine = 0.0;
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      ASSERT_EQ(out.instance[i], 7) << u << "," << v;
      worst_depth = std::max(worst_depth, std::abs(out.depth_m[i] - 1.25));
      // The normal is the optical axis, so cos = 1 / |ray|.
      const double cosine = 1.0 / PixelRay(scene.intrinsics, u, v).norm();
      worst_cosine = std::max(worst_cosine, std::abs(out.cos_incidence[i] - cosine));
    }
  }
  EXPECT_LT(worst_depth, 0.0005);
  EXPECT_LT(worst_cosine, 1e-4);
  const size_t centre = Index(out, 310, 251);
  EXPECT_NEAR(out.cos_incidence[centre], 1.0, 1e-4);
}

TEST_F(RgbdRendererTest, PlaneTiltedSixtyDegreesMatchesRayIntersection) {
  const int plane = renderer_->AddMesh(Rectangle(60.0, 60.0), {});
  RenderInstance instance;
  instance.mesh = plane;
  instance.instance_id = 3;
  // Camera in a general pose; the plane passes through the point 1.5 m along the optical axis and
  // its normal makes 60 degrees with the axis.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, -0.5).normalized()).matrix();
  X_WC.translation() = Eigen::Vector3d(0.5, -1.0, 0.8);
  const double tilt = 60.0 * kPi / 180.0;
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  X_CO.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).matrix();
  X_CO.translation() = Eigen::Vector3d(0, 0, 1.5);
  instance.X_WO = X_WC * X_CO;
  RenderScene scene = SceneWith({instance});
  scene.X_WC = X_WC;
  scene.far_m = 20.0;
  const RenderOutput out = renderer_->Render(scene);

  const Eigen::Vector3d n_C = X_CO.linear().col(2);
  const Eigen::Vector3d p0_C = X_CO.translation();
  int hits = 0;
  double worst_depth = 0.0;
  double worst_cosine = 0.0;
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      const Eigen::Vector3d ray = PixelRay(scene.intrinsics, u, v);
      const double z = n_C.dot(p0_C) / n_C.dot(ray);  // ray has z = 1, so t = z
      if (out.instance[i] == 0) {
        // Only rays that meet the plane beyond the far plane may miss.
        EXPECT_TRUE(z <= 0.0 || z > scene.far_m) << u << "," << v;
        EXPECT_EQ(out.depth_m[i], 0.0f);
        continue;
      }
      ++hits;
      ASSERT_EQ(out.instance[i], 3);
      worst_depth = std::max(worst_depth, std::abs(out.depth_m[i] - z));
      worst_cosine = std::max(worst_cosine,
                              std::abs(out.cos_incidence[i] - std::abs(n_C.dot(ray.normalized()))));
    }
  }
  EXPECT_GT(hits, 640 * 400);
  EXPECT_LT(worst_depth, 0.0005);
  EXPECT_LT(worst_cosine, 1e-4);
  // On the optical axis the ray meets the plane at exactly 60 degrees.
  const int u0 = static_cast<int>(std::lround(scene.intrinsics.cx_px));
  const int v0 = static_cast<int>(std::lround(scene.intrinsics.cy_px));
  EXPECT_NEAR(out.cos_incidence[Index(out, u0, v0)], std::cos(tilt), 2e-3);
}

TEST_F(RgbdRendererTest, SquareCoversItsProjectedRectangleAndNothingElse) {
  const double side = 0.2;
  const double distance = 0.8;
  const int square = renderer_->AddMesh(Rectangle(side, side), {});
  RenderInstance instance;
  instance.mesh = square;
  instance.instance_id = 42;
  const Eigen::Vector3d centre_C(0.05, -0.03, distance);
  instance.X_WO.translation() = centre_C;
  RenderScene scene = SceneWith({instance});
  scene.background_rgb = {0.2f, 0.4f, 0.6f};
  const RenderOutput out = renderer_->Render(scene);
  const CameraIntrinsics& k = scene.intrinsics;
  // Pixel centres strictly inside the projected square; a pixel centre on an edge may go either
  // way, so the bounds are checked to +-1 px.
  const double u_lo = k.fx_px * (centre_C.x() - side / 2) / distance + k.cx_px;
  const double u_hi = k.fx_px * (centre_C.x() + side / 2) / distance + k.cx_px;
  const double v_lo = k.fy_px * (centre_C.y() - side / 2) / distance + k.cy_px;
  const double v_hi = k.fy_px * (centre_C.y() + side / 2) / distance + k.cy_px;
  int min_u = out.width_px, max_u = -1, min_v = out.height_px, max_v = -1;
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      const bool inside = u > u_lo + 1 && u < u_hi - 1 && v > v_lo + 1 && v < v_hi - 1;
      const bool outside = u < u_lo - 1 || u > u_hi + 1 || v < v_lo - 1 || v > v_hi + 1;
      if (inside) {
        ASSERT_EQ(out.instance[i], 42) << u << "," << v;
        ASSERT_NEAR(out.depth_m[i], distance, 0.0005);
      }
      if (outside) {
        ASSERT_EQ(out.instance[i], 0) << u << "," << v;
        ASSERT_EQ(out.region[i], 0);
        ASSERT_EQ(out.depth_m[i], 0.0f);
        ASSERT_EQ(out.cos_incidence[i], 0.0f);
        ASSERT_EQ(out.color_rgb[3 * i + 0], 51);  // 0.2 * 255
        ASSERT_EQ(out.color_rgb[3 * i + 1], 102);
        ASSERT_EQ(out.color_rgb[3 * i + 2], 153);
      }
      if (out.instance[i] == 42) {
        min_u = std::min(min_u, u);
        max_u = std::max(max_u, u);
        min_v = std::min(min_v, v);
        max_v = std::max(max_v, v);
      }
    }
  }
  EXPECT_NEAR(min_u, std::ceil(u_lo), 1);
  EXPECT_NEAR(max_u, std::floor(u_hi), 1);
  // Rows: the top row of the image (v = 0) is first, so a square above the axis (y < 0) has
  // small v.
  EXPECT_NEAR(min_v, std::ceil(v_lo), 1);
  EXPECT_NEAR(max_v, std::floor(v_hi), 1);
  EXPECT_LT(min_v, k.cy_px);
}

TEST_F(RgbdRendererTest, BoxFrontFaceDepthAndPerFaceRegions) {
  const Eigen::Vector3d size(0.3, 0.2, 0.1);
  std::vector<std::uint16_t> labels;
  for (std::uint16_t face = 1; face <= 6; ++face) labels.insert(labels.end(), {face, face});
  const int box = renderer_->AddMesh(Box(size), labels);
  RenderInstance instance;
  instance.mesh = box;
  instance.instance_id = 5;
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 1.0);  // -z face at z = 0.95 faces us
  const RenderScene scene = SceneWith({instance});
  const RenderOutput out = renderer_->Render(scene);
  const CameraIntrinsics& k = scene.intrinsics;
  const double z_face = 1.0 - size.z() / 2;
  int pixels = 0;
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      if (out.instance[i] == 0) {
        EXPECT_EQ(out.region[i], 0);
        continue;
      }
      ++pixels;
      ASSERT_EQ(out.instance[i], 5);
      // Side faces are hidden behind the front face from a camera on the box's axis.
      ASSERT_EQ(out.region[i], 5) << u << "," << v;  // the -z face
      ASSERT_NEAR(out.depth_m[i], z_face, 0.0005);
    }
  }
  const double expected = (k.fx_px * size.x() / z_face) * (k.fy_px * size.y() / z_face);
  EXPECT_NEAR(pixels, expected, 0.02 * expected);
}

// A unit sphere scaled per axis renders as the ellipsoid of those radii: the same pixels, depth
// and (the normals divided by the scale) incidence.
TEST_F(RgbdRendererTest, ScaledUnitSphereRendersAsTheEllipsoid) {
  const Eigen::Vector3d size(0.15, 0.1, 0.05);
  const int sized = renderer_->AddMesh(meshgrasp::Icosphere(size, 3), {});
  const int unit = renderer_->AddMesh(meshgrasp::Icosphere(Eigen::Vector3d::Ones(), 3), {});
  RenderInstance a;
  a.mesh = sized;
  a.instance_id = 1;
  a.X_WO.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) *
                     Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
  a.X_WO.translation() = Eigen::Vector3d(0.02, -0.01, 1.0);
  RenderInstance b = a;
  b.mesh = unit;
  b.scale = size.cast<float>();
  const RenderOutput with_size = renderer_->Render(SceneWith({a}));
  const RenderOutput scaled = renderer_->Render(SceneWith({b}));
  int pixels = 0, differ = 0;
  for (size_t i = 0; i < with_size.depth_m.size(); ++i) {
    if (with_size.instance[i] != scaled.instance[i]) ++differ;
    if (with_size.instance[i] == 0 || scaled.instance[i] == 0) continue;
    ++pixels;
    ASSERT_NEAR(scaled.depth_m[i], with_size.depth_m[i], 1e-5);
    ASSERT_NEAR(scaled.cos_incidence[i], with_size.cos_incidence[i], 1e-4);
  }
  EXPECT_GT(pixels, 5000);
  EXPECT_LT(differ, pixels / 200);  // rasterisation ties on the silhouette only
}

TEST_F(RgbdRendererTest, RegionLabelsArePerTriangle) {
  // One label per triangle of a rectangle: the diagonal separates them, nothing is interpolated.
  const int square = renderer_->AddMesh(Rectangle(0.4, 0.4), {11, 22});
  RenderInstance instance;
  instance.mesh = square;
  instance.instance_id = 1;
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 1.0);
  const RenderScene scene = SceneWith({instance});
  const RenderOutput out = renderer_->Render(scene);
  const CameraIntrinsics& k = scene.intrinsics;
  int counts[2] = {0, 0};
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      if (out.instance[i] == 0) continue;
      const Eigen::Vector3d p = k.BackProject(u, v, 1.0);
      // Triangle 0 is below the diagonal y = x of the rectangle's frame.
      const double side = p.y() - p.x();
      if (std::abs(side) * k.fx_px < 1.5) continue;  // within ~1 px of the diagonal
      ASSERT_EQ(out.region[i], side < 0 ? 11 : 22) << u << "," << v;
      ++counts[side < 0 ? 0 : 1];
    }
  }
  EXPECT_GT(counts[0], 10000);
  EXPECT_GT(counts[1], 10000);
}

TEST_F(RgbdRendererTest, ShadesAlbedoWithAmbientAndDiffuse) {
  const int plane = renderer_->AddMesh(Rectangle(10.0, 10.0), {});
  RenderInstance instance;
  instance.mesh = plane;
  instance.instance_id = 1;
  instance.color_rgb = {0.5f, 0.25f, 1.0f};
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 2.0);
  RenderScene scene = SceneWith({instance});
  scene.light.direction_W = Eigen::Vector3d(0, 0, 1);  // along the view: full diffuse
  scene.light.ambient = 0.3;
  scene.light.intensity = 0.5;
  RenderOutput out = renderer_->Render(scene);
  const size_t i = Index(out, 100, 400);
  EXPECT_NEAR(out.color_rgb[3 * i + 0], 0.5 * 0.8 * 255, 1.0);
  EXPECT_NEAR(out.color_rgb[3 * i + 1], 0.25 * 0.8 * 255, 1.0);
  EXPECT_NEAR(out.color_rgb[3 * i + 2], 0.8 * 255, 1.0);

  // Light at 60 degrees to the normal: ambient + intensity * cos(60) = 0.55.
  scene.light.direction_W = Eigen::Vector3d(std::sin(kPi / 3), 0, std::cos(kPi / 3));
  out = renderer_->Render(scene);
  EXPECT_NEAR(out.color_rgb[3 * i + 2], 0.55 * 255, 1.0);
  // Light from behind the plane: ambient only.
  scene.light.direction_W = Eigen::Vector3d(0, 0, -1);
  out = renderer_->Render(scene);
  EXPECT_NEAR(out.color_rgb[3 * i + 2], 0.3 * 255, 1.0);
}

// A checker pattern shows both its colours on a plane, in squares of its scale; a band pattern
// its second colour between its heights only; a second light adds its colour.
TEST_F(RgbdRendererTest, PatternsAndExtraLightsShadeTheAlbedo) {
  const int plane = renderer_->AddMesh(Rectangle(10.0, 10.0), {});
  RenderInstance instance;
  instance.mesh = plane;
  instance.instance_id = 1;
  instance.color_rgb = {1.0f, 1.0f, 1.0f};
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 2.0);
  RenderScene scene = SceneWith({instance});
  scene.light.direction_W = Eigen::Vector3d(0, 0, 1);
  scene.light.ambient = 0.0;
  scene.light.intensity = 1.0;
  const RenderOutput plain = renderer_->Render(scene);

  scene.instances[0].pattern.kind = SurfacePattern::Kind::kChecker;
  scene.instances[0].pattern.second_rgb = {0.0f, 0.0f, 0.0f};
  scene.instances[0].pattern.scale_m = 0.5f;
  const RenderOutput checker = renderer_->Render(scene);
  int white = 0, black = 0;
  for (size_t i = 0; i < checker.instance.size(); ++i) {
    if (checker.instance[i] == 0) continue;
    white += checker.color_rgb[3 * i] > 250;
    black += checker.color_rgb[3 * i] < 5;
    EXPECT_EQ(checker.depth_m[i], plain.depth_m[i]);  // the pattern changes colour only
  }
  EXPECT_GT(white, 1000);
  EXPECT_GT(black, 1000);
  EXPECT_EQ(white + black, std::count_if(checker.instance.begin(), checker.instance.end(),
                                         [](std::uint16_t id) { return id != 0; }));

  // A band across x in [-0.1, 0.1] m of the plane's own frame: the image centre column.
  scene.instances[0].pattern.kind = SurfacePattern::Kind::kBand;
  scene.instances[0].pattern.axis = Eigen::Vector3f::UnitX();
  scene.instances[0].pattern.band_m = Eigen::Vector2f(-0.1f, 0.1f);
  const RenderOutput band = renderer_->Render(scene);
  const int centre = TestIntrinsics().width_px / 2;
  EXPECT_LT(band.color_rgb[3 * Index(band, centre, 240)], 5);
  EXPECT_GT(band.color_rgb[3 * Index(band, 20, 240)], 250);

  // A red second light along the view adds to red only.
  scene.instances[0].pattern = SurfacePattern();
  scene.light.intensity = 0.5;
  RenderLight red;
  red.direction_W = Eigen::Vector3d(0, 0, 1);
  red.intensity = 0.25;
  red.color_rgb = {1.0f, 0.0f, 0.0f};
  scene.extra_lights = {red};
  const RenderOutput lit = renderer_->Render(scene);
  const size_t i = Index(lit, 100, 400);
  EXPECT_NEAR(lit.color_rgb[3 * i + 0], 0.75 * 255, 1.0);
  EXPECT_NEAR(lit.color_rgb[3 * i + 1], 0.5 * 255, 1.0);
}

// Distance from p to the surface of an axis-aligned box of half-size h centred at the origin.
double DistanceToBoxSurface(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(0.0, q.maxCoeff());
  return std::abs(outside + inside);
}

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST_F(RgbdRendererTest, BackProjectedDepthLiesOnTheSurface) {
  const Eigen::Vector3d box_size(0.15, 0.1, 0.08);
  const double sphere_radius = 0.06;
  const int box = renderer_->AddMesh(Box(box_size), {});
  const int sphere = renderer_->AddMesh(Icosphere(sphere_radius, 4), {});
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1.0, 0.3, 0.1).normalized()).matrix();
  X_WC.translation() = Eigen::Vector3d(0.2, 0.4, 0.9);
  RenderInstance box_instance;
  box_instance.mesh = box;
  box_instance.instance_id = 1;
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  X_CB.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitX()))
                      .matrix();
  X_CB.translation() = Eigen::Vector3d(-0.1, 0.02, 0.7);
  box_instance.X_WO = X_WC * X_CB;
  RenderInstance sphere_instance;
  sphere_instance.mesh = sphere;
  sphere_instance.instance_id = 2;
  sphere_instance.X_WO = X_WC * Eigen::Translation3d(0.12, -0.04, 0.6);
  RenderScene scene = SceneWith({box_instance, sphere_instance});
  scene.X_WC = X_WC;
  const RenderOutput out = renderer_->Render(scene);

  std::vector<double> box_errors;
  std::vector<double> sphere_errors;
  for (int v = 0; v < out.height_px; ++v) {
    for (int u = 0; u < out.width_px; ++u) {
      const size_t i = Index(out, u, v);
      if (out.instance[i] == 0) continue;
      ASSERT_GT(out.depth_m[i], 0.0f);
      const Eigen::Vector3d p_C = scene.intrinsics.BackProject(u, v, out.depth_m[i]);
      const Eigen::Vector3d p_W = X_WC * p_C;
      if (out.instance[i] == 1) {
        box_errors.push_back(DistanceToBoxSurface(box_instance.X_WO.inverse() * p_W, box_size / 2));
      } else {
        // The facets of a 5120-triangle sphere lie within 0.1 mm of the true sphere.
        const Eigen::Vector3d p_O = sphere_instance.X_WO.inverse() * p_W;
        sphere_errors.push_back(std::abs(p_O.norm() - sphere_radius));
      }
    }
  }
  ASSERT_GT(box_errors.size(), 5000u);
  ASSERT_GT(sphere_errors.size(), 5000u);
  EXPECT_LT(Median(box_errors), 0.001);
  EXPECT_LT(Median(sphere_errors), 0.001);
  // Without antialiasing every pixel is a surface point, edges included.
  EXPECT_LT(*std::max_element(box_errors.begin(), box_errors.end()), 0.001);
  EXPECT_LT(*std::max_element(sphere_errors.begin(), sphere_errors.end()), 0.001);
}

TEST_F(RgbdRendererTest, NearerSurfaceOccludes) {
  const int square = renderer_->AddMesh(Rectangle(0.5, 0.5), {});
  RenderInstance far_instance;
  far_instance.mesh = square;
  far_instance.instance_id = 1;
  far_instance.X_WO.translation() = Eigen::Vector3d(0, 0, 1.0);
  RenderInstance near_instance = far_instance;
  near_instance.instance_id = 2;
  near_instance.X_WO.translation() = Eigen::Vector3d(0.1, 0, 0.999);  // 1 mm in front
  // Both draw orders: the depth test decides, not the order.
  for (const auto& instances : {std::vector<RenderInstance>{far_instance, near_instance},
                                std::vector<RenderInstance>{near_instance, far_instance}}) {
    const RenderOutput out = renderer_->Render(SceneWith(instances));
    const size_t overlap = Index(out, 330, 250);
    EXPECT_EQ(out.instance[overlap], 2);
    EXPECT_NEAR(out.depth_m[overlap], 0.999, 0.0001);
    const size_t far_only = Index(out, 200, 250);
    EXPECT_EQ(out.instance[far_only], 1);
    EXPECT_NEAR(out.depth_m[far_only], 1.0, 0.0001);
  }
}

TEST_F(RgbdRendererTest, SameSceneGivesIdenticalBytesAcrossSizes) {
  const int sphere = renderer_->AddMesh(Icosphere(0.1, 3), {});
  const int box = renderer_->AddMesh(Box({0.2, 0.1, 0.05}), {});
  RenderInstance a;
  a.mesh = sphere;
  a.instance_id = 9;
  a.X_WO.translation() = Eigen::Vector3d(0.05, 0, 0.6);
  RenderInstance b;
  b.mesh = box;
  b.instance_id = 4;
  b.color_rgb = {0.9f, 0.1f, 0.3f};
  b.X_WO =
      Eigen::Translation3d(-0.1, 0.05, 0.55) * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitY());
  const RenderScene scene = SceneWith({a, b});
  const RenderOutput first = renderer_->Render(scene);
  // A different size in between recreates the framebuffer.
  RenderScene small = scene;
  small.intrinsics.width_px = 320;
  small.intrinsics.height_px = 240;
  small.intrinsics.cx_px /= 2;
  small.intrinsics.cy_px /= 2;
  const RenderOutput other = renderer_->Render(small);
  EXPECT_EQ(other.width_px, 320);
  EXPECT_EQ(other.depth_m.size(), 320u * 240u);
  EXPECT_EQ(other.color_rgb.size(), 3u * 320u * 240u);
  const RenderOutput second = renderer_->Render(scene);
  EXPECT_EQ(first.color_rgb, second.color_rgb);
  EXPECT_EQ(first.depth_m, second.depth_m);
  EXPECT_EQ(first.instance, second.instance);
  EXPECT_EQ(first.region, second.region);
  EXPECT_EQ(first.cos_incidence, second.cos_incidence);
  EXPECT_GT(std::count(first.instance.begin(), first.instance.end(), 9), 1000);
  EXPECT_GT(std::count(first.instance.begin(), first.instance.end(), 4), 1000);
}

TEST_F(RgbdRendererTest, CullingClosedMeshesChangesNoPixel) {
  // The renderer culls back faces of closed meshes only; an open copy (one extra triangle behind
  // the camera) is drawn two-sided, and an inward-oriented copy has its front faces culled. From
  // any viewpoint outside the mesh all three must give the same image.
  const TriangleMesh sphere = Icosphere(0.08, 3);
  const TriangleMesh box = Box({0.12, 0.2, 0.1});
  const auto open_copy = [](TriangleMesh mesh) {
    const int first = static_cast<int>(mesh.vertices_O.size());
    mesh.vertices_O.insert(mesh.vertices_O.end(), {{0, 0, -5}, {0.1, 0, -5}, {0, 0.1, -5}});
    mesh.triangles.emplace_back(first, first + 1, first + 2);
    return mesh;
  };
  const auto inward_copy = [](TriangleMesh mesh) {
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
    return mesh;
  };
  std::vector<RenderOutput> outputs;
  for (int variant = 0; variant < 3; ++variant) {
    const auto make = [&](const TriangleMesh& mesh) {
      return variant == 0 ? mesh : variant == 1 ? open_copy(mesh) : inward_copy(mesh);
    };
    RenderInstance a;
    a.mesh = renderer_->AddMesh(make(sphere), {});
    a.instance_id = 1;
    a.X_WO.translation() = Eigen::Vector3d(0.07, 0.02, 0.5);
    RenderInstance b;
    b.mesh = renderer_->AddMesh(make(box), {});
    b.instance_id = 2;
    b.X_WO = Eigen::Translation3d(-0.08, -0.03, 0.55) *
             Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized());
    RenderScene scene = SceneWith({a, b});
    scene.X_WC.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).matrix();
    outputs.push_back(renderer_->Render(scene));
  }
  for (int variant = 1; variant < 3; ++variant) {
    SCOPED_TRACE(variant == 1 ? "open copy" : "inward copy");
    // Reordered vertices change llvmpipe's interpolation planes, so float rounding moves (15 um).
    double worst_depth = 0.0;
    double worst_cosine = 0.0;
    for (size_t i = 0; i < outputs[0].depth_m.size(); ++i) {
      worst_depth = std::max(worst_depth, std::abs(static_cast<double>(outputs[0].depth_m[i]) -
                                                   outputs[variant].depth_m[i]));
      worst_cosine =
          std::max(worst_cosine, std::abs(static_cast<double>(outputs[0].cos_incidence[i]) -
                                          outputs[variant].cos_incidence[i]));
    }
    EXPECT_LT(worst_depth, 1e-4);
    EXPECT_LT(worst_cosine, 1e-5);
    EXPECT_EQ(outputs[0].instance, outputs[variant].instance);
    EXPECT_EQ(outputs[0].color_rgb, outputs[variant].color_rgb);
  }
  EXPECT_GT(std::count(outputs[0].instance.begin(), outputs[0].instance.end(), 1), 5000);
  EXPECT_GT(std::count(outputs[0].instance.begin(), outputs[0].instance.end(), 2), 5000);
}

TEST_F(RgbdRendererTest, RenderIntoReusesTheOutput) {
  RenderInstance instance;
  instance.mesh = renderer_->AddMesh(Icosphere(0.1, 2), {});
  instance.instance_id = 3;
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 0.6);
  const RenderScene scene = SceneWith({instance});
  const RenderOutput expected = renderer_->Render(scene);
  RenderOutput output;
  renderer_->RenderInto(scene, &output);
  const float* depth_buffer = output.depth_m.data();
  renderer_->RenderInto(scene, &output);
  EXPECT_EQ(output.depth_m.data(), depth_buffer);  // same size: no reallocation
  EXPECT_EQ(output.depth_m, expected.depth_m);
  EXPECT_EQ(output.color_rgb, expected.color_rgb);
  EXPECT_EQ(output.instance, expected.instance);
  EXPECT_EQ(output.region, expected.region);
  EXPECT_EQ(output.cos_incidence, expected.cos_incidence);
  RenderScene small = scene;
  small.intrinsics.width_px = 200;
  small.intrinsics.height_px = 100;
  small.intrinsics.cx_px = 100;
  small.intrinsics.cy_px = 50;
  renderer_->RenderInto(small, &output);
  EXPECT_EQ(output.width_px, 200);
  EXPECT_EQ(output.height_px, 100);
  EXPECT_EQ(output.depth_m.size(), 200u * 100u);
  EXPECT_EQ(output.color_rgb.size(), 3u * 200u * 100u);
  EXPECT_EQ(output.instance[Index(output, 100, 50)], 3);
}

// A removed mesh is refused by name, its id is reused, and what stays renders as before.
TEST_F(RgbdRendererTest, RemovedMeshesAreRefusedAndTheirIdsReused) {
  const int before = renderer_->MeshCount();
  RenderInstance sphere;
  sphere.mesh = renderer_->AddMesh(Icosphere(0.1, 2), {});
  sphere.instance_id = 1;
  sphere.X_WO.translation() = Eigen::Vector3d(0, 0, 0.6);
  const RenderOutput alone = renderer_->Render(SceneWith({sphere}));
  RenderInstance square;
  square.mesh = renderer_->AddMesh(Rectangle(0.1, 0.1), {});
  square.X_WO.translation() = Eigen::Vector3d(0.2, 0, 0.6);
  EXPECT_EQ(renderer_->MeshCount(), before + 2);

  renderer_->RemoveMesh(square.mesh);
  EXPECT_EQ(renderer_->MeshCount(), before + 1);
  EXPECT_THROW(renderer_->Render(SceneWith({sphere, square})), InputError);
  EXPECT_THROW(renderer_->RemoveMesh(square.mesh), InputError);
  EXPECT_THROW(renderer_->RemoveMesh(-1), InputError);
  const RenderOutput again = renderer_->Render(SceneWith({sphere}));
  EXPECT_EQ(again.depth_m, alone.depth_m);
  EXPECT_EQ(again.color_rgb, alone.color_rgb);

  // A new mesh takes the freed slot; many added and removed leave the count where it was.
  EXPECT_EQ(renderer_->AddMesh(Rectangle(0.2, 0.1), {}), square.mesh);
  renderer_->RemoveMesh(square.mesh);
  for (int i = 0; i < 50; ++i)
    renderer_->RemoveMesh(renderer_->AddMesh(Box(Eigen::Vector3d::Constant(0.05)), {}));
  renderer_->RemoveMesh(sphere.mesh);
  EXPECT_EQ(renderer_->MeshCount(), before);
}

TEST_F(RgbdRendererTest, RejectsBadInput) {
  const int square = renderer_->AddMesh(Rectangle(0.1, 0.1), {});
  EXPECT_THROW(renderer_->AddMesh(Rectangle(0.1, 0.1), {1, 2, 3}), InputError);
  TriangleMesh broken = Rectangle(0.1, 0.1);
  broken.triangles.push_back({0, 1, 9});
  EXPECT_THROW(renderer_->AddMesh(broken, {}), InputError);

  RenderInstance instance;
  instance.mesh = square + 1000;
  EXPECT_THROW(renderer_->Render(SceneWith({instance})), InputError);
  instance.mesh = square;
  RenderScene scene = SceneWith({instance});
  scene.intrinsics.fx_px = 0.0;
  EXPECT_THROW(renderer_->Render(scene), InputError);
  scene = SceneWith({instance});
  scene.near_m = 0.0;
  EXPECT_THROW(renderer_->Render(scene), InputError);
  // Still usable after the errors.
  EXPECT_EQ(renderer_->Render(SceneWith({instance})).width_px, 640);
}

}  // namespace
}  // namespace meshgrasp::sim
