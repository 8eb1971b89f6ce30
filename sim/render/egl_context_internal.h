#pragma once
// Internal to sim/render's .cpp files: a headless OpenGL 3.3 core context on EGL, with no X
// server and no surface (the renderer draws into its own framebuffer). The platform is chosen at
// run time: the EGL device platform on a machine with a GPU, Mesa's surfaceless platform (a GPU
// render node, or llvmpipe without one) elsewhere.

#include <EGL/egl.h>

#include <memory>
#include <string>

#include "sim/render/rgbd_renderer.h"

namespace meshgrasp::sim {

/// An initialised display with an OpenGL core context; owns both. Displays are shared between
/// contexts on the same platform (EGL returns the same one) and terminated with their last user.
class EglContext {
 public:
  /// Opens a context on options.egl_platform, or on $MESHGRASP_EGL_PLATFORM when that is set:
  /// "device" (GPU devices, then Mesa's software device), "surfaceless" (Mesa), or "auto" (GPU
  /// devices, then surfaceless, then Mesa's software device). The context is current on return.
  /// Throws InputError naming the variable or option for another name, and std::runtime_error
  /// listing every platform tried and why it failed when none gives an OpenGL 3.3 core context.
  static std::unique_ptr<EglContext> Open(const RendererOptions& options);

  /// Takes ownership of `context` on the initialised `display`; `platform` names it for
  /// Description(), e.g. "surfaceless" or "device 0".
  EglContext(EGLDisplay display, EGLContext context, std::string platform);
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  ~EglContext();

  /// Makes the context current on this thread. Cheap when it already is; needed when the caller
  /// switches threads or renderers. Throws std::runtime_error when EGL refuses.
  void MakeCurrent() const;

  const std::string& platform() const { return platform_; }

 private:
  EGLDisplay display_;
  EGLContext context_;
  std::string platform_;
};

}  // namespace meshgrasp::sim
