#include "sim/scene/scene.h"

#include <cmath>
#include <limits>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "perception/model/mesh_primitives.h"
#include "sim/physics/mass_properties.h"
#include "sim/physics/stable_poses.h"

namespace meshgrasp::sim {
namespace {

// Gap kept between the bounding circles of objects dropped side by side.
constexpr double kPlacementGapM = 0.01;
// Released this far above the table, so settling is a short drop rather than a fall.
constexpr double kDropHeightM = 0.005;

Eigen::Vector3f RandomColor(Random* random) {
  return {static_cast<float>(random->Uniform(0.15, 0.95)),
          static_cast<float>(random->Uniform(0.15, 0.95)),
          static_cast<float>(random->Uniform(0.15, 0.95))};
}

// A background object of the scene (labelled 0, not in the library): `mesh` with its base on
// z = 0, named by its place among the scene's objects.
ObjectModel BackgroundModel(int index, double mass_kg, TriangleMesh mesh) {
  ObjectModel model;
  model.name = "distractor_" + std::to_string(index);
  model.class_id = 0;
  model.mass_kg = mass_kg;
  model.friction = 0.6;
  model.mesh = std::move(mesh);
  model.diameter_m = ComputeDiameter(model.mesh);
  return model;
}

ObjectModel MakeDistractor(int index, Random* random) {
  const double mass_kg = random->Uniform(0.08, 0.3);
  if (random->Uniform() < 0.5) {
    const Eigen::Vector3d size(random->Uniform(0.03, 0.08), random->Uniform(0.03, 0.08),
                               random->Uniform(0.02, 0.08));
    return BackgroundModel(index, mass_kg, GridBox(size, {0.0, 0.0, 0.5 * size.z()}, 0.01).mesh);
  }
  const double radius = random->Uniform(0.015, 0.04);
  const double height = random->Uniform(0.02, 0.1);
  std::vector<ProfilePoint> profile{{0.0, 0.0}, {radius, 0.0}, {radius, height}, {0.0, height}};
  std::vector<int> labels{0, 0, 0};
  RefineProfile(0.01, &profile, &labels);
  return BackgroundModel(index, mass_kg, RevolveProfile(profile, labels, 32).mesh);
}

// A stand or a tray for the target to stand on: a box with its base at z = 0, a distractor.
ObjectModel MakeSupport(int index, Random* random) {
  Eigen::Vector3d size;
  // At least 0.02 m2 of top, the least the segmentation takes for a support
  // (SegmentationOptions::support_min_area_m2): a smaller one is, by design, a box.
  if (random->Uniform() < 0.5) {  // a stand
    const double side = random->Uniform(0.16, 0.3);
    size = Eigen::Vector3d(side, side * random->Uniform(0.8, 1.0), random->Uniform(0.04, 0.15));
  } else {  // a tray
    size = Eigen::Vector3d(random->Uniform(0.25, 0.4), random->Uniform(0.18, 0.3),
                           random->Uniform(0.012, 0.025));
  }
  // Heavy enough not to tip under the target.
  return BackgroundModel(index, 1.0 + 4.0 * size.prod() / 0.01,
                         GridBox(size, {0.0, 0.0, 0.5 * size.z()}, 0.02).mesh);
}

// Radius of the object's footprint about its origin, and its lowest point, in orientation R_WO.
void Footprint(const ObjectModel& model, const Eigen::Matrix3d& R_WO, double* radius_m,
               double* min_z_m) {
  *radius_m = 0.0;
  *min_z_m = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p_O : model.mesh.vertices_O) {
    const Eigen::Vector3d p = R_WO * p_O;
    *radius_m = std::max(*radius_m, p.head<2>().norm());
    *min_z_m = std::min(*min_z_m, p.z());
  }
}

// A colour temperature's tint, from warm (t = 0, about 3000 K) through white to cool (t = 1,
// about 7500 K), normalised to its largest channel.
Eigen::Vector3f LightTint(double t) {
  const Eigen::Vector3f warm(1.0f, 0.78f, 0.56f), cool(0.80f, 0.88f, 1.0f);
  const Eigen::Vector3f white = Eigen::Vector3f::Ones();
  const Eigen::Vector3f tint = t < 0.5 ? Eigen::Vector3f(warm + (white - warm) * float(2 * t))
                                       : Eigen::Vector3f(white + (cool - white) * float(2 * t - 1));
  return tint / tint.maxCoeff();
}

// A second colour near `base` (a grain or a speckle of the same material) or a random one.
Eigen::Vector3f SecondColor(const Eigen::Vector3f& base, Random* random) {
  if (random->Uniform() < 0.5) return (base * static_cast<float>(random->Uniform(0.5, 0.85)));
  return RandomColor(random);
}

SurfacePattern TablePattern(const Eigen::Vector3f& base, Random* random) {
  SurfacePattern pattern;
  const int kind = random->Index(4);  // plain, wood, checker, speckle (laminate, cloth)
  pattern.second_rgb = SecondColor(base, random);
  if (kind == 1) {
    pattern.kind = SurfacePattern::Kind::kStripes;
    pattern.second_rgb = base * static_cast<float>(random->Uniform(0.55, 0.8));
    pattern.scale_m = static_cast<float>(random->Uniform(0.008, 0.04));
    const double angle = random->Uniform(0.0, M_PI);
    pattern.axis = Eigen::Vector3f(std::cos(angle), std::sin(angle), 0.0f);
  } else if (kind == 2) {
    pattern.kind = SurfacePattern::Kind::kChecker;
    pattern.scale_m = static_cast<float>(random->Uniform(0.03, 0.1));
  } else if (kind == 3) {
    pattern.kind = SurfacePattern::Kind::kSpeckle;
    pattern.scale_m = static_cast<float>(random->Uniform(0.003, 0.03));
  }
  return pattern;
}

SurfacePattern ObjectPattern(const ObjectModel& model, const Eigen::Vector3f& base,
                             Random* random) {
  SurfacePattern pattern;
  const int kind = random->Index(5);  // plain, checker, stripes, speckle, label band
  pattern.second_rgb = SecondColor(base, random);
  pattern.scale_m = static_cast<float>(random->Uniform(0.005, 0.03));
  if (kind == 1) {
    pattern.kind = SurfacePattern::Kind::kChecker;
  } else if (kind == 2) {
    pattern.kind = SurfacePattern::Kind::kStripes;
    pattern.axis = random->Uniform() < 0.5 ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f::UnitX();
  } else if (kind == 3) {
    pattern.kind = SurfacePattern::Kind::kSpeckle;
  } else if (kind == 4) {
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (const Eigen::Vector3d& p : model.mesh.vertices_O) {
      low = std::min(low, p.z());
      high = std::max(high, p.z());
    }
    const double a = random->Uniform(0.15, 0.6), b = random->Uniform(0.1, 0.4);
    pattern.kind = SurfacePattern::Kind::kBand;
    pattern.second_rgb = RandomColor(random);
    pattern.band_m =
        Eigen::Vector2f(low + a * (high - low), low + std::min(0.95, a + b) * (high - low));
  }
  return pattern;
}

// A pale wall or floor colour: a grey with a tint.
Eigen::Vector3f SurfaceColor(double low, double high, Random* random) {
  const float grey = static_cast<float>(random->Uniform(low, high));
  Eigen::Vector3f color;
  for (int c = 0; c < 3; ++c) color[c] = grey * static_cast<float>(random->Uniform(0.85, 1.0));
  return color;
}

RoomBox MakeRoomBox(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& size_m,
                    const Eigen::Vector3f& color, bool textures, Random* random) {
  RoomBox box;
  box.X_WB = X_WB;
  box.size_m = size_m;
  box.color_rgb = color;
  if (textures) box.pattern = TablePattern(color, random);
  return box;
}

Eigen::Isometry3d BoxPose(const Eigen::Vector3d& center_W, double yaw_rad) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = center_W;
  return X_WB;
}

// The room around the table: its four legs, a floor, four walls of a room (rotated and off-centre
// at random), furniture and shelves along the walls, small boxes on the furniture. Every part
// stays beyond the farthest camera `options` can place (its horizontal reach from the target plus
// a margin), so no view is blocked, and below or beside the table top, so no object touches it.
std::vector<RoomBox> RandomRoom(const TableDescription& table, const SceneRandomization& options,
                                const Eigen::Vector3f& table_color, bool textures, Random* random) {
  std::vector<RoomBox> room;
  const double height = random->Uniform(0.70, 0.78);  // floor to table top
  const double floor_z = table.top_z_m - height;
  const double leg = 0.05, leg_length = height - table.thickness_m;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d center(sx * (0.5 * table.size_m.x() - 0.04 - 0.5 * leg),
                                   sy * (0.5 * table.size_m.y() - 0.04 - 0.5 * leg),
                                   floor_z + 0.5 * leg_length);
      room.push_back(MakeRoomBox(BoxPose(center, 0.0), {leg, leg, leg_length}, table_color * 0.8f,
                                 false, random));
    }
  }
  // The target settles within a few centimetres of the table centre; 0.15 m covers a roll.
  const double camera_reach =
      options.camera_distance_max_m * std::cos(options.camera_elevation_min_rad) + 0.15;
  const double band = 0.6;  // furniture and shelves stand this close to a wall
  const double clearance = std::max(camera_reach, 0.5 * table.size_m.norm()) + 0.1 + band;
  const double yaw = random->Uniform(0.0, 2.0 * M_PI);
  const Eigen::Vector2d offset(random->Uniform(-0.3, 0.3), random->Uniform(-0.3, 0.3));
  const Eigen::Vector2d half(clearance + std::abs(offset.x()) + random->Uniform(0.0, 1.5),
                             clearance + std::abs(offset.y()) + random->Uniform(0.0, 1.5));
  const Eigen::Rotation2Dd R(yaw);
  const auto to_world = [&](double x, double y, double z) {
    const Eigen::Vector2d xy = R * (offset + Eigen::Vector2d(x, y));
    return Eigen::Vector3d(xy.x(), xy.y(), z);
  };
  const double floor_thickness = 0.02, wall_height = random->Uniform(2.3, 3.0), wall = 0.05;
  room.push_back(MakeRoomBox(BoxPose(to_world(0, 0, floor_z - 0.5 * floor_thickness), yaw),
                             {2 * half.x() + 0.2, 2 * half.y() + 0.2, floor_thickness},
                             SurfaceColor(0.2, 0.7, random), textures, random));
  const Eigen::Vector3f wall_color = SurfaceColor(0.55, 0.95, random);
  for (int side = 0; side < 4; ++side) {
    const bool along_x = side < 2;  // walls at y = +-half.y run along x
    const double sign = side % 2 == 0 ? 1.0 : -1.0;
    const double length = along_x ? 2 * half.x() : 2 * half.y();
    const double distance = along_x ? half.y() : half.x();
    // The wall's frame: x along it, y into the room.
    const double wall_yaw = yaw + (along_x ? 0.0 : 0.5 * M_PI) + (sign > 0 ? M_PI : 0.0);
    const auto at = [&](double along, double in, double z) {
      const double u = along, w = distance - in;
      return along_x ? to_world(sign > 0 ? -u : u, sign * w, z)
                     : to_world(sign * w, sign > 0 ? u : -u, z);
    };
    room.push_back(MakeRoomBox(BoxPose(at(0.0, -0.5 * wall, floor_z + 0.5 * wall_height), wall_yaw),
                               {length + 2 * wall, wall, wall_height}, wall_color, textures,
                               random));
    // Furniture: cabinets, chairs, boxes against the wall; sometimes a shelf above.
    const int pieces = random->Index(3);
    for (int k = 0; k < pieces; ++k) {
      const Eigen::Vector3d size(random->Uniform(0.3, 1.0), random->Uniform(0.25, band),
                                 random->Uniform(0.3, 1.4));
      const double along = random->Uniform(-0.5, 0.5) * std::max(0.0, length - size.x());
      const Eigen::Vector3d center = at(along, 0.5 * size.y() + 0.01, floor_z + 0.5 * size.z());
      room.push_back(
          MakeRoomBox(BoxPose(center, wall_yaw), size, RandomColor(random), textures, random));
      const int items = random->Index(3);
      for (int m = 0; m < items; ++m) {
        const Eigen::Vector3d item(random->Uniform(0.05, 0.25), random->Uniform(0.05, 0.2),
                                   random->Uniform(0.05, 0.3));
        const double item_along = along + random->Uniform(-0.4, 0.4) * (size.x() - item.x());
        const double item_in = 0.01 + random->Uniform(0.0, size.y() - item.y()) + 0.5 * item.y();
        room.push_back(
            MakeRoomBox(BoxPose(at(item_along, item_in, floor_z + size.z() + 0.5 * item.z()),
                                wall_yaw + random->Uniform(-0.5, 0.5)),
                        item, RandomColor(random), textures, random));
      }
    }
    if (random->Uniform() < 0.3) {
      const Eigen::Vector3d size(random->Uniform(0.6, 1.6), random->Uniform(0.2, 0.35), 0.03);
      const double along = random->Uniform(-0.5, 0.5) * std::max(0.0, length - size.x());
      room.push_back(MakeRoomBox(
          BoxPose(at(along, 0.5 * size.y(), floor_z + random->Uniform(1.0, 1.9)), wall_yaw), size,
          RandomColor(random), textures, random));
    }
  }
  return room;
}

// The appearance parts of `scene` that `options` switch on, from their own stream.
void RandomizeAppearance(const ObjectLibrary& library, const AppearanceRandomization& options,
                         Random* random, SceneDescription* scene) {
  if (options.textures) {
    scene->table_pattern = TablePattern(scene->table_color_rgb, random);
    for (SceneObject& object : scene->objects) {
      object.pattern = ObjectPattern(ModelOf(object, library), object.color_rgb, random);
    }
  }
  if (options.lights) {
    scene->light.color_rgb = LightTint(random->Uniform());
    const int extra = random->Index(3);
    for (int k = 0; k < extra; ++k) {
      RenderLight light;
      const double azimuth = random->Uniform(0.0, 2.0 * M_PI);
      const double elevation = random->Uniform(15.0, 90.0) * M_PI / 180.0;
      light.direction_W =
          -Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      light.intensity = random->Uniform(0.1, 0.5);
      light.ambient = 0.0;
      light.color_rgb = LightTint(random->Uniform());
      scene->extra_lights.push_back(light);
    }
  }
  if (options.camera_effects) {
    ColorCameraEffects& effects = scene->color_effects;
    effects.enabled = true;
    effects.exposure = static_cast<float>(random->Uniform(0.7, 1.3));
    for (int c = 0; c < 3; ++c) {
      effects.white_balance[c] = static_cast<float>(random->Uniform(0.85, 1.15));
    }
    effects.blur_sigma_px =
        random->Uniform() < 0.5 ? 0.0f : static_cast<float>(random->Uniform(0.3, 1.2));
    effects.noise_sigma = static_cast<float>(random->Uniform(0.0, 6.0));
    effects.shift_u_px = random->Index(5) - 2;
    effects.shift_v_px = random->Index(5) - 2;
    effects.seed = scene->seed ^ 0xc01011eULL;
  }
}

}  // namespace

void SceneRandomization::ValidateFraction(double fraction, const char* flag) {
  if (!(fraction >= 0.0 && fraction <= 1.0)) {
    throw InputError("", flag, "must be in [0, 1], got " + std::to_string(fraction));
  }
}

void SceneRandomization::Validate(const ObjectLibrary& library) const {
  if (objects.empty()) throw InputError("", "--object", "at least one object is needed");
  for (const std::string& name : objects) library.Get(name, "--object");
  ValidateTumbleFraction(tumble_fraction);
  ValidateFraction(support_fraction, "--supports");
  if (distractors < 0 || distractors > 20) {
    throw InputError("", "--distractors", "must be 0..20, got " + std::to_string(distractors));
  }
  if (!(camera_distance_min_m > 0.0 && camera_distance_min_m <= camera_distance_max_m)) {
    throw InputError("", "SceneRandomization.camera_distance_min_m", "invalid distance range");
  }
  if (!(camera_elevation_min_rad > 0.0 && camera_elevation_min_rad <= camera_elevation_max_rad &&
        camera_elevation_max_rad < M_PI / 2)) {
    throw InputError("", "SceneRandomization.camera_elevation_min_rad", "invalid elevation range");
  }
}

namespace {

// A stable pose of `model`, drawn by probability: the annotation's, else its mesh's own.
StablePose DrawStablePose(const ObjectModel& model, Random* random) {
  std::vector<StablePose> computed;
  const std::vector<StablePose>* poses = &model.stable_poses;
  if (poses->empty()) {
    computed = ComputeStablePoses(model.mesh, ApproximateCentreOfMass(model.mesh));
    poses = &computed;
  }
  double u = random->Uniform();
  for (const StablePose& pose : *poses) {
    if (u < pose.probability) return pose;
    u -= pose.probability;
  }
  return poses->front();
}

}  // namespace

std::vector<Eigen::Matrix3d> RestingPoses(const ObjectModel& model) {
  std::vector<Eigen::Matrix3d> poses{Eigen::Matrix3d::Identity()};
  if (model.symmetry.type != Symmetry::Type::kNone) {
    poses.push_back(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix());
  }
  return poses;
}

const ObjectModel& ModelOf(const SceneObject& object, const ObjectLibrary& library) {
  if (object.distractor) return object.distractor_model;
  const ObjectModel* model = library.Find(object.name);
  MESHGRASP_DEMAND(model != nullptr);
  return *model;
}

SceneDescription RandomScene(const ObjectLibrary& library, const SceneRandomization& options,
                             const CameraPreset& camera, std::uint64_t seed) {
  options.Validate(library);
  Random random(seed);
  SceneDescription scene;
  scene.seed = seed;
  scene.camera = camera;

  std::vector<SceneObject> objects;
  for (const std::string& name : options.objects) {
    SceneObject object;
    object.name = name;
    objects.push_back(object);
  }
  for (int k = 0; k < options.distractors; ++k) {
    SceneObject object;
    object.name = "distractor_" + std::to_string(k);
    object.distractor = true;
    object.distractor_model = MakeDistractor(k, &random);
    objects.push_back(std::move(object));
  }

  std::vector<Eigen::Vector3d> placed;  // x, y, footprint radius
  Random tumble(seed ^ 0x7b3b1e5eedULL);
  Random rest(seed ^ 0x57ab1e905eULL);
  // The target's support, last of the objects: placed first, at the table centre, yawed.
  Random support(seed ^ 0x5c99e7ULL);
  double support_top_m = 0.0;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  Eigen::Vector2d support_half = Eigen::Vector2d::Zero();
  if (options.support_fraction > 0.0 && support.Uniform() < options.support_fraction) {
    SceneObject object;
    object.distractor = true;
    object.distractor_model = MakeSupport(static_cast<int>(objects.size()), &support);
    object.name = object.distractor_model.name;
    const AxisAlignedBox box = ComputeBoundingBox(object.distractor_model.mesh);
    support_half = 0.5 * box.Size().head<2>();
    support_top_m = box.max.z();
    X_WS.linear() =
        Eigen::AngleAxisd(support.Uniform(0.0, 2.0 * M_PI), Eigen::Vector3d::UnitZ()).matrix();
    X_WS.translation() = Eigen::Vector3d(support.Uniform(-0.03, 0.03), support.Uniform(-0.03, 0.03),
                                         scene.table.top_z_m + kDropHeightM);
    object.X_WO_drop = X_WS;
    object.color_rgb = RandomColor(&support);
    placed.emplace_back(X_WS.translation().x(), X_WS.translation().y(), support_half.norm());
    objects.push_back(std::move(object));
  }
  const bool on_support = support_top_m > 0.0;
  for (size_t i = 0; i < objects.size() - (on_support ? 1 : 0); ++i) {
    SceneObject& object = objects[i];
    const ObjectModel& model = ModelOf(object, library);
    const std::vector<Eigen::Matrix3d> resting = RestingPoses(model);
    Eigen::Matrix3d R_rest = options.allow_lying
                                 ? resting[random.Index(static_cast<int>(resting.size()))]
                                 : resting.front();
    if (options.stable_poses && !object.distractor && options.allow_lying) {
      R_rest = RestingRotation(DrawStablePose(model, &rest));
    }
    Eigen::Matrix3d R_WO =
        Eigen::AngleAxisd(random.Uniform(0.0, 2.0 * M_PI), Eigen::Vector3d::UnitZ()) * R_rest;
    if (options.tumble_fraction > 0.0 && tumble.Uniform() < options.tumble_fraction) {
      // A uniform rotation (Shoemake 1992: a unit quaternion from three uniforms).
      const double u1 = tumble.Uniform(), u2 = tumble.Uniform(), u3 = tumble.Uniform();
      const Eigen::Quaterniond q(
          std::sqrt(u1) * std::cos(2 * M_PI * u3), std::sqrt(1 - u1) * std::sin(2 * M_PI * u2),
          std::sqrt(1 - u1) * std::cos(2 * M_PI * u2), std::sqrt(u1) * std::sin(2 * M_PI * u3));
      R_WO = q.toRotationMatrix();
    }
    double radius = 0.0, min_z = 0.0;
    Footprint(model, R_WO, &radius, &min_z);
    // The target lands near the table centre (on its support, where it has one, as far inside
    // its top as its footprint allows); the others around it without overlapping. The search
    // widens its ring as attempts fail, so it always ends.
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
    double base_z = scene.table.top_z_m;
    if (i == 0 && on_support) {
      const Eigen::Vector2d room = (support_half.array() - radius).max(0.0).matrix();
      const Eigen::Vector3d p_S(support.Uniform(-1.0, 1.0) * room.x(),
                                support.Uniform(-1.0, 1.0) * room.y(), 0.0);
      xy = (X_WS * p_S).head<2>();
      base_z = X_WS.translation().z() + support_top_m;
    } else {
      for (int attempt = 0;; ++attempt) {
        const double reach = (i == 0 ? 0.05 : options.placement_radius_m) * (1.0 + 0.02 * attempt);
        const double angle = random.Uniform(0.0, 2.0 * M_PI);
        const double r = reach * std::sqrt(random.Uniform());
        xy = Eigen::Vector2d(r * std::cos(angle), r * std::sin(angle));
        bool clear = true;
        for (const Eigen::Vector3d& other : placed) {
          if ((xy - other.head<2>()).norm() < radius + other.z() + kPlacementGapM) clear = false;
        }
        if (clear) break;
      }
    }
    placed.emplace_back(xy.x(), xy.y(), radius);
    object.X_WO_drop.linear() = R_WO;
    object.X_WO_drop.translation() = Eigen::Vector3d(xy.x(), xy.y(), base_z - min_z + kDropHeightM);
    object.color_rgb = RandomColor(&random);
  }
  scene.objects = std::move(objects);

  scene.table_color_rgb = RandomColor(&random);
  const double light_azimuth = random.Uniform(0.0, 2.0 * M_PI);
  const double light_elevation = random.Uniform(30.0, 90.0) * M_PI / 180.0;
  scene.light.direction_W = -Eigen::Vector3d(std::cos(light_elevation) * std::cos(light_azimuth),
                                             std::cos(light_elevation) * std::sin(light_azimuth),
                                             std::sin(light_elevation));
  scene.light.intensity = random.Uniform(0.5, 1.0);
  scene.light.ambient = random.Uniform(0.2, 0.4);

  CameraPlacement& placement = scene.camera_placement;
  placement.distance_m =
      random.Uniform(options.camera_distance_min_m, options.camera_distance_max_m);
  placement.elevation_rad =
      random.Uniform(options.camera_elevation_min_rad, options.camera_elevation_max_rad);
  placement.azimuth_rad = random.Uniform(0.0, 2.0 * M_PI);
  placement.look_at_offset_m = Eigen::Vector3d(
      random.Uniform(-0.01, 0.01), random.Uniform(-0.01, 0.01), random.Uniform(-0.01, 0.01));
  placement.roll_rad = random.Uniform(-5.0, 5.0) * M_PI / 180.0;
  Random look(seed ^ 0xa99ea2a4ceULL);
  RandomizeAppearance(library, options.appearance, &look, &scene);
  if (options.appearance.room) {
    Random room(seed ^ 0x4003b0c5ULL);
    scene.room =
        RandomRoom(scene.table, options, scene.table_color_rgb, options.appearance.textures, &room);
  }
  return scene;
}

}  // namespace meshgrasp::sim
