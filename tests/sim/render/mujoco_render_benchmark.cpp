// MuJoCo's renderer on the scene BM_RenderLibraryScene draws (tests/sim/render/
// library_render_scene.h: the table and the library's objects, `--objects DIR` added), on the
// same EGL stack, so that rgbd_renderer_benchmark's frames/s have a peer measured in the same run:
//   build/bench/rgbd_renderer_benchmark --benchmark_filter=Library
//   build/bench/mujoco_render_benchmark
// A frame is what a trial needs of a render: colour and metric depth read back, top row first.
// shadows 0 draws as meshgrasp's renderer does (one directional light, no shadow, no skybox);
// shadows 1 is MuJoCo's default look (a shadow map). Built where Debian's libmujoco-dev is found.

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/sim/render/library_render_scene.h"

namespace meshgrasp::bench {
namespace {

std::vector<std::string> g_objects_dirs;  // --objects, from main

// An OpenGL (compatibility profile, which MuJoCo's fixed-function renderer needs) context on
// Mesa's surfaceless platform or the first device, current on this thread without a surface.
class EglContext {
 public:
  EglContext() {
    const auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_display == nullptr) throw std::runtime_error("no eglGetPlatformDisplayEXT");
    display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY || eglInitialize(display_, nullptr, nullptr) != EGL_TRUE) {
      throw std::runtime_error("eglInitialize failed on the surfaceless platform");
    }
    const EGLint attributes[] = {EGL_SURFACE_TYPE,
                                 EGL_PBUFFER_BIT,
                                 EGL_RED_SIZE,
                                 8,
                                 EGL_GREEN_SIZE,
                                 8,
                                 EGL_BLUE_SIZE,
                                 8,
                                 EGL_ALPHA_SIZE,
                                 8,
                                 EGL_DEPTH_SIZE,
                                 24,
                                 EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT,
                                 EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (eglChooseConfig(display_, attributes, &config, 1, &count) != EGL_TRUE || count < 1) {
      throw std::runtime_error("no EGL config with RGBA8 and a 24-bit depth");
    }
    eglBindAPI(EGL_OPENGL_API);
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (context_ == EGL_NO_CONTEXT ||
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
      throw std::runtime_error("cannot create or make current an OpenGL context");
    }
  }
  ~EglContext() {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// The scene as MJCF: each mesh inline (vertex and face lists), a static geom per object, the
// camera at the scene's pose (MuJoCo's camera looks along its -z with y up: OpenCV's x and -y).
std::string SceneXml(const LibraryScene& scene, bool shadows) {
  std::ostringstream xml;
  xml.precision(9);
  const double fovy_deg =
      2.0 * std::atan(0.5 * scene.intrinsics.height_px / scene.intrinsics.fy_px) * 180.0 / M_PI;
  xml << "<mujoco><compiler angle=\"radian\"/><visual><global offwidth=\""
      << scene.intrinsics.width_px << "\" offheight=\"" << scene.intrinsics.height_px
      << "\"/><quality shadowsize=\"" << (shadows ? 4096 : 0) << "\"/></visual><asset>";
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    xml << "<mesh name=\"m" << i << "\" vertex=\"";
    for (const Eigen::Vector3d& v : scene.objects[i].mesh->vertices_O) {
      xml << v.x() << ' ' << v.y() << ' ' << v.z() << ' ';
    }
    xml << "\" face=\"";
    for (const Eigen::Vector3i& f : scene.objects[i].mesh->triangles) {
      xml << f.x() << ' ' << f.y() << ' ' << f.z() << ' ';
    }
    xml << "\"/>";
  }
  xml << "</asset><worldbody><light directional=\"true\" pos=\"0 0 2\" dir=\"-0.3 0.2 -1\" "
         "diffuse=\"0.8 0.8 0.8\" ambient=\"0.3 0.3 0.3\" castshadow=\""
      << (shadows ? "true" : "false") << "\"/>";
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    const Eigen::Quaterniond q(object.X_WO.linear());
    const Eigen::Vector3d& p = object.X_WO.translation();
    xml << "<geom type=\"mesh\" mesh=\"m" << i << "\" pos=\"" << p.x() << ' ' << p.y() << ' '
        << p.z() << "\" quat=\"" << q.w() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
        << "\" rgba=\"" << object.color_rgb.x() << ' ' << object.color_rgb.y() << ' '
        << object.color_rgb.z() << " 1\" contype=\"0\" conaffinity=\"0\"/>";
  }
  const Eigen::Matrix3d& R = scene.X_WC.linear();
  const Eigen::Vector3d& eye = scene.X_WC.translation();
  xml << "<camera name=\"camera\" pos=\"" << eye.x() << ' ' << eye.y() << ' ' << eye.z()
      << "\" xyaxes=\"" << R(0, 0) << ' ' << R(1, 0) << ' ' << R(2, 0) << ' ' << -R(0, 1) << ' '
      << -R(1, 1) << ' ' << -R(2, 1) << "\" fovy=\"" << fovy_deg << "\"/></worldbody></mujoco>";
  return xml.str();
}

void BM_MujocoRenderLibraryScene(benchmark::State& state) {
  const bool shadows = state.range(0) == 1;
  LibraryScene scene;
  MakeLibraryScene(g_objects_dirs, &scene);
  const EglContext gl;

  // MuJoCo parses from a virtual file system, so the scene needs no file on disk.
  const auto vfs = std::make_unique<mjVFS>();  // megabytes of file-name slots: not on the stack
  mj_defaultVFS(vfs.get());
  const std::string xml = SceneXml(scene, shadows);
  mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs->filedata[vfs->nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (model == nullptr) {
    state.SkipWithError((std::string("MuJoCo refused the scene: ") + error).c_str());
    return;
  }
  mjData* data = mj_makeData(model);
  mj_forward(model, data);

  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = 0;
  mjvOption option;
  mjv_defaultOption(&option);
  mjvScene mjv_scene;
  mjv_defaultScene(&mjv_scene);
  mjv_makeScene(model, &mjv_scene, 2000);
  mjrContext context;
  mjr_defaultContext(&context);
  mjr_makeContext(model, &context, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &context);
  mjv_scene.flags[mjRND_SKYBOX] = 0;
  mjv_scene.flags[mjRND_SHADOW] = shadows ? 1 : 0;

  const int width = scene.intrinsics.width_px, height = scene.intrinsics.height_px;
  const mjrRect viewport = {0, 0, width, height};
  std::vector<unsigned char> rgb(3 * width * height), rgb_top_down(rgb.size());
  std::vector<float> depth(width * height), depth_m(depth.size());
  const double extent = model->stat.extent;
  const double near = model->vis.map.znear * extent, far = model->vis.map.zfar * extent;
  for (auto _ : state) {
    mjv_updateScene(model, data, &option, nullptr, &camera, mjCAT_ALL, &mjv_scene);
    mjr_render(viewport, &mjv_scene, &context);
    mjr_readPixels(rgb.data(), depth.data(), viewport, &context);
    // OpenGL's bottom row first, depth in [0, 1] of the projection: top row first and metres,
    // as meshgrasp's renderer gives them.
    for (int v = 0; v < height; ++v) {
      const int from = height - 1 - v;
      std::memcpy(&rgb_top_down[3 * v * width], &rgb[3 * from * width], 3 * width);
      for (int u = 0; u < width; ++u) {
        const float d = depth[from * width + u];
        depth_m[v * width + u] =
            d >= 1.0f ? 0.0f : static_cast<float>(near * far / (far - d * (far - near)));
      }
    }
    benchmark::DoNotOptimize(depth_m.data());
    benchmark::DoNotOptimize(rgb_top_down.data());
    benchmark::ClobberMemory();
  }
  SaveFrameIfAsked(std::string("mujoco_shadows") + (shadows ? "1" : "0"), width, height,
                   rgb_top_down);
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(scene.triangles);
  state.counters["objects"] = static_cast<double>(scene.objects.size() - 1);
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  state.SetLabel(std::string("MuJoCo ") + mj_versionString() + ", " +
                 (renderer != nullptr ? renderer : "?"));
  mjr_freeContext(&context);
  mjv_freeScene(&mjv_scene);
  mj_deleteData(data);
  mj_deleteModel(model);
}
BENCHMARK(BM_MujocoRenderLibraryScene)
    ->ArgNames({"shadows"})
    ->Args({0})
    ->Args({1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace meshgrasp::bench

int main(int argc, char** argv) {
  return meshgrasp::bench::LibraryBenchmarkMain(argc, argv, &meshgrasp::bench::g_objects_dirs);
}
