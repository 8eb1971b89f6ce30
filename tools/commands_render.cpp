// `meshgrasp render`: one settled, rendered scene written in the BOP conventions.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "sim/dataset/bop_format.h"
#include "sim/render/depth_sensor_model.h"
#include "sim/scene/scene_simulation.h"
#include "tools/commands.h"

namespace meshgrasp::tools {
void WriteRenderedFrame(const sim::SceneDescription& scene, const sim::SettledScene& settled,
                        const sim::SceneFrame& frame, const ObjectLibrary& library,
                        const std::string& renderer, const std::string& out) {
  namespace fs = std::filesystem;
  fs::create_directories(out);
  const CameraIntrinsics& k = frame.frame.intrinsics;
  const int w = k.width_px, h = k.height_px;
  const auto path = [&out](const char* name) { return (fs::path(out) / name).string(); };
  CameraFile camera{k, scene.camera.sensor.depth_unit_m * 1000.0};
  std::vector<std::uint16_t> object_ids(frame.instance.size(), 0);
  for (size_t p = 0; p < frame.instance.size(); ++p) {
    const int instance = frame.instance[p];
    if (instance > 0 && !scene.objects[instance - 1].distractor) {
      object_ids[p] = static_cast<std::uint16_t>(
          library.Get(scene.objects[instance - 1].name, "object").class_id);
    }
  }
  nlohmann::json objects = nlohmann::json::array();
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const sim::SceneObject& object = scene.objects[i];
    const ObjectModel& model = sim::ModelOf(object, library);
    nlohmann::json regions = nlohmann::json::array();
    for (const GraspRegion& region : model.grasp_regions) regions.push_back(region.name);
    objects.push_back({{"instance", i + 1},
                       {"name", object.name},
                       {"distractor", object.distractor},
                       {"obj_id", object.distractor ? 0 : model.class_id},
                       {"grasp_regions", regions}});
  }
  const nlohmann::json info{
      {"seed", scene.seed},
      {"camera", scene.camera.name},
      {"sensor_noise", scene.sensor_noise},
      {"renderer", renderer},
      {"settle",
       {{"settled", settled.settle.settled},
        {"time_s", settled.settle.time_s},
        {"max_linear_speed_mps", settled.settle.max_linear_speed_mps}}},
      {"objects", objects},
      {"files",
       {{"mask.png", "obj_id (class id) per pixel, 0 = background"},
        {"instances.png", "scene object index + 1 per pixel (see objects), 0 = none"},
        {"grasp_regions.png", "grasp region index + 1 of the object shown, 0 = none"},
        {"depth_clean.png",
         "true depth within the sensor's range (0 beyond), without its noise or dropout, "
         "depth_scale units"}}}};
  WriteColorPng(path("color.png"), w, h, frame.frame.color_rgb);
  WriteDepthPng(path("depth.png"), w, h, frame.frame.depth_m, camera.depth_scale_mm);
  // The ideal sensor: its range and unit, so that a room far beyond the range (which a 16-bit
  // image at 1/32 mm cannot hold) reads 0 as it does in depth.png.
  const std::vector<float> ideal_depth_m =
      sim::ApplyDepthSensorModel(scene.camera.sensor, scene.camera.intrinsics, frame.clean_depth_m,
                                 std::vector<float>(frame.clean_depth_m.size(), 1.0f), {false, 0});
  WriteDepthPng(path("depth_clean.png"), w, h, ideal_depth_m, camera.depth_scale_mm);
  WriteLabelPng(path("mask.png"), w, h, object_ids);
  WriteLabelPng(path("instances.png"), w, h, frame.instance);
  WriteLabelPng(path("grasp_regions.png"), w, h, frame.region);
  WriteCameraFile(camera, path("camera.json"));
  WriteTextFileAtomically(path("scene_gt.json"),
                          sim::BopSceneGtJson({sim::LibraryObjectPoses(scene, frame, library)}));
  WriteTextFileAtomically(path("scene_info.json"), info.dump(2) + "\n");
}

void RegisterRenderCommand(CLI::App& app) {
  struct Flags {
    std::string object;
    std::uint64_t seed = 0;
    std::string out;
    std::string camera = sim::kDefaultCameraPreset;
    bool no_noise = false;
    int distractors = 0;
    double supports = 0.0;
    bool stable_poses = false;
    std::vector<std::string> objects_dirs;
    sim::AppearanceRandomization appearance;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* command =
      app.add_subcommand("render",
                         "Render one settled scene (BOP files: colour, depth, masks, "
                         "camera, ground-truth poses)");
  command->add_option("--object", flags->object, "The object on the table")->required();
  command->add_option("--seed", flags->seed, "Seed of the scene")->required();
  command->add_option("--out", flags->out, "Output directory")->required();
  command
      ->add_option("--camera", flags->camera,
                   "Camera preset (realsense-f200, realsense-d435, kinect-v1) or FILE.json")
      ->capture_default_str();
  command->add_flag("--no-noise", flags->no_noise, "Ideal depth: no sensor noise or dropout");
  command->add_option("--distractors", flags->distractors, "Distractor objects")
      ->capture_default_str();
  command
      ->add_option("--supports", flags->supports,
                   "Chance that the object stands on a stand or a tray of its own (0..1)")
      ->capture_default_str();
  command->add_flag("--stable-poses", flags->stable_poses,
                    "The object rests in one of its stable poses, drawn as often as it lands so");
  command->add_option("--objects", flags->objects_dirs, "Directory of your own objects");
  AddAppearanceFlags(command, &flags->appearance);
  command->callback([flags]() {
    const ObjectLibrary library = LoadDefaultObjectLibrary(flags->objects_dirs);
    const sim::CameraPreset camera = sim::LoadCameraPreset(flags->camera);
    sim::SceneRandomization randomization;
    randomization.objects = {flags->object};
    randomization.distractors = flags->distractors;
    randomization.appearance = flags->appearance;
    randomization.support_fraction = flags->supports;
    randomization.stable_poses = flags->stable_poses;
    sim::SceneDescription scene = sim::RandomScene(library, randomization, camera, flags->seed);
    scene.sensor_noise = !flags->no_noise;
    sim::CollisionGeometryCache geometry;
    const sim::SettledScene settled = sim::SettleScene(scene, library, &geometry);
    sim::SceneRenderer renderer;
    const sim::SceneFrame frame = renderer.Render(scene, settled, library);
    WriteRenderedFrame(scene, settled, frame, library, renderer.Description(), flags->out);
    std::fprintf(stderr, "rendered %s (seed %llu, %s) to %s\n", flags->object.c_str(),
                 static_cast<unsigned long long>(flags->seed), camera.name.c_str(),
                 flags->out.c_str());
  });
}

}  // namespace meshgrasp::tools
