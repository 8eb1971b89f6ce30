// The whole simulated camera: drop, settle, render, sensor model, ground truth.
#include "sim/scene/scene_simulation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace meshgrasp::sim {
namespace {

class SceneSimulationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new ObjectLibrary(LoadDefaultObjectLibrary());
    renderer_ = new SceneRenderer();
    geometry_ = new CollisionGeometryCache();
  }
  static void TearDownTestSuite() {
    delete geometry_;
    delete renderer_;
    delete library_;
  }
  static SceneDescription Scene(const std::string& object, std::uint64_t seed,
                                int distractors = 0) {
    SceneRandomization options;
    options.objects = {object};
    options.distractors = distractors;
    return RandomScene(*library_, options, LoadCameraPreset(kDefaultCameraPreset), seed);
  }
  static ObjectLibrary* library_;
  static SceneRenderer* renderer_;
  static CollisionGeometryCache* geometry_;
};
ObjectLibrary* SceneSimulationTest::library_ = nullptr;
SceneRenderer* SceneSimulationTest::renderer_ = nullptr;
CollisionGeometryCache* SceneSimulationTest::geometry_ = nullptr;

// Distance from a point to the nearest of the mesh's triangles (brute force; test sizes only).
double DistanceToMesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices_O[t[0]], b = mesh.vertices_O[t[1]],
                          c = mesh.vertices_O[t[2]];
    // Closest point on triangle (Ericson, Real-Time Collision Detection, 5.1.5).
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    Eigen::Vector3d q;
    if (d1 <= 0 && d2 <= 0) {
      q = a;
    } else {
      const Eigen::Vector3d bp = p - b;
      const double d3 = ab.dot(bp), d4 = ac.dot(bp);
      const Eigen::Vector3d cp = p - c;
      const double d5 = ab.dot(cp), d6 = ac.dot(cp);
      const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
      if (d3 >= 0 && d4 <= d3)
        q = b;
      else if (d6 >= 0 && d5 <= d6)
        q = c;
      else if (vc <= 0 && d1 >= 0 && d3 <= 0)
        q = a + d1 / (d1 - d3) * ab;
      else if (vb <= 0 && d2 >= 0 && d6 <= 0)
        q = a + d2 / (d2 - d6) * ac;
      else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        q = b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
      else {
        const double denom = 1.0 / (va + vb + vc);
        q = a + ab * (vb * denom) + ac * (vc * denom);
      }
    }
    best = std::min(best, (p - q).norm());
  }
  return best;
}

TEST_F(SceneSimulationTest, BackProjectedDepthLandsOnTheMeshUnderTheTruePose) {
  for (const char* name : {"can", "cup", "box"}) {
    SceneDescription scene = Scene(name, 7);
    scene.sensor_noise = false;
    const SettledScene settled = SettleScene(scene, *library_, geometry_);
    const SceneFrame frame = renderer_->Render(scene, settled, *library_);
    const ObjectModel& model = *library_->Find(name);
    const Eigen::Isometry3d X_OC = frame.X_CO[0].inverse();
    std::vector<double> distances;
    const CameraIntrinsics& k = frame.frame.intrinsics;
    for (int v = 0; v < k.height_px; v += 3) {
      for (int u = 0; u < k.width_px; u += 3) {
        const size_t i = static_cast<size_t>(v) * k.width_px + u;
        if (frame.instance[i] != 1 || frame.clean_depth_m[i] <= 0.0f) continue;
        distances.push_back(
            DistanceToMesh(model.mesh, X_OC * k.BackProject(u, v, frame.clean_depth_m[i])));
      }
    }
    ASSERT_GT(distances.size(), 50u) << name;
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
    EXPECT_LT(distances[distances.size() / 2], 0.001) << name;
  }
}

TEST_F(SceneSimulationTest, MasksLabelTheObjectAndItsGraspRegions) {
  const SceneDescription scene = Scene("bottle", 3);
  const SettledScene settled = SettleScene(scene, *library_, geometry_);
  const SceneFrame frame = renderer_->Render(scene, settled, *library_);
  const CameraIntrinsics& k = frame.frame.intrinsics;
  int object_pixels = 0, region_pixels = 0;
  for (size_t i = 0; i < frame.instance.size(); ++i) {
    if (frame.instance[i] == 1) ++object_pixels;
    if (frame.region[i] > 0) {
      ++region_pixels;
      EXPECT_EQ(frame.instance[i], 1);  // a region pixel is always on the object
      EXPECT_LE(frame.region[i], 2);    // the bottle has two regions
    }
  }
  EXPECT_GT(object_pixels, 500);
  EXPECT_GT(region_pixels, 0);
  // Every object pixel projects from a point inside the object's bounding box (1 mm slack).
  const AxisAlignedBox box = ComputeBoundingBox(library_->Find("bottle")->mesh);
  const Eigen::Isometry3d X_OC = frame.X_CO[0].inverse();
  for (int v = 0; v < k.height_px; v += 2) {
    for (int u = 0; u < k.width_px; u += 2) {
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      if (frame.instance[i] != 1) continue;
      const Eigen::Vector3d p_O = X_OC * k.BackProject(u, v, frame.clean_depth_m[i]);
      EXPECT_TRUE((p_O.array() >= box.min.array() - 0.001).all() &&
                  (p_O.array() <= box.max.array() + 0.001).all())
          << u << "," << v;
    }
  }
}

TEST_F(SceneSimulationTest, SettledObjectsRestOnTheTable) {
  for (const char* name : {"cup", "can", "teapot", "box", "bottle"}) {
    for (std::uint64_t seed : {1u, 2u}) {
      const SceneDescription scene = Scene(name, seed, 2);
      const SettledScene settled = SettleScene(scene, *library_, geometry_);
      EXPECT_TRUE(settled.settle.settled) << name << " seed " << seed;
      for (size_t i = 0; i < scene.objects.size(); ++i) {
        const ObjectModel& model = ModelOf(scene.objects[i], *library_);
        double min_z = 1e9;
        for (const auto& p_O : model.mesh.vertices_O)
          min_z = std::min(min_z, (settled.X_WO[i] * p_O).z());
        EXPECT_GT(min_z, -0.002) << name << " object " << i;  // no penetration over 2 mm
        EXPECT_LT(min_z, 0.002) << name << " object " << i;   // resting on it, not floating
        const Eigen::Vector3d p = settled.X_WO[i].translation();
        EXPECT_LT(std::abs(p.x()), 0.5 * scene.table.size_m.x()) << name;  // still on the table
        EXPECT_LT(std::abs(p.y()), 0.5 * scene.table.size_m.y()) << name;
      }
    }
  }
}

// A target released onto its stand or tray settles on its top, the support on the table.
TEST_F(SceneSimulationTest, TargetSettlesOnItsSupport) {
  int stood = 0;
  for (const char* name : {"cup", "can", "teapot", "box", "bottle"}) {
    SceneRandomization options;
    options.objects = {name};
    options.support_fraction = 1.0;
    const SceneDescription scene =
        RandomScene(*library_, options, LoadCameraPreset(kDefaultCameraPreset), 3);
    const SettledScene settled = SettleScene(scene, *library_, geometry_);
    EXPECT_TRUE(settled.settle.settled) << name;
    const auto lowest = [&](size_t i) {
      double min_z = 1e9;
      for (const auto& p_O : ModelOf(scene.objects[i], *library_).mesh.vertices_O)
        min_z = std::min(min_z, (settled.X_WO[i] * p_O).z());
      return min_z;
    };
    const size_t support = scene.objects.size() - 1;
    const double top = ComputeBoundingBox(scene.objects[support].distractor_model.mesh).max.z();
    EXPECT_NEAR(lowest(support), 0.0, 0.002) << name;
    // On the top, not fallen beside it onto the table.
    if (std::abs(lowest(0) - top) < 0.003) ++stood;
  }
  EXPECT_GE(stood, 4);  // a teapot overhanging a small stand may tip off
}

TEST_F(SceneSimulationTest, SameSeedIdenticalImagesOtherSeedOther) {
  const SceneDescription a = Scene("teapot", 11, 2);
  const SceneFrame first = renderer_->Render(a, SettleScene(a, *library_, geometry_), *library_);
  const SceneFrame second = renderer_->Render(a, SettleScene(a, *library_, geometry_), *library_);
  EXPECT_EQ(first.frame.color_rgb, second.frame.color_rgb);
  EXPECT_EQ(first.frame.depth_m, second.frame.depth_m);
  EXPECT_EQ(first.instance, second.instance);
  const SceneDescription b = Scene("teapot", 12, 2);
  const SceneFrame other = renderer_->Render(b, SettleScene(b, *library_, geometry_), *library_);
  EXPECT_NE(first.frame.depth_m, other.frame.depth_m);
}

// Distractors are made per scene: the renderer keeps the last scene's and frees the rest, so that
// thousands of scenes do not pile up meshes (a bench's memory grew by every scene's distractors).
TEST_F(SceneSimulationTest, EarlierScenesDistractorMeshesAreFreed) {
  SceneRenderer renderer;
  const SceneDescription first = Scene("can", 21, 2);
  const SceneFrame expected =
      renderer.Render(first, SettleScene(first, *library_, geometry_), *library_);
  const int meshes = renderer.MeshCount();  // the can, the table, two distractors
  EXPECT_EQ(meshes, 4);
  for (std::uint64_t seed = 22; seed < 30; ++seed) {
    const SceneDescription scene = Scene("can", seed, 2);
    renderer.Render(scene, SettleScene(scene, *library_, geometry_), *library_);
    EXPECT_EQ(renderer.MeshCount(), meshes) << "seed " << seed;
  }
  // The first scene again, with its distractors uploaded anew into freed slots: the same frame.
  const SceneFrame again =
      renderer.Render(first, SettleScene(first, *library_, geometry_), *library_);
  EXPECT_EQ(again.frame.depth_m, expected.frame.depth_m);
  EXPECT_EQ(again.frame.color_rgb, expected.frame.color_rgb);
  EXPECT_EQ(again.instance, expected.instance);
}

// With the room, a low camera sees walls and furniture far behind the table, labelled background;
// without it, nothing lies beyond the table.
TEST_F(SceneSimulationTest, RoomIsSeenBeyondTheTableAndLabelledBackground) {
  for (const bool room : {false, true}) {
    SceneRandomization options;
    options.objects = {"box"};
    options.appearance.room = room;
    SceneDescription scene =
        RandomScene(*library_, options, LoadCameraPreset(kDefaultCameraPreset), 21);
    scene.camera_placement.elevation_rad = 0.35;
    scene.camera_placement.distance_m = 0.9;
    const SceneFrame frame =
        renderer_->Render(scene, SettleScene(scene, *library_, geometry_), *library_);
    int far = 0;
    for (size_t p = 0; p < frame.clean_depth_m.size(); ++p) {
      if (frame.clean_depth_m[p] > 1.6f) {
        ++far;
        EXPECT_EQ(frame.instance[p], 0);
      }
    }
    if (room) {
      EXPECT_GT(far, static_cast<int>(frame.clean_depth_m.size() / 10)) << "walls behind";
    } else {
      EXPECT_EQ(far, 0);
    }
  }
}

TEST_F(SceneSimulationTest, CameraLooksAtTheTargetFromThePlacement) {
  CameraPlacement placement;
  placement.distance_m = 0.5;
  placement.elevation_rad = M_PI / 4;
  const Eigen::Vector3d target(0.1, 0.0, 0.05);
  const Eigen::Isometry3d X_WC = CameraPoseLookingAt(placement, target);
  const Eigen::Vector3d p_C = X_WC.inverse() * target;
  EXPECT_NEAR(p_C.x(), 0.0, 1e-12);
  EXPECT_NEAR(p_C.y(), 0.0, 1e-12);
  EXPECT_NEAR(p_C.z(), 0.5, 1e-12);
  // Image "down" (y) points downwards in the world.
  EXPECT_LT((X_WC.linear() * Eigen::Vector3d::UnitY()).z(), 0.0);
  EXPECT_NEAR(X_WC.translation().z() - target.z(), 0.5 * std::sin(M_PI / 4), 1e-12);
}

}  // namespace
}  // namespace meshgrasp::sim
