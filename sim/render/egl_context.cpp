#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "perception/core/error.h"
#include "sim/render/egl_context_internal.h"

namespace meshgrasp::sim {
namespace {

const char* EglErrorName(EGLint error) {
  switch (error) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_CURRENT_SURFACE:
      return "EGL_BAD_CURRENT_SURFACE";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_NATIVE_PIXMAP:
      return "EGL_BAD_NATIVE_PIXMAP";
    case EGL_BAD_NATIVE_WINDOW:
      return "EGL_BAD_NATIVE_WINDOW";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST:
      return "EGL_CONTEXT_LOST";
    case EGL_BAD_DEVICE_EXT:
      return "EGL_BAD_DEVICE_EXT";
    default:
      return "unknown EGL error";
  }
}

std::string EglFailure(const char* call) {
  const EGLint error = eglGetError();
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04X", static_cast<unsigned>(error));
  return std::string(call) + " failed (" + EglErrorName(error) + ", " + code + ")";
}

// Whole-token match: "EGL_EXT_device_base" must not match inside "EGL_EXT_device_base_foo".
bool HasExtension(const char* extensions, const char* name) {
  if (extensions == nullptr) return false;
  const size_t length = std::strlen(name);
  for (const char* p = extensions; (p = std::strstr(p, name)) != nullptr; p += length) {
    const bool starts = p == extensions || p[-1] == ' ';
    const bool ends = p[length] == '\0' || p[length] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

// eglGetPlatformDisplay returns the same EGLDisplay for the same arguments, and eglTerminate is
// not reference counted, so two renderers on one platform share a display: terminating it when
// the first one dies would kill the other's context. Count the users here instead.
class DisplayUsers {
 public:
  static void Acquire(EGLDisplay display) {
    std::lock_guard<std::mutex> lock(Mutex());
    ++Counts()[display];
  }
  static void Release(EGLDisplay display) {
    std::lock_guard<std::mutex> lock(Mutex());
    auto it = Counts().find(display);
    if (it == Counts().end() || --it->second > 0) return;
    Counts().erase(it);
    eglTerminate(display);
  }
  // Terminates a display that failed a probe unless a live renderer uses it.
  static void TerminateIfUnused(EGLDisplay display) {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Counts().count(display) == 0) eglTerminate(display);
  }

 private:
  static std::mutex& Mutex() {
    static std::mutex mutex;
    return mutex;
  }
  static std::map<EGLDisplay, int>& Counts() {
    static std::map<EGLDisplay, int> counts;
    return counts;
  }
};

// Initialises `display` and creates a current OpenGL >= 3.3 core context without a surface.
// Returns nullptr and sets `why` on failure (the display is then terminated unless in use).
std::unique_ptr<EglContext> TryContext(EGLDisplay display, const std::string& platform,
                                       std::string* why) {
  if (display == EGL_NO_DISPLAY) {
    *why = EglFailure("eglGetPlatformDisplayEXT");
    return nullptr;
  }
  EGLint major = 0;
  EGLint minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    *why = EglFailure("eglInitialize");
    return nullptr;
  }
  const auto fail = [&](const std::string& reason) -> std::unique_ptr<EglContext> {
    *why = reason;
    DisplayUsers::TerminateIfUnused(display);
    return nullptr;
  };
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!HasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    return fail("display lacks EGL_KHR_surfaceless_context");
  }
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return fail(EglFailure("eglBindAPI(EGL_OPENGL_API)"));

  // No surface is ever created, but a config is still needed for the context; pbuffer configs
  // exist on both Mesa and NVIDIA, and a zero mask (any config) is the fallback.
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  for (const EGLint surface_type : {EGLint{EGL_PBUFFER_BIT}, EGLint{0}}) {
    const EGLint attributes[] = {EGL_SURFACE_TYPE, surface_type, EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_BIT, EGL_NONE};
    if (eglChooseConfig(display, attributes, &config, 1, &config_count) == EGL_TRUE &&
        config_count > 0) {
      break;
    }
  }
  if (config_count == 0) return fail("no EGLConfig with EGL_OPENGL_BIT");

  // Asking for 3.3 core gets the highest compatible core version (4.5 on llvmpipe, 4.6 on NVIDIA).
  // clang-format off
  const EGLint context_attributes[] = {
      EGL_CONTEXT_MAJOR_VERSION, 3,
      EGL_CONTEXT_MINOR_VERSION, 3,
      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
      EGL_NONE};
  // clang-format on
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) return fail(EglFailure("eglCreateContext(OpenGL 3.3 core)"));
  auto result = std::make_unique<EglContext>(display, context, platform);
  try {
    result->MakeCurrent();
  } catch (const std::exception& error) {
    result.reset();
    *why = error.what();
    return nullptr;
  }
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  GLint gl_major = 0;
  GLint gl_minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &gl_major);
  glGetIntegerv(GL_MINOR_VERSION, &gl_minor);
  if (renderer == nullptr || gl_major * 10 + gl_minor < 33) {
    result.reset();
    *why = "context reports OpenGL " + std::to_string(gl_major) + "." + std::to_string(gl_minor) +
           ", need 3.3";
    return nullptr;
  }
  return result;
}

// "auto", "device" or "surfaceless": $MESHGRASP_EGL_PLATFORM when set, else the option.
std::string ChoosePlatformRequest(const RendererOptions& options) {
  const char* variable = std::getenv("MESHGRASP_EGL_PLATFORM");
  const bool from_env = variable != nullptr && *variable != '\0';
  const std::string request = from_env ? variable : options.egl_platform;
  if (request == "auto" || request == "device" || request == "surfaceless") return request;
  throw InputError(from_env ? "$MESHGRASP_EGL_PLATFORM" : "RendererOptions", "egl_platform",
                   "must be auto, device or surfaceless, got '" + request + "'");
}

// The candidate platforms of one EglContext::Open and why each failed, for its error message.
class PlatformSearch {
 public:
  using Devices = std::vector<std::pair<EGLDeviceEXT, std::string>>;

  // Throws std::runtime_error when EGL lacks what every platform needs.
  PlatformSearch() : client_(eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS)) {
    if (client_ == nullptr) {
      throw std::runtime_error(
          "RgbdRenderer: EGL has no client extensions (EGL 1.5 or EGL_EXT_client_extensions "
          "needed); is libEGL from glvnd installed?");
    }
    get_platform_display_ = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!HasExtension(client_, "EGL_EXT_platform_base") || get_platform_display_ == nullptr) {
      throw std::runtime_error(
          "RgbdRenderer: EGL lacks EGL_EXT_platform_base (client extensions: '" +
          std::string(client_) +
          "'); is an EGL vendor library installed (Mesa's libegl-mesa0, "
          "NVIDIA's libEGL_nvidia)?");
    }
  }

  // Device platform: hardware devices first. Mesa also enumerates its software rasteriser as a
  // device (EGL_MESA_device_software); "auto" prefers surfaceless to it, since Mesa's surfaceless
  // platform uses a GPU render node when there is one and llvmpipe otherwise; "device" still
  // accepts the software device.
  void EnumerateDevices() {
    if (!HasExtension(client_, "EGL_EXT_platform_device") ||
        !HasExtension(client_, "EGL_EXT_device_enumeration")) {
      attempts_.push_back(
          "device: client extensions EGL_EXT_platform_device or "
          "EGL_EXT_device_enumeration missing");
      return;
    }
    auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLint count = 0;
    if (query_devices == nullptr || query_devices(0, nullptr, &count) != EGL_TRUE) {
      attempts_.push_back("device: " + EglFailure("eglQueryDevicesEXT"));
      return;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<size_t>(std::max(count, 0)));
    if (count > 0 && query_devices(count, devices.data(), &count) != EGL_TRUE) {
      attempts_.push_back("device: " + EglFailure("eglQueryDevicesEXT"));
      return;
    }
    if (count == 0) attempts_.push_back("device: eglQueryDevicesEXT found no devices");
    for (EGLint i = 0; i < count; ++i) {
      const char* extensions = query_device_string != nullptr
                                   ? query_device_string(devices[i], EGL_EXTENSIONS)
                                   : nullptr;
      const bool is_software = HasExtension(extensions, "EGL_MESA_device_software");
      std::string name = "device " + std::to_string(i) + (is_software ? " (software)" : "");
      (is_software ? software_ : hardware_).emplace_back(devices[i], std::move(name));
    }
    if (hardware_.empty() && !software_.empty()) {
      attempts_.push_back("device: no GPU device, only Mesa's software device");
    }
  }

  const Devices& hardware() const { return hardware_; }
  const Devices& software() const { return software_; }

  std::unique_ptr<EglContext> TryDevices(const Devices& devices) {
    for (const auto& [device, name] : devices) {
      std::string why;
      EGLDisplay display = get_platform_display_(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
      if (auto context = TryContext(display, name, &why)) return context;
      attempts_.push_back(name + ": " + why);
    }
    return nullptr;
  }

  std::unique_ptr<EglContext> TrySurfaceless() {
    if (!HasExtension(client_, "EGL_MESA_platform_surfaceless")) {
      attempts_.push_back("surfaceless: client extension EGL_MESA_platform_surfaceless missing");
      return nullptr;
    }
    std::string why;
    EGLDisplay display =
        get_platform_display_(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (auto context = TryContext(display, "surfaceless", &why)) return context;
    attempts_.push_back("surfaceless: " + why);
    return nullptr;
  }

  [[noreturn]] void Fail(const std::string& request) const {
    std::string message =
        "RgbdRenderer: no EGL platform gave an OpenGL 3.3 core context (requested '" + request +
        "'); tried:";
    for (const std::string& attempt : attempts_) message += "\n  " + attempt;
    if (attempts_.empty()) message += " nothing (no candidate platform)";
    throw std::runtime_error(message);
  }

 private:
  const char* client_;
  PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display_ = nullptr;
  Devices hardware_, software_;
  std::vector<std::string> attempts_;  // "what: why"
};

}  // namespace

std::unique_ptr<EglContext> EglContext::Open(const RendererOptions& options) {
  const std::string request = ChoosePlatformRequest(options);
  PlatformSearch search;
  std::unique_ptr<EglContext> context;
  if (request == "device" || request == "auto") {
    search.EnumerateDevices();
    context = search.TryDevices(search.hardware());
    if (!context && request == "device") context = search.TryDevices(search.software());
  }
  if (!context && (request == "surfaceless" || request == "auto")) {
    context = search.TrySurfaceless();
  }
  // Last resort for "auto": Mesa's software device, should surfaceless be broken.
  if (!context && request == "auto") context = search.TryDevices(search.software());
  if (!context) search.Fail(request);
  return context;
}

EglContext::EglContext(EGLDisplay display, EGLContext context, std::string platform)
    : display_(display), context_(context), platform_(std::move(platform)) {
  DisplayUsers::Acquire(display_);
}

EglContext::~EglContext() {
  if (eglGetCurrentContext() == context_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display_, context_);
  DisplayUsers::Release(display_);
}

void EglContext::MakeCurrent() const {
  if (eglGetCurrentContext() == context_) return;
  // The bound API is per thread and defaults to OpenGL ES.
  eglBindAPI(EGL_OPENGL_API);
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    throw std::runtime_error("RgbdRenderer: " + EglFailure("eglMakeCurrent"));
  }
}

}  // namespace meshgrasp::sim
