// RgbdRenderer on headless EGL + OpenGL 3.3 core: one pass into five render targets, read back
// with glReadPixels. The EGL context (egl_context.h) and the GL helpers (gl_program.h) are its
// own internal headers; no EGL or GL type reaches rgbd_renderer.h.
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

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "perception/core/error.h"
#include "sim/render/egl_context_internal.h"
#include "sim/render/gl_program_internal.h"
#include "sim/render/rgbd_renderer.h"

namespace meshgrasp::sim {
namespace {

// Render-target locations, shared by the fragment shader, the FBO and the readback.
constexpr GLuint kColorTarget = 0;     // RGBA8, shaded colour
constexpr GLuint kDepthTarget = 1;     // R32F, z along the optical axis (m)
constexpr GLuint kInstanceTarget = 2;  // R16UI, RenderInstance::instance_id
constexpr GLuint kRegionTarget = 3;    // R16UI, triangle region label
constexpr GLuint kCosineTarget = 4;    // R32F, |cos incidence|

// The render targets' formats, in attachment order.
std::vector<GLenum> TargetFormats() {
  std::vector<GLenum> formats(5);
  formats[kColorTarget] = GL_RGBA8;
  formats[kDepthTarget] = GL_R32F;
  formats[kInstanceTarget] = GL_R16UI;
  formats[kRegionTarget] = GL_R16UI;
  formats[kCosineTarget] = GL_R32F;
  return formats;
}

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
uniform vec3 scale_O;      // per-axis scale of the mesh in its own frame, > 0
uniform vec3 light_direction_C[4];  // unit, the direction light travels; [0] the main light
uniform vec3 light_color[4];        // colour x intensity
uniform int light_count;
uniform float ambient;
flat out vec3 n_C;
flat out vec3 shade;
flat out uint region;
out vec3 surface_O;
void main() {
  vec3 p_S = p_O * scale_O;
  vec3 p_C = (X_CO * vec4(p_S, 1.0)).xyz;
  // A diagonal scale's inverse transpose divides the normal; the rotation needs nothing. An
  // unscaled mesh keeps its normals bit for bit.
  vec3 n_S = n_O / scale_O;
  bool scaled = any(notEqual(scale_O, vec3(1.0)));
  n_C = mat3(X_CO) * (scaled && dot(n_S, n_S) > 0.0 ? normalize(n_S) : n_O);
  // Two-sided lighting: open meshes (a plane) may show their back; light the side we see.
  vec3 n_seen = dot(n_C, p_C) > 0.0 ? -n_C : n_C;
  shade = ambient + light_color[0] * max(0.0, dot(n_seen, -light_direction_C[0]));
  for (int i = 1; i < light_count; ++i) {
    shade += light_color[i] * max(0.0, dot(n_seen, -light_direction_C[i]));
  }
  region = label;
  surface_O = p_S;
  gl_Position = clip_from_O * vec4(p_S, 1.0);
}
)glsl";

// The patterns of SurfacePattern::Kind (0 plain, 1 checker, 2 stripes, 3 speckle, 4 band).
constexpr const char* kFragmentShader = R"glsl(
#version 330 core
flat in vec3 n_C;
flat in vec3 shade;
flat in uint region;
in vec3 surface_O;
uniform vec4 window_to_ray;  // (1/fx, 1/fy, -(cx + 0.5)/fx, -(cy + 0.5)/fy)
uniform uint instance_id;
uniform vec3 albedo;
uniform vec3 albedo2;
uniform int pattern;
uniform float pattern_scale;
uniform vec3 pattern_axis;
uniform vec2 pattern_band;
layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_instance;
layout(location = 3) out uint out_region;
layout(location = 4) out float out_cosine;
float Hash(vec3 cell) { return fract(sin(dot(cell, vec3(12.9898, 78.233, 37.719))) * 43758.5453); }
float ValueNoise(vec3 p) {
  vec3 i = floor(p);
  vec3 f = fract(p);
  f = f * f * (3.0 - 2.0 * f);
  float x00 = mix(Hash(i), Hash(i + vec3(1, 0, 0)), f.x);
  float x10 = mix(Hash(i + vec3(0, 1, 0)), Hash(i + vec3(1, 1, 0)), f.x);
  float x01 = mix(Hash(i + vec3(0, 0, 1)), Hash(i + vec3(1, 0, 1)), f.x);
  float x11 = mix(Hash(i + vec3(0, 1, 1)), Hash(i + vec3(1, 1, 1)), f.x);
  return mix(mix(x00, x10, f.y), mix(x01, x11, f.y), f.z);
}
vec3 Albedo() {
  if (pattern == 0) return albedo;
  vec3 q = surface_O / pattern_scale;
  if (pattern == 1) {
    vec3 c = floor(q);
    return mod(c.x + c.y + c.z, 2.0) < 0.5 ? albedo : albedo2;
  }
  if (pattern == 2) {
    float t = dot(q, pattern_axis) + 0.6 * ValueNoise(q * 0.5);
    return mix(albedo, albedo2, 0.5 + 0.5 * sin(6.2831853 * t));
  }
  if (pattern == 3) return mix(albedo, albedo2, ValueNoise(q));
  float h = dot(surface_O, pattern_axis);
  return h >= pattern_band.x && h <= pattern_band.y ? albedo2 : albedo;
}
void main() {
  // Ray through the pixel centre, (x/z, y/z, 1) in C.
  vec3 ray_C = vec3(gl_FragCoord.xy * window_to_ray.xy + window_to_ray.zw, 1.0);
  out_color = vec4(Albedo() * shade, 1.0);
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
  bool live = false;  // uploaded and not removed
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
  explicit EglRgbdRenderer(const RendererOptions& options)
      : context_(EglContext::Open(options)), targets_(TargetFormats()) {
    renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    version_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    program_ = LinkProgram(kVertexShader, kFragmentShader);
    const auto location = [this](const char* name) { return UniformLocation(program_, name); };
    u_clip_from_O_ = location("clip_from_O");
    u_X_CO_ = location("X_CO");
    u_scale_O_ = location("scale_O");
    u_window_to_ray_ = location("window_to_ray");
    u_albedo_ = location("albedo");
    u_albedo2_ = location("albedo2");
    u_pattern_ = location("pattern");
    u_pattern_scale_ = location("pattern_scale");
    u_pattern_axis_ = location("pattern_axis");
    u_pattern_band_ = location("pattern_band");
    u_instance_id_ = location("instance_id");
    u_light_direction_C_ = location("light_direction_C");
    u_light_color_ = location("light_color");
    u_light_count_ = location("light_count");
    u_ambient_ = location("ambient");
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
      if (mesh.live) DeleteMesh(mesh);
    }
    targets_.Delete();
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

    gpu.live = true;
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
    // Stored before the check, so that the destructor frees it on failure; a removed mesh's slot
    // is reused.
    int id = static_cast<int>(meshes_.size());
    if (free_ids_.empty()) {
      meshes_.push_back(gpu);
    } else {
      id = free_ids_.back();
      free_ids_.pop_back();
      meshes_[id] = gpu;
    }
    CheckGl("uploading a mesh");
    return id;
  }

  void RemoveMesh(int mesh) override {
    if (mesh < 0 || mesh >= static_cast<int>(meshes_.size()) || !meshes_[mesh].live) {
      throw InputError("RgbdRenderer::RemoveMesh", "mesh",
                       "no live mesh with id " + std::to_string(mesh));
    }
    context_->MakeCurrent();
    DeleteMesh(meshes_[mesh]);
    meshes_[mesh] = GpuMesh{};
    free_ids_.push_back(mesh);
    CheckGl("removing a mesh");
  }

  int MeshCount() const override { return static_cast<int>(meshes_.size() - free_ids_.size()); }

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
    targets_.Ensure(width, height);

    glBindFramebuffer(GL_FRAMEBUFFER, targets_.framebuffer());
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
    // The main light and the extra ones: direction in C, colour x intensity.
    const int lights = 1 + std::min<int>(static_cast<int>(scene.extra_lights.size()),
                                         RenderScene::kMaxExtraLights);
    Eigen::Matrix<float, 3, 4> directions_C = Eigen::Matrix<float, 3, 4>::Zero();
    Eigen::Matrix<float, 3, 4> colors = Eigen::Matrix<float, 3, 4>::Zero();
    for (int i = 0; i < lights; ++i) {
      const RenderLight& light = i == 0 ? scene.light : scene.extra_lights[i - 1];
      directions_C.col(i) = (X_CW.linear() * light.direction_W.normalized()).cast<float>();
      colors.col(i) = light.color_rgb * static_cast<float>(light.intensity);
    }
    glUniform3fv(u_light_direction_C_, 4, directions_C.data());
    glUniform3fv(u_light_color_, 4, colors.data());
    glUniform1i(u_light_count_, lights);
    glUniform1f(u_ambient_, static_cast<float>(scene.light.ambient));
    const CameraIntrinsics& k = scene.intrinsics;
    glUniform4f(u_window_to_ray_, static_cast<float>(1.0 / k.fx_px),
                static_cast<float>(1.0 / k.fy_px), static_cast<float>(-(k.cx_px + 0.5) / k.fx_px),
                static_cast<float>(-(k.cy_px + 0.5) / k.fy_px));

    const Eigen::Matrix4d projection =
        ProjectionFromIntrinsics(scene.intrinsics, scene.near_m, scene.far_m);
    for (const RenderInstance& instance : scene.instances) {
      const GpuMesh& mesh = meshes_[instance.mesh];
      if (mesh.index_count == 0) continue;
      MESHGRASP_DEMAND((instance.scale.array() > 0.0f).all());
      // Composed in double so that a camera and object far from the world origin lose no
      // precision before the float cast.
      const Eigen::Matrix4d X_CO = (X_CW * instance.X_WO).matrix();
      const Eigen::Matrix4f X_CO_f = X_CO.cast<float>();
      const Eigen::Matrix4f clip_from_O = (projection * X_CO).cast<float>();
      // Eigen is column-major, as GL expects.
      glUniformMatrix4fv(u_clip_from_O_, 1, GL_FALSE, clip_from_O.data());
      glUniformMatrix4fv(u_X_CO_, 1, GL_FALSE, X_CO_f.data());
      glUniform3fv(u_scale_O_, 1, instance.scale.data());
      glUniform3fv(u_albedo_, 1, instance.color_rgb.data());
      const SurfacePattern& pattern = instance.pattern;
      glUniform3fv(u_albedo2_, 1, pattern.second_rgb.data());
      glUniform1i(u_pattern_, static_cast<GLint>(pattern.kind));
      glUniform1f(u_pattern_scale_, std::max(1e-4f, pattern.scale_m));
      const Eigen::Vector3f axis = pattern.axis.normalized();
      glUniform3fv(u_pattern_axis_, 1, axis.data());
      glUniform2fv(u_pattern_band_, 1, pattern.band_m.data());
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
    RenderTargets::Read(kColorTarget, width, height, GL_RGB, GL_UNSIGNED_BYTE,
                        output->color_rgb.data());
    RenderTargets::Read(kDepthTarget, width, height, GL_RED, GL_FLOAT, output->depth_m.data());
    RenderTargets::Read(kInstanceTarget, width, height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
                        output->instance.data());
    RenderTargets::Read(kRegionTarget, width, height, GL_RED_INTEGER, GL_UNSIGNED_SHORT,
                        output->region.data());
    RenderTargets::Read(kCosineTarget, width, height, GL_RED, GL_FLOAT,
                        output->cos_incidence.data());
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
      if (mesh < 0 || mesh >= static_cast<int>(meshes_.size()) || !meshes_[mesh].live) {
        throw InputError("RenderScene", "instances[" + std::to_string(i) + "].mesh",
                         "unknown mesh id " + std::to_string(mesh) + " (" +
                             std::to_string(MeshCount()) + " meshes live)");
      }
    }
  }

  static void DeleteMesh(const GpuMesh& mesh) {
    glDeleteVertexArrays(1, &mesh.vao);
    glDeleteBuffers(1, &mesh.vertex_buffer);
    glDeleteBuffers(1, &mesh.index_buffer);
  }

  std::unique_ptr<EglContext> context_;
  std::string renderer_;
  std::string version_;
  GLuint program_ = 0;
  GLint u_clip_from_O_ = -1;
  GLint u_X_CO_ = -1;
  GLint u_scale_O_ = -1;
  GLint u_window_to_ray_ = -1;
  GLint u_albedo_ = -1;
  GLint u_albedo2_ = -1;
  GLint u_pattern_ = -1;
  GLint u_pattern_scale_ = -1;
  GLint u_pattern_axis_ = -1;
  GLint u_pattern_band_ = -1;
  GLint u_instance_id_ = -1;
  GLint u_light_direction_C_ = -1;
  GLint u_light_color_ = -1;
  GLint u_light_count_ = -1;
  GLint u_ambient_ = -1;
  std::vector<GpuMesh> meshes_;  // by id; a removed one's slot is not live
  std::vector<int> free_ids_;    // removed ids, reused by AddMesh
  RenderTargets targets_;
};

}  // namespace

std::unique_ptr<RgbdRenderer> RgbdRenderer::Create(const RendererOptions& options) {
  return std::make_unique<EglRgbdRenderer>(options);
}

}  // namespace meshgrasp::sim
