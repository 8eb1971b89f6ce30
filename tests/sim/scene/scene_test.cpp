#include "sim/scene/scene.h"

#include <gtest/gtest.h>

#include "perception/core/error.h"

namespace meshgrasp::sim {
namespace {

class SceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { library_ = new ObjectLibrary(LoadDefaultObjectLibrary()); }
  static void TearDownTestSuite() { delete library_; }
  static ObjectLibrary* library_;
};
ObjectLibrary* SceneTest::library_ = nullptr;

SceneRandomization FiveObjects() {
  SceneRandomization options;
  options.objects = {"cup", "can", "teapot", "box", "bottle"};
  options.distractors = 3;
  return options;
}

TEST_F(SceneTest, SameSeedSameSceneOtherSeedOther) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  const SceneDescription a = RandomScene(*library_, FiveObjects(), camera, 42);
  const SceneDescription b = RandomScene(*library_, FiveObjects(), camera, 42);
  const SceneDescription c = RandomScene(*library_, FiveObjects(), camera, 43);
  ASSERT_EQ(a.objects.size(), 8u);
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_TRUE(a.objects[i].X_WO_drop.isApprox(b.objects[i].X_WO_drop, 0.0));
    EXPECT_EQ(a.objects[i].color_rgb, b.objects[i].color_rgb);
  }
  EXPECT_EQ(a.camera_placement.distance_m, b.camera_placement.distance_m);
  EXPECT_FALSE(a.objects[0].X_WO_drop.isApprox(c.objects[0].X_WO_drop, 1e-9));
}

// The appearance is drawn from a stream of its own: switching it off changes no pose, colour or
// camera, and with it on a scene draws patterns, lights and camera effects, the same per seed.
TEST_F(SceneTest, AppearanceLeavesGeometryAlone) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  SceneRandomization plain = FiveObjects();
  SceneRandomization randomised = FiveObjects();
  randomised.appearance = AppearanceRandomization::All();
  int patterned = 0, extra_lights = 0, effects = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const SceneDescription on = RandomScene(*library_, randomised, camera, seed);
    const SceneDescription again = RandomScene(*library_, randomised, camera, seed);
    const SceneDescription off = RandomScene(*library_, plain, camera, seed);
    ASSERT_EQ(on.objects.size(), off.objects.size());
    for (size_t i = 0; i < on.objects.size(); ++i) {
      EXPECT_TRUE(on.objects[i].X_WO_drop.isApprox(off.objects[i].X_WO_drop, 0.0));
      EXPECT_EQ(on.objects[i].color_rgb, off.objects[i].color_rgb);
      EXPECT_EQ(off.objects[i].pattern.kind, SurfacePattern::Kind::kPlain);
      EXPECT_EQ(on.objects[i].pattern.kind, again.objects[i].pattern.kind);
      patterned += on.objects[i].pattern.kind != SurfacePattern::Kind::kPlain;
    }
    EXPECT_EQ(on.camera_placement.distance_m, off.camera_placement.distance_m);
    EXPECT_EQ(on.light.direction_W, off.light.direction_W);
    EXPECT_TRUE(off.extra_lights.empty());
    EXPECT_FALSE(off.color_effects.enabled);
    EXPECT_EQ(off.light.color_rgb, Eigen::Vector3f::Ones());
    EXPECT_TRUE(off.room.empty());
    EXPECT_GE(on.room.size(), 9u);  // four legs, a floor, four walls
    ASSERT_EQ(on.room.size(), again.room.size());
    EXPECT_TRUE(on.room.back().X_WB.isApprox(again.room.back().X_WB, 0.0));
    extra_lights += static_cast<int>(on.extra_lights.size());
    effects += on.color_effects.enabled;
    EXPECT_EQ(on.color_effects.shift_u_px, again.color_effects.shift_u_px);
    EXPECT_LE(std::abs(on.color_effects.shift_u_px), 2);
  }
  EXPECT_GT(patterned, 80);  // of 160 objects, four in five kinds are patterns
  EXPECT_GT(extra_lights, 10);
  EXPECT_EQ(effects, 20);
}

// Tumbling releases objects in random orientations from a stream of its own: at 0 nothing
// changes, at 1 objects without a symmetry (the cup, the teapot) are released off upright too
// (and the placements that follow differ, their footprints being others).
TEST_F(SceneTest, TumbleReleasesAnyObjectInAnyOrientation) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  SceneRandomization tumbled = FiveObjects();
  tumbled.tumble_fraction = 1.0;
  int off_upright = 0, asymmetric = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    SceneRandomization none = FiveObjects();
    none.tumble_fraction = 0.0;
    const SceneDescription base = RandomScene(*library_, FiveObjects(), camera, seed);
    const SceneDescription zero = RandomScene(*library_, none, camera, seed);
    const SceneDescription a = RandomScene(*library_, tumbled, camera, seed);
    const SceneDescription b = RandomScene(*library_, tumbled, camera, seed);
    EXPECT_EQ(zero.camera_placement.distance_m, base.camera_placement.distance_m);
    for (size_t i = 0; i < base.objects.size(); ++i) {
      EXPECT_TRUE(zero.objects[i].X_WO_drop.isApprox(base.objects[i].X_WO_drop, 0.0));
      EXPECT_TRUE(a.objects[i].X_WO_drop.isApprox(b.objects[i].X_WO_drop, 0.0));
      const double up = (a.objects[i].X_WO_drop.linear() * Eigen::Vector3d::UnitZ()).z();
      const bool no_symmetry =
          !a.objects[i].distractor &&
          library_->Get(a.objects[i].name, "object").symmetry.type == Symmetry::Type::kNone;
      if (no_symmetry && up < 0.9) ++asymmetric;
      off_upright += up < 0.9;
    }
  }
  EXPECT_GT(off_upright, 50);  // of 80 objects, nearly all
  EXPECT_GT(asymmetric, 10);   // the cup and the teapot among them (20 releases)
  SceneRandomization bad = FiveObjects();
  bad.tumble_fraction = 1.5;
  EXPECT_THROW(RandomScene(*library_, bad, camera, 0), InputError);
}

// Stable poses: the box (60 x 160 x 210 mm) lands on a large face most often, the cup on its side
// too; the same seed gives the same scene, and off changes nothing.
TEST_F(SceneTest, StablePosesLayObjectsAsTheyLand) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  SceneRandomization stable = FiveObjects();
  stable.stable_poses = true;
  int box_on_large_face = 0, cup_not_upright = 0;
  constexpr int kSeeds = 40;
  for (std::uint64_t seed = 0; seed < kSeeds; ++seed) {
    SceneRandomization off = FiveObjects();
    off.stable_poses = false;
    const SceneDescription base = RandomScene(*library_, FiveObjects(), camera, seed);
    const SceneDescription zero = RandomScene(*library_, off, camera, seed);
    const SceneDescription a = RandomScene(*library_, stable, camera, seed);
    const SceneDescription b = RandomScene(*library_, stable, camera, seed);
    EXPECT_EQ(zero.camera_placement.distance_m, base.camera_placement.distance_m);
    for (size_t i = 0; i < base.objects.size(); ++i) {
      EXPECT_TRUE(zero.objects[i].X_WO_drop.isApprox(base.objects[i].X_WO_drop, 0.0));
      EXPECT_TRUE(a.objects[i].X_WO_drop.isApprox(b.objects[i].X_WO_drop, 0.0));
      if (a.objects[i].distractor) continue;
      const Eigen::Matrix3d& R = a.objects[i].X_WO_drop.linear();
      if (a.objects[i].name == "box") box_on_large_face += std::abs(R(2, 0)) > 0.99;  // x_O up
      if (a.objects[i].name == "cup") cup_not_upright += R(2, 2) < 0.9;
    }
  }
  EXPECT_GT(box_on_large_face, kSeeds / 2);  // 71% by the quasi-static model
  EXPECT_GT(cup_not_upright, kSeeds / 2);    // upright only ~12%
}

// Every box of the room stays out of the way: below the table top under it (the legs, the floor),
// or horizontally beyond the farthest camera the ranges can place (the walls, furniture, shelves,
// the boxes on them), whatever the seed.
TEST_F(SceneTest, RoomStaysBelowTheTableTopOrBeyondEveryCamera) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  SceneRandomization options = FiveObjects();
  options.appearance.room = true;
  const double reach = options.camera_distance_max_m * std::cos(options.camera_elevation_min_rad);
  int beyond = 0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    const SceneDescription scene = RandomScene(*library_, options, camera, seed);
    for (const RoomBox& box : scene.room) {
      const Eigen::Vector3d half = 0.5 * box.size_m;
      // The table centre's nearest point on the box, in the box frame (its xy only).
      const Eigen::Vector3d origin_B = box.X_WB.inverse() * Eigen::Vector3d::Zero();
      Eigen::Vector3d nearest_B = origin_B.cwiseMax(-half).cwiseMin(half);
      nearest_B.z() = origin_B.z();
      const double horizontal = (box.X_WB.linear() * (nearest_B - origin_B)).head<2>().norm();
      double top_z = -1e9;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d c((corner & 1 ? 1 : -1) * half.x(), (corner & 2 ? 1 : -1) * half.y(),
                                (corner & 4 ? 1 : -1) * half.z());
        top_z = std::max(top_z, (box.X_WB * c).z());
      }
      const bool under_table = top_z <= scene.table.top_z_m - scene.table.thickness_m + 1e-9;
      const bool beyond_cameras = horizontal > reach + 0.1;
      EXPECT_TRUE(under_table || beyond_cameras)
          << "seed " << seed << " box at " << box.X_WB.translation().transpose();
      beyond += beyond_cameras;
    }
  }
  EXPECT_GT(beyond, 30 * 4);  // the walls at least
}

// A support is drawn from a stream of its own: at 0 no scene changes; at 1 every target is
// released onto a stand or tray (the last object, a distractor) within its top, and the other
// objects keep clear of it.
TEST_F(SceneTest, SupportsCarryTheTargetAndChangeNothingAtZero) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  SceneRandomization zero = FiveObjects();
  zero.support_fraction = 0.0;
  SceneRandomization always = FiveObjects();
  always.support_fraction = 1.0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const SceneDescription plain = RandomScene(*library_, FiveObjects(), camera, seed);
    const SceneDescription off = RandomScene(*library_, zero, camera, seed);
    ASSERT_EQ(plain.objects.size(), off.objects.size());
    for (size_t i = 0; i < off.objects.size(); ++i) {
      EXPECT_TRUE(plain.objects[i].X_WO_drop.isApprox(off.objects[i].X_WO_drop, 0.0));
    }
    const SceneDescription on = RandomScene(*library_, always, camera, seed);
    ASSERT_EQ(on.objects.size(), off.objects.size() + 1);
    const SceneObject& support = on.objects.back();
    ASSERT_TRUE(support.distractor);
    const AxisAlignedBox box = ComputeBoundingBox(support.distractor_model.mesh);
    const Eigen::Vector3d target_S =
        support.X_WO_drop.inverse() * on.objects.front().X_WO_drop.translation();
    EXPECT_LE(std::abs(target_S.x()), 0.5 * box.Size().x() + 1e-9) << "seed " << seed;
    EXPECT_LE(std::abs(target_S.y()), 0.5 * box.Size().y() + 1e-9) << "seed " << seed;
    double target_min_z = 1e9;
    for (const Eigen::Vector3d& p_O : ModelOf(on.objects.front(), *library_).mesh.vertices_O) {
      target_min_z = std::min(target_min_z, (on.objects.front().X_WO_drop * p_O).z());
    }
    EXPECT_GT(target_min_z, support.X_WO_drop.translation().z() + box.max.z());
    for (size_t i = 1; i + 1 < on.objects.size(); ++i) {
      const double gap = (on.objects[i].X_WO_drop.translation() - support.X_WO_drop.translation())
                             .head<2>()
                             .norm();
      EXPECT_GT(gap, 0.5 * box.Size().head<2>().norm()) << "seed " << seed << " object " << i;
    }
  }
  always.support_fraction = 1.5;
  EXPECT_THROW(RandomScene(*library_, always, camera, 0), InputError);
}

TEST_F(SceneTest, RandomisedWithinTheDocumentedRanges) {
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const SceneDescription scene = RandomScene(*library_, FiveObjects(), camera, seed);
    EXPECT_GE(scene.camera_placement.distance_m, 0.35);
    EXPECT_LE(scene.camera_placement.distance_m, 1.0);
    EXPECT_GE(scene.camera_placement.elevation_rad, 20.0 * M_PI / 180.0);
    EXPECT_LE(scene.camera_placement.elevation_rad, 80.0 * M_PI / 180.0);
    // Dropped just above the table, footprints apart.
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const ObjectModel& model = ModelOf(scene.objects[i], *library_);
      double min_z = 1e9;
      for (const auto& p_O : model.mesh.vertices_O) {
        min_z = std::min(min_z, (scene.objects[i].X_WO_drop * p_O).z());
      }
      EXPECT_NEAR(min_z, 0.005, 1e-6);
      for (size_t j = 0; j < i; ++j) {
        const double gap =
            (scene.objects[i].X_WO_drop.translation() - scene.objects[j].X_WO_drop.translation())
                .head<2>()
                .norm();
        EXPECT_GT(gap, 0.02) << "seed " << seed;
      }
    }
  }
}

TEST_F(SceneTest, RestingPosesUprightAndLyingWhereTheObjectCanLie) {
  EXPECT_EQ(RestingPoses(*library_->Find("cup")).size(), 1u);
  EXPECT_EQ(RestingPoses(*library_->Find("teapot")).size(), 1u);
  EXPECT_EQ(RestingPoses(*library_->Find("can")).size(), 2u);
  EXPECT_EQ(RestingPoses(*library_->Find("bottle")).size(), 2u);
  // The box lies on a narrow side: its 60 mm thickness (x) stays horizontal.
  const auto box = RestingPoses(*library_->Find("box"));
  ASSERT_EQ(box.size(), 2u);
  EXPECT_NEAR((box[1] * Eigen::Vector3d::UnitX()).z(), 0.0, 1e-12);
}

TEST_F(SceneTest, ValidationNamesTheFlag) {
  SceneRandomization options;
  options.objects = {"spoon"};
  try {
    RandomScene(*library_, options, LoadCameraPreset(kDefaultCameraPreset), 1);
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "--object");
  }
  options.objects = {"can"};
  options.distractors = -1;
  EXPECT_THROW(RandomScene(*library_, options, LoadCameraPreset(kDefaultCameraPreset), 1),
               InputError);
}

}  // namespace
}  // namespace meshgrasp::sim
