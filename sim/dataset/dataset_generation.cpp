#include "sim/dataset/dataset_generation.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "perception/classification/crops_file.h"
#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"
#include "perception/core/random.h"
#include "perception/core/workers.h"
#include "perception/frame/frame_io.h"
#include "perception/frame/pixel_rect.h"
#include "perception/model/mesh_io.h"
#include "sim/dataset/bop_format.h"
#include "sim/scene/scene_simulation.h"

namespace meshgrasp::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "meshgrasp-bop-1";

json AppearanceRecord(const AppearanceRandomization& appearance) {
  json record = json::object();
  for (const auto& [name, on] : appearance.Fields()) record[name] = on;
  return record;
}

json RowMajor(const Eigen::Matrix3d& R) {
  json rows = json::array();
  for (int k = 0; k < 9; ++k) rows.push_back(R(k / 3, k % 3));
  return rows;
}

json Box(const PixelRect& rect) {
  if (rect.Empty()) return json::array({-1, -1, 0, 0});  // BOP's convention for "not visible"
  return json::array({rect.x, rect.y, rect.w, rect.h});
}

// What identifies a dataset: a rerun must match it (the scene count may grow).
json Configuration(const ObjectLibrary& library, const DatasetOptions& options,
                   const CameraPreset& camera) {
  json objects = json::array();
  for (const ObjectModel& model : library.objects()) {
    objects.push_back({{"name", model.name}, {"obj_id", model.class_id}});
  }
  const SegmentationOptions& s = options.segmentation;
  json record = {{"format", kFormat},
                 {"seed", options.seed},
                 {"camera", camera.name},
                 {"views_per_scene", options.views_per_scene},
                 {"max_objects", options.max_objects},
                 {"max_distractors", options.max_distractors},
                 {"crop_label_fraction", options.crop_label_fraction},
                 {"objects", objects},
                 {"appearance", AppearanceRecord(options.appearance)},
                 {"tumble_fraction", options.tumble_fraction},
                 {"support_fraction", options.support_fraction},
                 {"segmentation",
                  {{"topk", s.topk},
                   {"depth_jump_m", s.depth_jump_m},
                   {"remove_support_plane", s.remove_support_plane},
                   {"further_support_planes", s.further_support_planes}}}};
  // Only when on, so that the datasets made before the option keep their configuration.
  if (options.stable_poses) record["stable_poses"] = true;
  return record;
}

void WriteJson(const fs::path& path, const json& value) {
  WriteTextFileAtomically(path.string(), value.dump(2) + "\n");
}

// The dataset-level files: camera, models in millimetres, models_info.
void WriteDatasetFiles(const ObjectLibrary& library, const CameraPreset& camera,
                       const fs::path& out) {
  const CameraFile file{camera.intrinsics, camera.sensor.depth_unit_m * 1000.0};
  WriteCameraFile(file, (out / "camera.json").string());
  fs::create_directories(out / "models");
  json info = json::object();
  for (const ObjectModel& model : library.objects()) {
    TriangleMesh millimetres = model.mesh;
    for (Eigen::Vector3d& v : millimetres.vertices_O) v *= 1000.0;
    SaveMesh(millimetres, (out / "models" / ("obj_" + BopIndex(model.class_id) + ".ply")).string());
    const AxisAlignedBox box = ComputeBoundingBox(millimetres);
    info[std::to_string(model.class_id)] = {{"diameter", model.diameter_m * 1000.0},
                                            {"min_x", box.min.x()},
                                            {"min_y", box.min.y()},
                                            {"min_z", box.min.z()},
                                            {"size_x", box.Size().x()},
                                            {"size_y", box.Size().y()},
                                            {"size_z", box.Size().z()}};
  }
  WriteJson(out / "models" / "models_info.json", info);
}

struct SceneCounts {
  int images = 0;
  int crops = 0;
};

// Which objects a scene holds: 1..max_objects distinct library objects and 0..max_distractors
// primitives, placed by RandomScene. `random` goes on to draw the scene's further views.
SceneDescription DrawScene(const ObjectLibrary& library, const DatasetOptions& options,
                           const CameraPreset& camera, Random* random,
                           SceneRandomization* randomization) {
  std::vector<std::string> names;
  for (const ObjectModel& model : library.objects()) names.push_back(model.name);
  for (size_t i = names.size(); i > 1; --i)
    std::swap(names[i - 1], names[random->Index(static_cast<int>(i))]);
  const int object_count = 1 + random->Index(std::min<int>(options.max_objects, names.size()));
  randomization->objects.assign(names.begin(), names.begin() + object_count);
  randomization->distractors = random->Index(options.max_distractors + 1);
  randomization->appearance = options.appearance;
  randomization->tumble_fraction = options.tumble_fraction;
  randomization->support_fraction = options.support_fraction;
  randomization->stable_poses = options.stable_poses;
  return RandomScene(library, *randomization, camera, random->Fork());
}

// Another camera around the same settled scene, looking at `center_W`, from the same ranges.
void MoveCamera(const SceneRandomization& randomization, const Eigen::Vector3d& center_W,
                Random* random, SceneDescription* scene, SettledScene* settled) {
  CameraPlacement& placement = scene->camera_placement;
  placement.distance_m =
      random->Uniform(randomization.camera_distance_min_m, randomization.camera_distance_max_m);
  placement.elevation_rad = random->Uniform(randomization.camera_elevation_min_rad,
                                            randomization.camera_elevation_max_rad);
  placement.azimuth_rad = random->Uniform(0.0, 2.0 * M_PI);
  settled->X_WC = CameraPoseLookingAt(placement, center_W);
}

// A rendered view of the scene being written, with the library objects it shows.
struct RenderedView {
  int index = 0;      // the view's image number in its scene
  std::string image;  // BopIndex(index): its files' stem
  SceneFrame frame;
  std::vector<BopObjectPose> poses;  // BOP's ground truth: the library objects, not distractors
};

// Renders view `index` and writes its colour and depth images.
RenderedView RenderView(const fs::path& folder, int index, const SceneDescription& scene,
                        const SettledScene& settled, const ObjectLibrary& library,
                        const CameraPreset& camera, SceneRenderer* renderer) {
  RenderedView view;
  view.index = index;
  view.image = BopIndex(index);
  view.frame = renderer->Render(scene, settled, library);
  const int w = camera.intrinsics.width_px, h = camera.intrinsics.height_px;
  WriteColorPng((folder / "rgb" / (view.image + ".png")).string(), w, h,
                view.frame.frame.color_rgb);
  WriteDepthPng((folder / "depth" / (view.image + ".png")).string(), w, h, view.frame.frame.depth_m,
                camera.sensor.depth_unit_m * 1000.0);
  view.poses = LibraryObjectPoses(scene, view.frame, library);
  return view;
}

// The view's scene_camera.json entry: cam_K, depth_scale, and the world-to-camera pose in mm.
json CameraEntry(const CameraPreset& camera, const Eigen::Isometry3d& X_WC) {
  const CameraIntrinsics& k = camera.intrinsics;
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  return {{"cam_K", {k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0}},
          {"depth_scale", camera.sensor.depth_unit_m * 1000.0},
          {"cam_R_w2c", RowMajor(X_CW.linear())},
          {"cam_t_w2c",
           {X_CW.translation().x() * 1000.0, X_CW.translation().y() * 1000.0,
            X_CW.translation().z() * 1000.0}}};
}

// Each ground-truth object's full and visible masks (mask/, mask_visib/) and its scene_gt_info
// entry; `visible_pixels` gets each one's visible pixel count, for the crops' object_share.
json WriteObjectMasks(const fs::path& folder, const RenderedView& view,
                      const SceneDescription& scene, const SettledScene& settled,
                      const ObjectLibrary& library, SceneRenderer* renderer,
                      std::vector<int>* visible_pixels) {
  const int w = view.frame.frame.width(), h = view.frame.frame.height();
  json info = json::array();
  visible_pixels->assign(view.poses.size(), 0);
  for (size_t g = 0; g < view.poses.size(); ++g) {
    const std::uint16_t label = static_cast<std::uint16_t>(view.poses[g].instance);
    const std::vector<std::uint16_t> silhouette =
        renderer->RenderSilhouette(scene, settled, library, view.poses[g].instance - 1);
    std::vector<std::uint16_t> all(silhouette.size()), visible(silhouette.size());
    int count_all = 0, count_valid = 0, count_visible = 0;
    for (size_t p = 0; p < silhouette.size(); ++p) {
      all[p] = silhouette[p] == label ? 255 : 0;
      visible[p] = view.frame.instance[p] == label ? 255 : 0;
      count_all += all[p] != 0;
      count_valid += all[p] != 0 && view.frame.frame.depth_m[p] > 0.0f;
      count_visible += visible[p] != 0;
    }
    (*visible_pixels)[g] = count_visible;
    const std::string name = view.image + "_" + BopIndex(static_cast<int>(g));
    WriteLabelPng((folder / "mask" / (name + ".png")).string(), w, h, all);
    WriteLabelPng((folder / "mask_visib" / (name + ".png")).string(), w, h, visible);
    info.push_back(
        {{"bbox_obj", Box(MaskBoundingRect(all, w, h, 255))},
         {"bbox_visib", Box(MaskBoundingRect(visible, w, h, 255))},
         {"px_count_all", count_all},
         {"px_count_valid", count_valid},
         {"px_count_visib", count_visible},
         {"visib_fract", count_all > 0 ? static_cast<double>(count_visible) / count_all : 0.0}});
  }
  return info;
}

// The classifier's crops of a view: Algorithm 1's segments (seeded with `seed`), each labelled by
// the library object covering at least crop_label_fraction of it, else background; their images
// written (WriteCropImages) and their records appended to `crops` for crops.json.
void AddSegmentCrops(const fs::path& folder, const RenderedView& view,
                     const std::vector<int>& visible_pixels, size_t scene_objects,
                     const DatasetOptions& options, std::uint64_t seed,
                     std::vector<CropRecord>* crops) {
  SegmentationOptions segmentation = options.segmentation;
  segmentation.seed = seed;
  const SegmentationResult segments = SegmentDepth(view.frame.frame, segmentation);
  for (size_t s = 0; s < segments.segments.size(); ++s) {
    const Segment& segment = segments.segments[s];
    std::vector<int> cover(scene_objects + 1, 0);  // pixels of each instance label
    for (size_t p = 0; p < segment.mask.size(); ++p) {
      if (segment.mask[p]) ++cover[view.frame.instance[p]];
    }
    CropRecord record;
    record.name = view.image + "_" + BopIndex(static_cast<int>(s));
    record.image = view.index;
    record.bbox = {segment.x, segment.y, segment.w, segment.h};
    record.distance_m = segment.distance_m;
    record.top_height_m = segment.top_height_m;
    for (size_t g = 0; g < view.poses.size(); ++g) {
      if (cover[view.poses[g].instance] >= options.crop_label_fraction * segment.pixel_count) {
        record.obj_id = view.poses[g].obj_id;
        record.gt_index = static_cast<int>(g);
      }
    }
    if (record.gt_index >= 0) {
      // How much of that object's visible pixels the segment holds.
      const int g = record.gt_index;
      record.object_share =
          visible_pixels[g] > 0
              ? static_cast<double>(cover[view.poses[g].instance]) / visible_pixels[g]
              : 0.0;
    }
    WriteCropImages(folder.string(), record.name, view.frame.frame, segment);
    crops->push_back(std::move(record));
  }
}

// Scene `index` of the dataset into `folder`: the scene is drawn and settled once, then each view
// is rendered from its own camera placement and written with its ground truth and crops.
SceneCounts WriteScene(const ObjectLibrary& library, const DatasetOptions& options,
                       const CameraPreset& camera, int index, SceneRenderer* renderer,
                       CollisionGeometryCache* geometry, const fs::path& folder) {
  Random random(SceneSeed(options.seed, index));
  SceneRandomization randomization;
  SceneDescription scene = DrawScene(library, options, camera, &random, &randomization);
  SettledScene settled = SettleScene(scene, library, geometry);
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) {
    fs::create_directories(folder / sub);
  }
  CreateCropFolders(folder.string());
  json scene_camera = json::object(), scene_gt_info = json::object();
  std::vector<std::vector<BopObjectPose>> gt;
  std::vector<CropRecord> crops;
  const ObjectModel& target = ModelOf(scene.objects.front(), library);
  const Eigen::Vector3d center_W = settled.X_WO.front() * ComputeBoundingBox(target.mesh).Center();
  for (int view = 0; view < options.views_per_scene; ++view) {
    if (view > 0) MoveCamera(randomization, center_W, &random, &scene, &settled);
    scene.seed = SceneSeed(options.seed, index) + static_cast<std::uint64_t>(view);  // noise draw
    const RenderedView rendered =
        RenderView(folder, view, scene, settled, library, camera, renderer);
    scene_camera[std::to_string(view)] = CameraEntry(camera, rendered.frame.X_WC);
    std::vector<int> visible_pixels;
    scene_gt_info[std::to_string(view)] =
        WriteObjectMasks(folder, rendered, scene, settled, library, renderer, &visible_pixels);
    gt.push_back(rendered.poses);
    AddSegmentCrops(folder, rendered, visible_pixels, scene.objects.size(), options, scene.seed,
                    &crops);
  }
  WriteJson(folder / "scene_camera.json", scene_camera);
  WriteTextFileAtomically((folder / "scene_gt.json").string(), BopSceneGtJson(gt));
  WriteJson(folder / "scene_gt_info.json", scene_gt_info);
  WriteCropsFile((folder / kCropsFileName).string(), crops);
  return {options.views_per_scene, static_cast<int>(crops.size())};
}

}  // namespace

std::uint64_t SceneSeed(std::uint64_t seed, int index) {
  // SplitMix64 of (seed, index): neighbouring indices give unrelated seeds.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(index) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

void DatasetOptions::Validate() const {
  if (out.empty()) throw InputError("", "--out", "an output directory is needed");
  if (scenes < 1) throw InputError("", "--scenes", "must be at least 1");
  if (views_per_scene < 1) throw InputError("", "DatasetOptions.views_per_scene", "at least 1");
  if (max_objects < 1) throw InputError("", "DatasetOptions.max_objects", "at least 1");
  if (max_distractors < 0) throw InputError("", "DatasetOptions.max_distractors", "at least 0");
  if (jobs < 0 || jobs > 1024) throw InputError("", "--jobs", "must be 0..1024 (0: every core)");
  if (!(crop_label_fraction > 0.0 && crop_label_fraction <= 1.0)) {
    throw InputError("", "DatasetOptions.crop_label_fraction", "must be in (0, 1]");
  }
  SceneRandomization::ValidateTumbleFraction(tumble_fraction);
  SceneRandomization::ValidateFraction(support_fraction, "--supports");
  segmentation.Validate();
}

DatasetReport GenerateDataset(const ObjectLibrary& library, const DatasetOptions& options,
                              const std::function<void(int, int)>& progress) {
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  const CameraPreset camera = LoadCameraPreset(options.camera);
  const fs::path out(options.out);
  const json configuration = Configuration(library, options, camera);
  const fs::path config_path = out / "datagen_config.json";
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw InputError(options.out, "--out", "exists and is not a directory");
  }
  if (fs::exists(out) && !fs::is_empty(out)) {
    if (!fs::exists(config_path)) {
      throw InputError(options.out, "--out",
                       "directory is not empty and was not made by meshgrasp datagen");
    }
    const json existing = ReadJsonFile(config_path.string());
    if (existing != configuration) {
      throw InputError(config_path.string(), "",
                       "the dataset in " + options.out +
                           " was made with another configuration (seed, camera, objects or "
                           "scene settings); use a new directory");
    }
  }
  fs::create_directories(out / "train");
  WriteJson(config_path, configuration);
  WriteDatasetFiles(library, camera, out);

  // Scenes on `jobs` workers, each with its own renderer (and EGL context), one collision
  // geometry cache shared: a scene's files depend on its index alone (SceneSeed), never on the
  // worker or the order.
  DatasetReport report;
  CollisionGeometryCache geometry;
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;  // guards report, done and the progress callback
  int done = 0;
  const auto work = [&] {
    SceneRenderer renderer;
    for (;;) {
      if (stop) return;
      const int index = next++;
      if (index >= options.scenes) return;
      const fs::path folder = out / "train" / BopIndex(index);
      SceneCounts counts;
      const bool skipped = fs::exists(folder);
      if (!skipped) {
        // Staged in a hidden folder, renamed when complete: an interrupted run leaves no half
        // scene.
        const fs::path staging = out / "train" / ("." + BopIndex(index) + ".partial");
        fs::remove_all(staging);
        fs::create_directories(staging);
        counts = WriteScene(library, options, camera, index, &renderer, &geometry, staging);
        fs::rename(staging, folder);
      }
      const std::lock_guard<std::mutex> lock(mutex);
      if (skipped) {
        ++report.scenes_skipped;
      } else {
        ++report.scenes_written;
        report.images += counts.images;
        report.crops += counts.crops;
      }
      ++done;
      if (progress) progress(done, options.scenes);
    }
  };
  RunWorkers(ResolveJobs(options.jobs, static_cast<size_t>(options.scenes)), stop, work);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace meshgrasp::sim
