// Frames per second of a full RgbdRenderer frame (draw + readback of all five outputs) at 640x480:
// a 1.2 x 0.8 x 0.04 m table and five objects of 5-9k triangles each, seen from about 45 degrees
// above the table. The meshes are generated here so the number does not depend on which object
// files are committed. Goal on the 2-core CPU-only machine (llvmpipe): >= 100 frames/s.
// BM_RenderLibraryScene draws the object library instead (the built-ins and `--objects DIR`,
// tests/sim/render/library_render_scene.h), bare and as a trial renders (with the depth sensor
// model), the scene mujoco_render_benchmark draws with MuJoCo.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <utility>
#include <vector>
#ifdef __GLIBC__
#include <malloc.h>  // mallopt
#endif

#include "perception/model/mesh_primitives.h"
#include "sim/render/camera_presets.h"
#include "sim/render/depth_sensor_model.h"
#include "sim/render/rgbd_renderer.h"
#include "tests/sim/render/library_render_scene.h"

namespace meshgrasp::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Closed box of `size`, centred, each face an n x n grid of quads (12 n^2 triangles), outward.
TriangleMesh SubdividedBox(const Eigen::Vector3d& size, int n) {
  TriangleMesh mesh;
  const Eigen::Vector3d h = size / 2.0;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      // (a, b, axis) right-handed when sign > 0; swap a and b for the negative face.
      int a = (axis + 1) % 3;
      int b = (axis + 2) % 3;
      if (sign < 0) std::swap(a, b);
      const int first = static_cast<int>(mesh.vertices_O.size());
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d p;
          p[axis] = sign * h[axis];
          p[a] = h[a] * (2.0 * i / n - 1.0);
          p[b] = h[b] * (2.0 * j / n - 1.0);
          mesh.vertices_O.push_back(p);
        }
      }
      const auto at = [&](int i, int j) { return first + i * (n + 1) + j; };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          mesh.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
          mesh.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
      }
    }
  }
  // Join the faces' shared edge vertices so the box is closed, as loaded meshes are.
  WeldVertices(&mesh, 1e-9);
  return mesh;
}

// Torus around z: 2 * major * minor triangles.
TriangleMesh Torus(double major_radius, double minor_radius, int major, int minor) {
  TriangleMesh mesh;
  for (int i = 0; i < major; ++i) {
    const double phi = 2.0 * kPi * i / major;
    for (int j = 0; j < minor; ++j) {
      const double theta = 2.0 * kPi * j / minor;
      const double r = major_radius + minor_radius * std::cos(theta);
      mesh.vertices_O.emplace_back(r * std::cos(phi), r * std::sin(phi),
                                   minor_radius * std::sin(theta));
    }
  }
  const auto at = [&](int i, int j) { return (i % major) * minor + (j % minor); };
  for (int i = 0; i < major; ++i) {
    for (int j = 0; j < minor; ++j) {
      mesh.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      mesh.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return mesh;
}

// Camera at `eye` looking at `target`, image x along the world horizon, y down (OpenCV axes).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = z.cross(x);
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

// The table scene at 640x480, its meshes added to `renderer`; `triangles` receives their count.
RenderScene MakeTableScene(RgbdRenderer* renderer, long* triangles) {
  const std::vector<TriangleMesh> objects = {
      Icosphere({0.04, 0.04, 0.04}, 4),       // 5120 triangles
      SubdividedBox({0.06, 0.05, 0.12}, 25),  // 7500
      Torus(0.05, 0.018, 96, 48),             // 9216
      Icosphere({0.06, 0.035, 0.03}, 4),      // 5120
      SubdividedBox({0.1, 0.1, 0.03}, 21),    // 5292
  };
  RenderScene scene;
  scene.intrinsics.width_px = 640;
  scene.intrinsics.height_px = 480;
  scene.intrinsics.fx_px = 540.0;
  scene.intrinsics.fy_px = 540.0;
  scene.intrinsics.cx_px = 319.5;
  scene.intrinsics.cy_px = 239.5;
  scene.X_WC = LookAt({0.0, -0.6, 0.6}, {0.0, 0.0, 0.03});
  scene.background_rgb = {0.1f, 0.1f, 0.12f};

  RenderInstance table;
  table.mesh = renderer->AddMesh(SubdividedBox({1.2, 0.8, 0.04}, 1), {});
  table.X_WO.translation() = Eigen::Vector3d(0, 0, -0.02);  // top face at z = 0
  table.color_rgb = {0.55f, 0.4f, 0.25f};
  table.instance_id = 1;
  scene.instances.push_back(table);
  const Eigen::Vector3d positions_W[] = {{-0.2, 0.05, 0.04},
                                         {0.05, 0.12, 0.06},
                                         {0.2, -0.05, 0.018},
                                         {-0.05, -0.12, 0.03},
                                         {0.22, 0.18, 0.015}};
  *triangles = 12;
  for (size_t i = 0; i < objects.size(); ++i) {
    RenderInstance object;
    object.mesh = renderer->AddMesh(
        objects[i],
        std::vector<std::uint16_t>(objects[i].triangles.size(), static_cast<std::uint16_t>(i + 1)));
    object.X_WO = Eigen::Translation3d(positions_W[i]) *
                  Eigen::AngleAxisd(0.7 * static_cast<double>(i), Eigen::Vector3d::UnitZ());
    object.color_rgb = {0.2f + 0.15f * i, 0.8f - 0.1f * i, 0.5f};
    object.instance_id = static_cast<std::uint16_t>(i + 2);
    scene.instances.push_back(object);
    *triangles += static_cast<long>(objects[i].triangles.size());
  }
  return scene;
}

// glibc gives free memory at the top of its heap back to the kernel as soon as more than
// M_TRIM_THRESHOLD (128 KiB) is free, and llvmpipe frees its per-frame binning memory (about
// 4.5 MB in 64 KiB blocks for this scene) after every frame, so every frame faults those pages in
// again: on this VM that costs more than the rendering itself (strace: ~34 brk calls per frame).
// A process that renders many frames should keep them, with this or, without code,
// MALLOC_TRIM_THRESHOLD_=67108864 MALLOC_MMAP_THRESHOLD_=33554432 in the environment. The
// renderer does not change process-wide allocator settings behind its caller's back.
bool KeepHeapPages() {
#ifdef __GLIBC__
  // Setting the trim threshold also freezes glibc's dynamic mmap threshold at 128 KiB, after which
  // every large allocation (a fresh RenderOutput's 1.2 MB images) would be a fresh mmap; 32 MiB is
  // the largest mmap threshold glibc accepts.
  return mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 64 << 20) == 1;
#else
  return false;
#endif
}

// Arguments: fresh_output 1 renders with Render (a new RenderOutput per frame) instead of
// RenderInto (one reused output); keep_heap 1 applies KeepHeapPages() first. The allocator setting
// cannot be undone within the process, so the keep_heap:0 cases are registered (and run) first.
void BM_RenderTableWithFiveObjects(benchmark::State& state) {
  const bool fresh_output = state.range(0) == 1;
  const bool keep_heap = state.range(1) == 1;
  static bool heap_kept = false;
  if (keep_heap && !heap_kept) {
    if (!KeepHeapPages()) {
      state.SkipWithError("mallopt failed or not glibc");
      return;
    }
    heap_kept = true;
  }
  if (!keep_heap && heap_kept) {
    state.SkipWithError("keep_heap:0 must run before any keep_heap:1 case in the same process");
    return;
  }
  const std::unique_ptr<RgbdRenderer> renderer = RgbdRenderer::Create();
  long triangles = 0;
  const RenderScene scene = MakeTableScene(renderer.get(), &triangles);
  RenderOutput output;
  for (auto _ : state) {
    if (fresh_output) {
      output = renderer->Render(scene);
    } else {
      renderer->RenderInto(scene, &output);
    }
    benchmark::DoNotOptimize(output.depth_m.data());
    benchmark::ClobberMemory();
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.SetLabel(renderer->Description());
}
BENCHMARK(BM_RenderTableWithFiveObjects)
    ->ArgNames({"fresh_output", "keep_heap"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

std::vector<std::string> g_objects_dirs;  // --objects, from main

// The library's objects on the table; sensor 1 adds what a trial's render adds to the draw: the
// grey levels and the depth sensor model of the default camera (realsense-f200), with noise.
void BM_RenderLibraryScene(benchmark::State& state) {
  const bool sensor = state.range(0) == 1;
  KeepHeapPages();  // as the tool does (tools/meshgrasp_main.cpp)
  bench::LibraryScene library;
  bench::MakeLibraryScene(g_objects_dirs, &library);
  const std::unique_ptr<RgbdRenderer> renderer = RgbdRenderer::Create();
  RenderScene scene;
  scene.intrinsics = library.intrinsics;
  scene.X_WC = library.X_WC;
  scene.background_rgb = {0.1f, 0.1f, 0.12f};
  for (size_t i = 0; i < library.objects.size(); ++i) {
    RenderInstance instance;
    instance.mesh = renderer->AddMesh(*library.objects[i].mesh, {});
    instance.X_WO = library.objects[i].X_WO;
    instance.color_rgb = library.objects[i].color_rgb;
    instance.instance_id = static_cast<std::uint16_t>(i + 1);
    scene.instances.push_back(instance);
  }
  const CameraPreset camera = LoadCameraPreset(kDefaultCameraPreset);
  RenderOutput output;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    renderer->RenderInto(scene, &output);
    if (sensor) {
      const std::vector<float> grey = GreyLevels(output.color_rgb);
      DepthSensorOptions options;
      options.seed = ++frame;
      options.grey = &grey;
      std::vector<float> depth = ApplyDepthSensorModel(
          camera.sensor, scene.intrinsics, output.depth_m, output.cos_incidence, options);
      benchmark::DoNotOptimize(depth.data());
    }
    benchmark::DoNotOptimize(output.depth_m.data());
    benchmark::ClobberMemory();
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  bench::SaveFrameIfAsked("meshgrasp_library", output.width_px, output.height_px, output.color_rgb);
  state.counters["triangles"] = static_cast<double>(library.triangles);
  state.counters["objects"] = static_cast<double>(library.objects.size() - 1);
  state.SetLabel(renderer->Description());
}
BENCHMARK(BM_RenderLibraryScene)
    ->ArgNames({"sensor"})
    ->Args({0})
    ->Args({1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace meshgrasp::sim

// `--objects DIR` (repeatable) adds a directory of objects to BM_RenderLibraryScene's library.
int main(int argc, char** argv) {
  return meshgrasp::bench::LibraryBenchmarkMain(argc, argv, &meshgrasp::sim::g_objects_dirs);
}
