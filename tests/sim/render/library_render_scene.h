#pragma once
// The render benchmarks' scene of library objects, described once for every renderer that draws
// it (meshgrasp's RgbdRenderer, MuJoCo's): a 1.2 x 0.8 x 0.04 m table with each object of the
// library standing on it in a row, seen at 640x480 from 0.9 m and 45 degrees above the table, as
// the bench's cameras see a scene. The objects come from the built-in library and from
// `--objects DIR` (ParseObjectsFlag), so that a scanned mesh of 16k triangles is measured as a
// trial would draw it.

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/model/object_library.h"

namespace meshgrasp::bench {

struct SceneObject {
  std::string name;
  const TriangleMesh* mesh = nullptr;  ///< metres, its own frame
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3f color_rgb = {0.7f, 0.7f, 0.7f};
};

struct LibraryScene {
  LibraryScene() = default;
  LibraryScene(const LibraryScene&) = delete;  // objects point into library and table_mesh
  LibraryScene& operator=(const LibraryScene&) = delete;

  ObjectLibrary library;
  TriangleMesh table_mesh;           ///< the table box, its top at z = 0 once placed
  std::vector<SceneObject> objects;  ///< the table first, then the library's objects
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< OpenCV axes: x right, y down
  long triangles = 0;
};

/// Removes `--objects DIR` and `--objects=DIR` from argv (the benchmark library refuses flags it
/// does not know) and returns the directories.
inline std::vector<std::string> ParseObjectsFlag(int* argc, char** argv) {
  std::vector<std::string> directories;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    if (std::strcmp(argv[i], "--objects") == 0 && i + 1 < *argc) {
      directories.push_back(argv[++i]);
    } else if (std::strncmp(argv[i], "--objects=", 10) == 0) {
      directories.push_back(argv[i] + 10);
    } else {
      argv[kept++] = argv[i];
    }
  }
  *argc = kept;
  return directories;
}

/// Fills `out` with the scene. Each object stands on its base (the library's object frames have
/// it on z = 0), the row's objects spaced by their sizes.
inline void MakeLibraryScene(const std::vector<std::string>& objects_dirs, LibraryScene* out) {
  LibraryScene& scene = *out;
  scene.library = LoadDefaultObjectLibrary(objects_dirs);
  const Eigen::Vector3d h(0.6, 0.4, 0.02);
  for (int k = 0; k < 8; ++k) {
    scene.table_mesh.vertices_O.emplace_back((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(),
                                             (k & 4) ? h.z() : -h.z());
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) scene.table_mesh.triangles.emplace_back(f[0], f[1], f[2]);

  SceneObject table;
  table.name = "table";
  table.mesh = &scene.table_mesh;
  table.X_WO.translation() = Eigen::Vector3d(0, 0, -0.02);
  table.color_rgb = {0.55f, 0.4f, 0.25f};
  scene.objects.push_back(table);
  scene.triangles = 12;

  const std::vector<ObjectModel>& models = scene.library.objects();
  double width = 0.0;
  for (const ObjectModel& model : models) width += std::min(model.diameter_m, 0.3);
  double x = -0.5 * width;
  for (size_t i = 0; i < models.size(); ++i) {
    const double slot = std::min(models[i].diameter_m, 0.3);
    SceneObject object;
    object.name = models[i].name;
    object.mesh = &models[i].mesh;
    object.X_WO = Eigen::Translation3d(x + 0.5 * slot, 0.0, 0.0) *
                  Eigen::AngleAxisd(0.6 * static_cast<double>(i), Eigen::Vector3d::UnitZ());
    object.color_rgb = {0.2f + 0.15f * (i % 5), 0.8f - 0.1f * (i % 5), 0.5f};
    scene.objects.push_back(object);
    scene.triangles += static_cast<long>(models[i].mesh.triangles.size());
    x += slot;
  }

  scene.intrinsics = {640, 480, 540.0, 540.0, 319.5, 239.5};
  const Eigen::Vector3d eye(0.0, -0.64, 0.64), target(0.0, 0.0, 0.06);
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x_axis = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  scene.X_WC.linear().col(0) = x_axis;
  scene.X_WC.linear().col(1) = z.cross(x_axis);
  scene.X_WC.linear().col(2) = z;
  scene.X_WC.translation() = eye;
}

/// The benchmarks' main: `--objects DIR` taken out of argv into `objects_dirs`, the library
/// loaded once before any benchmark (a bad directory is an error message and exit status 2, not
/// an exception inside a benchmark), then Google Benchmark on the rest of the arguments.
inline int LibraryBenchmarkMain(int argc, char** argv, std::vector<std::string>* objects_dirs) {
  *objects_dirs = ParseObjectsFlag(&argc, argv);
  try {
    LibraryScene probe;
    MakeLibraryScene(*objects_dirs, &probe);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "error: %s\n", error.what());
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

/// Where $MESHGRASP_BENCH_SAVE_DIR names a folder, writes `name`.png there (a benchmark's last
/// frame, to look at what was measured); RGB8, top row first.
inline void SaveFrameIfAsked(const std::string& name, int width, int height,
                             const std::vector<std::uint8_t>& rgb) {
  const char* dir = std::getenv("MESHGRASP_BENCH_SAVE_DIR");
  if (dir == nullptr) return;
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data())), bgr,
               cv::COLOR_RGB2BGR);
  cv::imwrite(std::string(dir) + "/" + name + ".png", bgr);
}

}  // namespace meshgrasp::bench
