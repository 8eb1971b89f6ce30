// The EGL context behind the renderer's factory: the platform is chosen by option or
// $MESHGRASP_EGL_PLATFORM (validated), a forced platform works or says what it tried, and
// renderers sharing a display survive each other. Through the public factory only: the context's
// header is internal to sim/render.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include "perception/core/error.h"
#include "sim/render/rgbd_renderer.h"
#include "tests/sim/render/test_scenes.h"

namespace meshgrasp::sim {
namespace {

using render_test::Box;
using render_test::Rectangle;
using render_test::TestIntrinsics;

// Restores an environment variable on scope exit.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(EglContextTest, EnvironmentOverridesAndIsValidated) {
  {
    ScopedEnv env("MESHGRASP_EGL_PLATFORM", "bogus");
    EXPECT_THROW(RgbdRenderer::Create(), InputError);
  }
  {
    ScopedEnv env("MESHGRASP_EGL_PLATFORM", "");  // empty: the option decides
    RendererOptions options;
    options.egl_platform = "nonsense";
    EXPECT_THROW(RgbdRenderer::Create(options), InputError);
  }
}

TEST(EglContextTest, ForcedPlatformsWorkOrExplainWhy) {
  ScopedEnv env("MESHGRASP_EGL_PLATFORM", "");
  for (const std::string platform : {"surfaceless", "device"}) {
    RendererOptions options;
    options.egl_platform = platform;
    try {
      const auto renderer = RgbdRenderer::Create(options);
      EXPECT_EQ(renderer->Description().rfind(platform, 0), 0u) << renderer->Description();
    } catch (const std::runtime_error& error) {
      // Machines differ (no Mesa, no GPU); the failure must say what was tried.
      const std::string message = error.what();
      EXPECT_NE(message.find("tried"), std::string::npos) << message;
      EXPECT_NE(message.find(platform), std::string::npos) << message;
    }
  }
}

TEST(EglContextTest, TwoRenderersShareADisplaySafely) {
  auto first = RgbdRenderer::Create();
  auto second = RgbdRenderer::Create();
  RenderScene scene;
  scene.intrinsics = TestIntrinsics();
  RenderInstance instance;
  instance.mesh = first->AddMesh(Rectangle(0.2, 0.2), {});
  instance.instance_id = 1;
  instance.X_WO.translation() = Eigen::Vector3d(0, 0, 1);
  scene.instances = {instance};
  EXPECT_EQ(second->AddMesh(Box({0.1, 0.1, 0.1}), {}), 0);
  const RenderOutput from_first = first->Render(scene);
  const RenderOutput from_second = second->Render(scene);  // mesh 0 is its box
  EXPECT_NE(from_first.depth_m, from_second.depth_m);
  // Destroying one renderer (and with it a display user) leaves the other working.
  first.reset();
  const RenderOutput again = second->Render(scene);
  EXPECT_EQ(again.depth_m, from_second.depth_m);
}

}  // namespace
}  // namespace meshgrasp::sim
