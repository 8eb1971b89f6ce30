#include "sim/scene/scene_simulation.h"

#include <chrono>
#include <cmath>
#include <set>

#include "perception/core/error.h"
#include "perception/core/stopwatch.h"
#include "perception/model/mesh_primitives.h"
#include "sim/render/depth_sensor_model.h"

namespace meshgrasp::sim {
namespace {

// A key for a distractor mesh: its size and a coordinate sum identify the primitive well enough
// to reuse an upload across scenes (distractor models are made per scene).
std::string DistractorKey(const ObjectModel& model) {
  double sum = 0.0;
  for (const Eigen::Vector3d& v : model.mesh.vertices_O) sum += v.x() + 3.0 * v.y() + 7.0 * v.z();
  char key[96];
  std::snprintf(key, sizeof(key), "#%zu/%zu/%.12g", model.mesh.vertices_O.size(),
                model.mesh.triangles.size(), sum);
  return key;
}

}  // namespace

Eigen::Isometry3d CameraPoseLookingAt(const CameraPlacement& placement,
                                      const Eigen::Vector3d& look_at_W) {
  const double c = std::cos(placement.elevation_rad);
  const Eigen::Vector3d target = look_at_W + placement.look_at_offset_m;
  const Eigen::Vector3d p_WC =
      target + placement.distance_m * Eigen::Vector3d(c * std::cos(placement.azimuth_rad),
                                                      c * std::sin(placement.azimuth_rad),
                                                      std::sin(placement.elevation_rad));
  const Eigen::Vector3d z_C = (target - p_WC).normalized();
  const Eigen::Vector3d x_C = z_C.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  Eigen::Matrix3d R_WC;
  R_WC << x_C, y_C, z_C;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R_WC * Eigen::AngleAxisd(placement.roll_rad, Eigen::Vector3d::UnitZ());
  X_WC.translation() = p_WC;
  return X_WC;
}

SettledScene SettleScene(const SceneDescription& scene, const ObjectLibrary& library,
                         CollisionGeometryCache* geometry_cache, const PhysicsOptions& options) {
  PhysicsWorld world(scene.table, options, geometry_cache);
  return SettleSceneInto(scene, library, &world);
}

SettledScene SettleSceneInto(const SceneDescription& scene, const ObjectLibrary& library,
                             PhysicsWorld* world) {
  MESHGRASP_DEMAND(!scene.objects.empty());
  MESHGRASP_DEMAND(world != nullptr && world->object_count() == 0);
  for (const SceneObject& object : scene.objects) {
    world->AddObject(ModelOf(object, library), object.X_WO_drop);
  }
  SettledScene settled;
  settled.settle = SettleObjects(world);
  for (int i = 0; i < world->object_count(); ++i) settled.X_WO.push_back(world->Pose(i));
  const ObjectModel& target = ModelOf(scene.objects.front(), library);
  const Eigen::Vector3d center_W = settled.X_WO.front() * ComputeBoundingBox(target.mesh).Center();
  settled.X_WC = CameraPoseLookingAt(scene.camera_placement, center_W);
  return settled;
}

SceneRenderer::SceneRenderer(const RendererOptions& options)
    : renderer_(RgbdRenderer::Create(options)) {}

SceneRenderer::~SceneRenderer() = default;

std::string SceneRenderer::Description() const { return renderer_->Description(); }

int SceneRenderer::MeshCount() const { return renderer_->MeshCount(); }

void SceneRenderer::ForgetOtherDistractors(const SceneDescription& scene,
                                           const ObjectLibrary& library) {
  std::set<std::string> keep;
  for (const SceneObject& object : scene.objects) {
    if (object.distractor) keep.insert(DistractorKey(ModelOf(object, library)));
  }
  for (auto it = distractor_ids_.begin(); it != distractor_ids_.end();) {
    if (keep.count(it->first) > 0) {
      ++it;
      continue;
    }
    renderer_->RemoveMesh(it->second);
    it = distractor_ids_.erase(it);
  }
}

int SceneRenderer::MeshFor(const ObjectModel& model, bool distractor) {
  std::map<std::string, int>& ids = distractor ? distractor_ids_ : mesh_ids_;
  const std::string key = distractor ? DistractorKey(model) : model.name;
  const auto found = ids.find(key);
  if (found != ids.end()) return found->second;
  std::vector<std::uint16_t> labels(model.mesh.triangles.size(), 0);
  // Region index + 1 per triangle; where regions overlap, the first listed wins.
  for (size_t r = model.grasp_regions.size(); r-- > 0;) {
    for (int t : model.grasp_regions[r].triangles) labels[t] = static_cast<std::uint16_t>(r + 1);
  }
  const int id = renderer_->AddMesh(model.mesh, labels);
  ids[key] = id;
  return id;
}

RenderScene SceneRenderer::MakeRenderScene(const SceneDescription& scene,
                                           const SettledScene& settled,
                                           const ObjectLibrary& library, bool with_table,
                                           int only) {
  MESHGRASP_DEMAND(settled.X_WO.size() == scene.objects.size());
  ForgetOtherDistractors(scene, library);
  RenderScene render;
  render.intrinsics = scene.camera.intrinsics;
  render.X_WC = settled.X_WC;
  render.light = scene.light;
  render.extra_lights = scene.extra_lights;
  if (with_table) {
    if (table_mesh_ < 0 || table_size_m_ != scene.table.size_m ||
        table_thickness_m_ != scene.table.thickness_m) {
      const Eigen::Vector3d size(scene.table.size_m.x(), scene.table.size_m.y(),
                                 scene.table.thickness_m);
      if (table_mesh_ >= 0) renderer_->RemoveMesh(table_mesh_);
      table_mesh_ = -1;  // gone, even if the upload below throws
      table_mesh_ = renderer_->AddMesh(
          GridBox(size, Eigen::Vector3d(0, 0, -0.5 * scene.table.thickness_m), 0.1).mesh, {});
      table_size_m_ = scene.table.size_m;
      table_thickness_m_ = scene.table.thickness_m;
    }
    RenderInstance table;
    table.mesh = table_mesh_;
    table.X_WO.translation() = Eigen::Vector3d(0, 0, scene.table.top_z_m);
    table.color_rgb = scene.table_color_rgb;
    table.pattern = scene.table_pattern;
    table.instance_id = 0;
    render.instances.push_back(table);
    if (!scene.room.empty() && room_mesh_ < 0) {
      room_mesh_ = renderer_->AddMesh(
          GridBox(Eigen::Vector3d::Ones(), Eigen::Vector3d::Zero(), 0.5).mesh, {});
    }
    for (const RoomBox& box : scene.room) {
      RenderInstance instance;
      instance.mesh = room_mesh_;
      instance.X_WO = box.X_WB;
      instance.scale = box.size_m.cast<float>();
      instance.color_rgb = box.color_rgb;
      instance.pattern = box.pattern;
      instance.instance_id = 0;
      render.instances.push_back(instance);
    }
  }
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (only >= 0 && static_cast<int>(i) != only) continue;
    const SceneObject& object = scene.objects[i];
    RenderInstance instance;
    instance.mesh = MeshFor(ModelOf(object, library), object.distractor);
    instance.X_WO = settled.X_WO[i];
    instance.color_rgb = object.color_rgb;
    instance.pattern = object.pattern;
    instance.instance_id = static_cast<std::uint16_t>(i + 1);
    render.instances.push_back(instance);
  }
  return render;
}

std::vector<std::uint16_t> SceneRenderer::RenderSilhouette(const SceneDescription& scene,
                                                           const SettledScene& settled,
                                                           const ObjectLibrary& library,
                                                           int index) {
  MESHGRASP_DEMAND(index >= 0 && index < static_cast<int>(scene.objects.size()));
  return renderer_->Render(MakeRenderScene(scene, settled, library, false, index)).instance;
}

SceneFrame SceneRenderer::Render(const SceneDescription& scene, const SettledScene& settled,
                                 const ObjectLibrary& library, SceneRenderTiming* timing) {
  auto start = std::chrono::steady_clock::now();
  const RenderScene render = MakeRenderScene(scene, settled, library, true, -1);
  RenderOutput output = renderer_->Render(render);
  if (timing != nullptr) timing->draw_ms = MillisecondsSince(start);
  start = std::chrono::steady_clock::now();

  SceneFrame frame;
  frame.frame.intrinsics = scene.camera.intrinsics;
  // The sensor's dark-surface dropout sees the surfaces' shade, not the colour camera's effects;
  // a sensor without it needs no grey levels.
  const std::vector<float> grey =
      scene.camera.sensor.dark_grey > 0.0 ? GreyLevels(output.color_rgb) : std::vector<float>();
  frame.frame.color_rgb = std::move(output.color_rgb);
  ApplyColorCameraEffects(scene.color_effects, output.width_px, output.height_px,
                          &frame.frame.color_rgb);
  DepthSensorOptions sensor;
  sensor.noise = scene.sensor_noise;
  sensor.seed = scene.seed ^ 0x5eed5e75ULL;
  sensor.grey = grey.empty() ? nullptr : &grey;
  frame.frame.depth_m = ApplyDepthSensorModel(scene.camera.sensor, scene.camera.intrinsics,
                                              output.depth_m, output.cos_incidence, sensor);
  frame.clean_depth_m = std::move(output.depth_m);
  frame.instance = std::move(output.instance);
  frame.region = std::move(output.region);
  // Region labels are per mesh; a pixel of the table or a distractor has none.
  for (size_t p = 0; p < frame.region.size(); ++p) {
    const int instance = frame.instance[p];
    if (instance == 0 || scene.objects[instance - 1].distractor) frame.region[p] = 0;
  }
  frame.X_WC = settled.X_WC;
  for (const Eigen::Isometry3d& X_WO : settled.X_WO)
    frame.X_CO.push_back(settled.X_WC.inverse() * X_WO);
  if (timing != nullptr) timing->sensor_ms = MillisecondsSince(start);
  return frame;
}

}  // namespace meshgrasp::sim
