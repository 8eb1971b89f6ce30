// RgbdRenderer on headless EGL + OpenGL 3.3 core: one pass into five render targets, read back
// with glReadPixels. Everything EGL/GL stays in this file.
//
// Geometry conventions, which the tests check to sub-millimetre accuracy:
//  * The projection maps a point p_C to window coordinates (u + 0.5, v + 0.5) with
//    u = fx x/z + cx, v = fy y/z + cy, so GL's pixel centres (j + 0.5) fall on integer image
//    coordinates. Window row 0 holds image row v = 0: the picture is rendered upside down in GL's
//    bottom-up convention, so glReadPixels already returns the TOP row first and no flip pass or
//    copy is needed.
//  * Depth is the camera-frame z of the surface point at the pixel centre's ray, exact up to float
//    rounding (see the shaders), not a linearised depth buffer; the depth buffer only z-tests.
//  * Normals are per face (flat shading), so region labels and incidence are per triangle too.

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "sim/render/rgbd_renderer.h"

namespace meshgrasp::sim {
namespace {

// ---- EGL helpers -----------------------------------------------------------------------------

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

// An initialised display with a current-able OpenGL core context; owns both.
class EglContext {
 public:
  EglContext(EGLDisplay display, EGLContext context, std::string platform)
      : display_(display), context_(context), platform_(std::move(platform)) {
    DisplayUsers::Acquire(display_);
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;
  ~EglContext() {
    if (eglGetCurrentContext() == context_) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    eglDestroyContext(display_, context_);
    DisplayUsers::Release(display_);
  }

  // Cheap when already current; needed when the caller switches threads or renderers.
  void MakeCurrent() const {
    if (eglGetCurrentContext() == context_) return;
    // The bound API is per thread and defaults to OpenGL ES.
    eglBindAPI(EGL_OPENGL_API);
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
      throw std::runtime_error("RgbdRenderer: " + EglFailure("eglMakeCurrent"));
    }
  }

  const std::string& platform() const { return platform_; }

 private:
  EGLDisplay display_;
  EGLContext context_;
  std::string platform_;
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

std::unique_ptr<EglContext> OpenContext(const RendererOptions& options) {
  const std::string request = ChoosePlatformRequest(options);
  std::vector<std::string> attempts;  // "what: why" for the error message
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client == nullptr) {
    throw std::runtime_error(
        "RgbdRenderer: EGL has no client extensions (EGL 1.5 or EGL_EXT_client_extensions "
        "needed); is libEGL from glvnd installed?");
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!HasExtension(client, "EGL_EXT_platform_base") || get_platform_display == nullptr) {
    throw std::runtime_error("RgbdRenderer: EGL lacks EGL_EXT_platform_base (client extensions: '" +
                             std::string(client) +
                             "'); is an EGL vendor library installed (Mesa's libegl-mesa0, "
                             "NVIDIA's libEGL_nvidia)?");
  }

  // Device platform: hardware devices first. Mesa also enumerates its software rasteriser as a
  // device (EGL_MESA_device_software); "auto" prefers surfaceless to it, since Mesa's surfaceless
  // platform uses a GPU render node when there is one and llvmpipe otherwise; "device" still
  // accepts the software device.
  std::vector<std::pair<EGLDeviceEXT, std::string>> hardware;
  std::vector<std::pair<EGLDeviceEXT, std::string>> software;
  const auto enumerate_devices = [&]() {
    if (!HasExtension(client, "EGL_EXT_platform_device") ||
        !HasExtension(client, "EGL_EXT_device_enumeration")) {
      attempts.push_back(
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
      attempts.push_back("device: " + EglFailure("eglQueryDevicesEXT"));
      return;
    }
    std::vector<EGLDeviceEXT> devices(static_cast<size_t>(std::max(count, 0)));
    if (count > 0 && query_devices(count, devices.data(), &count) != EGL_TRUE) {
      attempts.push_back("device: " + EglFailure("eglQueryDevicesEXT"));
      return;
    }
    if (count == 0) attempts.push_back("device: eglQueryDevicesEXT found no devices");
    for (EGLint i = 0; i < count; ++i) {
      const char* extensions = query_device_string != nullptr
                                   ? query_device_string(devices[i], EGL_EXTENSIONS)
                                   : nullptr;
      const bool is_software = HasExtension(extensions, "EGL_MESA_device_software");
      std::string name = "device " + std::to_string(i) + (is_software ? " (software)" : "");
      (is_software ? software : hardware).emplace_back(devices[i], std::move(name));
    }
  };
  const auto try_devices = [&](const std::vector<std::pair<EGLDeviceEXT, std::string>>& list)
      -> std::unique_ptr<EglContext> {
    for (const auto& [device, name] : list) {
      std::string why;
      EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
      if (auto context = TryContext(display, name, &why)) return context;
      attempts.push_back(name + ": " + why);
    }
    return nullptr;
  };
  const auto try_surfaceless = [&]() -> std::unique_ptr<EglContext> {
    if (!HasExtension(client, "EGL_MESA_platform_surfaceless")) {
      attempts.push_back("surfaceless: client extension EGL_MESA_platform_surfaceless missing");
      return nullptr;
    }
    std::string why;
    EGLDisplay display =
        get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (auto context = TryContext(display, "surfaceless", &why)) return context;
    attempts.push_back("surfaceless: " + why);
    return nullptr;
  };

  std::unique_ptr<EglContext> context;
  if (request == "device" || request == "auto") {
    enumerate_devices();
    if (hardware.empty() && !software.empty()) {
      attempts.push_back("device: no GPU device, only Mesa's software device");
    }
    context = try_devices(hardware);
    if (!context && request == "device") context = try_devices(software);
  }
  if (!context && (request == "surfaceless" || request == "auto")) context = try_surfaceless();
  // Last resort for "auto": Mesa's software device, should surfaceless be broken.
  if (!context && request == "auto") context = try_devices(software);
  if (context) return context;

  std::string message =
      "RgbdRenderer: no EGL platform gave an OpenGL 3.3 core context (requested '" + request +
      "'); tried:";
  for (const std::string& attempt : attempts) message += "\n  " + attempt;
  if (attempts.empty()) message += " nothing (no candidate platform)";
  throw std::runtime_error(message);
}

// ---- GL helpers ------------------------------------------------------------------------------

const char* GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}

// Throws naming `what` when GL recorded errors since the last check (all of them, in order).
void CheckGl(const char* what) {
  std::string errors;
  for (GLenum error = glGetError(); error != GL_NO_ERROR; error = glGetError()) {
    errors += (errors.empty() ? "" : ", ") + std::string(GlErrorName(error));
  }
  if (!errors.empty())
    throw std::runtime_error(std::string("RgbdRenderer: ") + what + ": " + errors);
}

GLuint CompileShader(GLenum type, const char* source, const char* name) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    throw std::runtime_error(std::string("RgbdRenderer: ") + name + " shader does not compile:\n" +
                             log.c_str());
  }
  return shader;
}

GLuint LinkProgram(const char* vertex_source, const char* fragment_source) {
  const GLuint vertex = CompileShader(GL_VERTEX_SHADER, vertex_source, "vertex");
  GLuint fragment = 0;
  try {
    fragment = CompileShader(GL_FRAGMENT_SHADER, fragment_source, "fragment");
  } catch (...) {
    glDeleteShader(vertex);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);  // flagged; freed with the program
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    glDeleteProgram(program);
    throw std::runtime_error(std::string("RgbdRenderer: shader program does not link:\n") +
                             log.c_str());
  }
  return program;
}

// Render-target locations, shared by the fragment shader, the FBO and the readback.
constexpr GLuint kColorTarget = 0;     // RGBA8, shaded colour
constexpr GLuint kDepthTarget = 1;     // R32F, z along the optical axis (m)
constexpr GLuint kInstanceTarget = 2;  // R16UI, RenderInstance::instance_id
constexpr GLuint kRegionTarget = 3;    // R16UI, triangle region label
constexpr GLuint kCosineTarget = 4;    // R32F, |cos incidence|
constexpr int kTargetCount = 5;

// On llvmpipe both vertex processing (on the calling thread) and rasterisation (on its worker
// threads) are CPU time, so the shaders do little:
//  * vertices are shared (indexed drawing) and every varying is flat: the face normal and region
//    label ride on each triangle's provoking vertex (see AddMesh);
//  * the shaded colour is constant over a flat-shaded triangle, so the provoking vertex computes
//    it once. The side of the triangle the camera sees is sign(n_C . p_C), the same for every
//    point p_C of the triangle's plane, the provoking vertex included;
//  * depth needs no varying: gl_FragCoord.w is 1/w_clip at the pixel centre, and the projection
//    makes w_clip = z_C, so 1/gl_FragCoord.w is the exact z of the ray's intersection with the
//    triangle's plane (z_C is affine over the triangle), not a depth-buffer linearisation. The
//    pixel centre gl_FragCoord.xy gives the viewing ray (x/z, y/z, 1) for the incidence angle.
// Culling the back faces of closed meshes (see GpuMesh) saves more than all of that.
constexpr const char* kVertexShader = R"glsl(
#version 330 core
layout(location = 0) in vec3 p_O;
layout(location = 1) in vec3 n_O;   // meaningful on provoking vertices only
layout(location = 2) in uint label; // likewise
uniform mat4 clip_from_O;  // projection * X_CO, composed in double on the CPU
uniform mat4 X_CO;         // object pose in the camera frame (rigid)
uniform vec3 albedo;
uniform vec3 light_direction_C;  // unit, the direction light travels
uniform float ambient;
uniform float intensity;
flat out vec3 n_C;
flat out vec3 color;
flat out uint region;
void main() {
  vec3 p_C = (X_CO * vec4(p_O, 1.0)).xyz;
  n_C = mat3(X_CO) * n_O;  // rotation only: normals need no inverse-transpose
  // Two-sided lighting: open meshes (a plane) may show their back; light the side we see.
  vec3 n_seen = dot(n_C, p_C) > 0.0 ? -n_C : n_C;
  color = albedo * (ambient + intensity * max(0.0, dot(n_seen, -light_direction_C)));
  region = label;
  gl_Position = clip_from_O * vec4(p_O, 1.0);
}
)glsl";

constexpr const char* kFragmentShader = R"glsl(
#version 330 core
flat in vec3 n_C;
flat in vec3 color;
flat in uint region;
uniform vec4 window_to_ray;  // (1/fx, 1/fy, -(cx + 0.5)/fx, -(cy + 0.5)/fy)
uniform uint instance_id;
layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_instance;
layout(location = 3) out uint out_region;
layout(location = 4) out float out_cosine;
void main() {
  // Ray through the pixel centre, (x/z, y/z, 1) in C.
  vec3 ray_C = vec3(gl_FragCoord.xy * window_to_ray.xy + window_to_ray.zw, 1.0);
  out_color = vec4(color, 1.0);
  out_depth = 1.0 / gl_FragCoord.w;
  out_instance = instance_id;
  out_region = region;
  out_cosine = min(1.0, abs(dot(n_C, ray_C)) * inversesqrt(dot(ray_C, ray_C)));
}
)glsl";

struct Vertex {
  float p_O[3];
  float n_O[3];         // of the triangle this vertex is provoking for, else 0
  std::uint16_t label;  // likewise
  std::uint16_t padding;
};
static_assert(sizeof(Vertex) == 28, "tightly packed vertex");

struct GpuMesh {
  GLuint vao = 0;
  GLuint vertex_buffer = 0;
  GLuint index_buffer = 0;  // 3 GLuint per triangle, provoking (last) vertex last
  GLsizei index_count = 0;
  // Seen from outside, the first surface a ray meets on a closed, consistently oriented mesh faces
  // the camera, so its back faces can be culled without changing a pixel. GL_BACK for an outward
  // mesh, GL_FRONT for an inward one, 0 (no culling) for an open one (a plane seen from behind).
  GLenum cull_face = 0;
};

// Clip-space from camera frame C for pinhole intrinsics; see the file comment for the window
// mapping (u + 0.5, v + 0.5) and why rows come out top-first.
Eigen::Matrix4d ProjectionFromIntrinsics(const CameraIntrinsics& k, double near_m, double far_m) {
  const double w = k.width_px;
  const double h = k.height_px;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 2.0 * k.fx_px / w;
  projection(0, 2) = 2.0 * (k.cx_px + 0.5) / w - 1.0;
  projection(1, 1) = 2.0 * k.fy_px / h;
  projection(1, 2) = 2.0 * (k.cy_px + 0.5) / h - 1.0;
  projection(2, 2) = (far_m + near_m) / (far_m - near_m);
  projection(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  projection(3, 2) = 1.0;
  return projection;
}

class EglRgbdRenderer final : public RgbdRenderer {
 public:
  explicit EglRgbdRenderer(const RendererOptions& options) : context_(OpenContext(options)) {
    renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    version_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    program_ = LinkProgram(kVertexShader, kFragmentShader);
    const auto location = [this](const char* name) {
      const GLint found = glGetUniformLocation(program_, name);
      if (found < 0) {
        throw std::runtime_error(std::string("RgbdRenderer: shader has no uniform ") + name);
      }
      return found;
    };
    u_clip_from_O_ = location("clip_from_O");
    u_X_CO_ = location("X_CO");
    u_window_to_ray_ = location("window_to_ray");
    u_albedo_ = location("albedo");
    u_instance_id_ = location("instance_id");
    u_light_direction_C_ = location("light_direction_C");
    u_ambient_ = location("ambient");
    u_intensity_ = location("intensity");
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    // Culling is per mesh (GpuMesh::cull_face). The OpenCV camera is a rotation of GL's, so faces
    // counter-clockwise from outside would be counter-clockwise on screen, but rendering image row
    // v = 0 at window row 0 mirrors the window vertically: they arrive clockwise.
    glFrontFace(GL_CW);
    glDisable(GL_CULL_FACE);
    glProvokingVertex(GL_LAST_VERTEX_CONVENTION);  // the default; AddMesh relies on it
    glDisable(GL_DITHER);  // dithering would make the unorm colour depend on the pixel position
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    CheckGl("initialising GL state");
  }

  ~EglRgbdRenderer() override {
    try {
      context_->MakeCurrent();
    } catch (...) {
      return;  // destroying the context frees its objects anyway
    }
    for (const GpuMesh& mesh : meshes_) {
      DeleteMesh(mesh);
    }
    DeleteFramebuffer();
    glDeleteProgram(program_);
  }

  int AddMesh(const TriangleMesh& mesh,
              const std::vector<std::uint16_t>& triangle_labels) override {
    const char* source = "RgbdRenderer::AddMesh";
    const size_t triangle_count = mesh.triangles.size();
    if (!triangle_labels.empty() && triangle_labels.size() != triangle_count) {
      throw InputError(source, "triangle_labels",
                       std::to_string(triangle_labels.size()) + " labels for " +
                           std::to_string(triangle_count) + " triangles");
    }
    const int vertex_total = static_cast<int>(mesh.vertices_O.size());
    for (const Eigen::Vector3d& v : mesh.vertices_O) {
      if (!v.allFinite()) throw InputError(source, "mesh.vertices_O", "non-finite vertex");
    }
    // Flat varyings come from a triangle's provoking vertex (the last one, GL's default), so each
    // triangle needs a vertex of its own carrying its normal and label. Greedily give it one of
    // its corners not yet taken, else a copy of a corner: about one vertex per triangle, a third
    // of what un-indexed triangles would cost, and shared corners are shaded once.
    std::vector<Vertex> vertices(mesh.vertices_O.size());
    for (size_t i = 0; i < mesh.vertices_O.size(); ++i) {
      const Eigen::Vector3f p_O = mesh.vertices_O[i].cast<float>();
      vertices[i] = {{p_O.x(), p_O.y(), p_O.z()}, {0.0f, 0.0f, 0.0f}, 0, 0};
    }
    std::vector<bool> taken(mesh.vertices_O.size(), false);
    std::vector<GLuint> indices;
    indices.reserve(3 * triangle_count);
    for (size_t t = 0; t < triangle_count; ++t) {
      const Eigen::Vector3i& triangle = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        if (triangle[k] < 0 || triangle[k] >= vertex_total) {
          throw InputError(source, "mesh.triangles",
                           "triangle " + std::to_string(t) + " uses vertex " +
                               std::to_string(triangle[k]) + " of " + std::to_string(vertex_total));
        }
      }
      int corner = 0;
      while (corner < 3 && taken[triangle[corner]]) ++corner;
      GLuint provoking = 0;
      if (corner < 3) {
        provoking = static_cast<GLuint>(triangle[corner]);
        taken[provoking] = true;
      } else {
        corner = 0;
        provoking = static_cast<GLuint>(vertices.size());
        vertices.push_back(vertices[triangle[0]]);
      }
      const Eigen::Vector3f n_O = TriangleNormal(mesh, static_cast<int>(t)).cast<float>();
      Vertex& vertex = vertices[provoking];
      vertex.n_O[0] = n_O.x();
      vertex.n_O[1] = n_O.y();
      vertex.n_O[2] = n_O.z();
      vertex.label = triangle_labels.empty() ? 0 : triangle_labels[t];
      // A cyclic rotation keeps the winding and puts the provoking corner last.
      indices.push_back(static_cast<GLuint>(triangle[(corner + 1) % 3]));
      indices.push_back(static_cast<GLuint>(triangle[(corner + 2) % 3]));
      indices.push_back(provoking);
    }

    GpuMesh gpu;
    gpu.index_count = static_cast<GLsizei>(indices.size());
    if (CheckWatertight(mesh).watertight) {
      const double volume = ComputeSignedVolume(mesh);
      gpu.cull_face = volume > 0.0 ? GL_BACK : volume < 0.0 ? GL_FRONT : 0;
    }

    context_->MakeCurrent();
    glGenVertexArrays(1, &gpu.vao);
    glGenBuffers(1, &gpu.vertex_buffer);
    glGenBuffers(1, &gpu.index_buffer);
    glBindVertexArray(gpu.vao);
    glBindBuffer(GL_ARRAY_BUFFER, gpu.vertex_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                 vertices.data(), GL_STATIC_DRAW);
    const auto offset = [](size_t bytes) { return reinterpret_cast<const void*>(bytes); };
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), offset(offsetof(Vertex, p_O)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), offset(offsetof(Vertex, n_O)));
    glEnableVertexAttribArray(2);
    glVertexAttribIPointer(2, 1, GL_UNSIGNED_SHORT, sizeof(Vertex),
                           offset(offsetof(Vertex, label)));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.index_buffer);  // recorded in the VAO
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(GLuint)),
                 indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    meshes_.push_back(gpu);  // before the check, so the destructor frees it on failure
    CheckGl("uploading a mesh");
    return static_cast<int>(meshes_.size()) - 1;
  }

  RenderOutput Render(const RenderScene& scene) override {
    RenderOutput output;
    RenderInto(scene, &output);
    return output;
  }

  void RenderInto(const RenderScene& scene, RenderOutput* output) override {
    MESHGRASP_DEMAND(output != nullptr);
    ValidateScene(scene);
    context_->MakeCurrent();
    const int width = scene.intrinsics.width_px;
    const int height = scene.intrinsics.height_px;
    EnsureFramebuffer(width, height);

    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width, height);
    const GLfloat background[4] = {scene.background_rgb.x(), scene.background_rgb.y(),
                                   scene.background_rgb.z(), 1.0f};
    const GLfloat zero_float[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const GLuint zero_uint[4] = {0, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    glClearBufferfv(GL_COLOR, kColorTarget, background);
    glClearBufferfv(GL_COLOR, kDepthTarget, zero_float);
    glClearBufferuiv(GL_COLOR, kInstanceTarget, zero_uint);
    glClearBufferuiv(GL_COLOR, kRegionTarget, zero_uint);
    glClearBufferfv(GL_COLOR, kCosineTarget, zero_float);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);

    glUseProgram(program_);
    const Eigen::Isometry3d X_CW = scene.X_WC.inverse();
    const Eigen::Vector3f light_direction_C =
        (X_CW.linear() * scene.light.direction_W.normalized()).cast<float>();
    glUniform3fv(u_light_direction_C_, 1, light_direction_C.data());
    glUniform1f(u_ambient_, static_cast<float>(scene.light.ambient));
    glUniform1f(u_intensity_, static_cast<float>(scene.light.intensity));
    const CameraIntrinsics& k = scene.intrinsics;
    glUniform4f(u_window_to_ray_, static_cast<float>(1.0 / k.fx_px),
                static_cast<float>(1.0 / k.fy_px), static_cast<float>(-(k.cx_px + 0.5) / k.fx_px),
                static_cast<float>(-(k.cy_px + 0.5) / k.fy_px));

    const Eigen::Matrix4d projection =
        ProjectionFromIntrinsics(scene.intrinsics, scene.near_m, scene.far_m);
    for (const RenderInstance& instance : scene.instances) {
      const GpuMesh& mesh = meshes_[instance.mesh];
      if (mesh.index_count == 0) continue;
      // Composed in double so that a camera and object far from the world origin lose no
      // precision before the float cast.
      const Eigen::Matrix4d X_CO = (X_CW * instance.X_WO).matrix();
      const Eigen::Matrix4f X_CO_f = X_CO.cast<float>();
      const Eigen::Matrix4f clip_from_O = (projection * X_CO).cast<float>();
      // Eigen is column-major, as GL expects.
      glUniformMatrix4fv(u_clip_from_O_, 1, GL_FALSE, clip_from_O.data());
      glUniformMatrix4fv(u_X_CO_, 1, GL_FALSE, X_CO_f.data());
      glUniform3fv(u_albedo_, 1, instance.color_rgb.data());
      glUniform1ui(u_instance_id_, instance.instance_id);
      if (mesh.cull_face != 0) {
        glEnable(GL_CULL_FACE);
        glCullFace(mesh.cull_face);
      } else {
        glDisable(GL_CULL_FACE);
      }
      glBindVertexArray(mesh.vao);
      glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
    CheckGl("drawing the scene");

    // resize() keeps the buffers (and their contents, all overwritten below) when the size is
    // unchanged, so a reused output costs no allocation.
    output->width_px = width;
    output->height_px = height;
    const size_t pixels = static_cast<size_t>(width) * height;
    output->color_rgb.resize(3 * pixels);
    output->depth_m.resize(pixels);
    output->instance.resize(pixels);
    output->region.resize(pixels);
    output->cos_incidence.resize(pixels);
    ReadTarget(kColorTarget, width, height, GL_RGB, GL_UNSIGNED_BYTE, output->color_rgb.data());
    ReadTarget(kDepthTarget, width, height, GL_RED, GL_FLOAT, output->depth_m.data());
    ReadTarget(kInstanceTarget, width, height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               output->instance.data());
    ReadTarget(kRegionTarget, width, height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
               output->region.data());
    ReadTarget(kCosineTarget, width, height, GL_RED, GL_FLOAT, output->cos_incidence.data());
    CheckGl("reading back the render targets");
  }

  std::string Description() const override {
    return context_->platform() + ": " + renderer_ + ", OpenGL " + version_;
  }

 private:
  void ValidateScene(const RenderScene& scene) const {
    scene.intrinsics.Validate("RenderScene.intrinsics");
    if (!(std::isfinite(scene.near_m) && std::isfinite(scene.far_m) && scene.near_m > 0.0 &&
          scene.far_m > scene.near_m)) {
      throw InputError("RenderScene", "near_m/far_m",
                       "need 0 < near < far, got near " + std::to_string(scene.near_m) + ", far " +
                           std::to_string(scene.far_m));
    }
    if (!(scene.light.direction_W.allFinite() && scene.light.direction_W.norm() > 0.0)) {
      throw InputError("RenderScene", "light.direction_W", "must be a finite non-zero vector");
    }
    for (size_t i = 0; i < scene.instances.size(); ++i) {
      const int mesh = scene.instances[i].mesh;
      if (mesh < 0 || mesh >= static_cast<int>(meshes_.size())) {
        throw InputError("RenderScene", "instances[" + std::to_string(i) + "].mesh",
                         "unknown mesh id " + std::to_string(mesh) + " (" +
                             std::to_string(meshes_.size()) + " meshes added)");
      }
    }
  }

  void ReadTarget(GLuint target, int width, int height, GLenum format, GLenum type, void* data) {
    glReadBuffer(GL_COLOR_ATTACHMENT0 + target);
    glReadPixels(0, 0, width, height, format, type, data);
  }

  // The FBO and its renderbuffers live as long as the image size stays the same.
  void EnsureFramebuffer(int width, int height) {
    if (fbo_ != 0 && width == fbo_width_ && height == fbo_height_) return;
    DeleteFramebuffer();
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    GLenum formats[kTargetCount];
    formats[kColorTarget] = GL_RGBA8;
    formats[kDepthTarget] = GL_R32F;
    formats[kInstanceTarget] = GL_R16UI;
    formats[kRegionTarget] = GL_R16UI;
    formats[kCosineTarget] = GL_R32F;
    glGenRenderbuffers(kTargetCount, color_renderbuffers_);
    GLenum draw_buffers[kTargetCount];
    for (int i = 0; i < kTargetCount; ++i) {
      glBindRenderbuffer(GL_RENDERBUFFER, color_renderbuffers_[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER,
                                color_renderbuffers_[i]);
      draw_buffers[i] = GL_COLOR_ATTACHMENT0 + i;
    }
    glGenRenderbuffers(1, &depth_renderbuffer_);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_renderbuffer_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                              depth_renderbuffer_);
    glDrawBuffers(kTargetCount, draw_buffers);  // per-FBO state: set once here
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    fbo_width_ = width;
    fbo_height_ = height;
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      char code[16];
      std::snprintf(code, sizeof(code), "0x%04X", status);
      DeleteFramebuffer();
      throw std::runtime_error("RgbdRenderer: framebuffer " + std::to_string(width) + "x" +
                               std::to_string(height) + " is incomplete (status " + code + ")");
    }
    CheckGl("creating the framebuffer");
  }

  static void DeleteMesh(const GpuMesh& mesh) {
    glDeleteVertexArrays(1, &mesh.vao);
    glDeleteBuffers(1, &mesh.vertex_buffer);
    glDeleteBuffers(1, &mesh.index_buffer);
  }

  void DeleteFramebuffer() {
    if (fbo_ == 0) return;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(kTargetCount, color_renderbuffers_);
    glDeleteRenderbuffers(1, &depth_renderbuffer_);
    fbo_ = 0;
    fbo_width_ = 0;
    fbo_height_ = 0;
  }

  std::unique_ptr<EglContext> context_;
  std::string renderer_;
  std::string version_;
  GLuint program_ = 0;
  GLint u_clip_from_O_ = -1;
  GLint u_X_CO_ = -1;
  GLint u_window_to_ray_ = -1;
  GLint u_albedo_ = -1;
  GLint u_instance_id_ = -1;
  GLint u_light_direction_C_ = -1;
  GLint u_ambient_ = -1;
  GLint u_intensity_ = -1;
  std::vector<GpuMesh> meshes_;
  GLuint fbo_ = 0;
  GLuint color_renderbuffers_[kTargetCount] = {};
  GLuint depth_renderbuffer_ = 0;
  int fbo_width_ = 0;
  int fbo_height_ = 0;
};

}  // namespace

std::unique_ptr<RgbdRenderer> RgbdRenderer::Create(const RendererOptions& options) {
  return std::make_unique<EglRgbdRenderer>(options);
}

}  // namespace meshgrasp::sim
