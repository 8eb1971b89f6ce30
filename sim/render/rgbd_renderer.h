#pragma once
// Headless OpenGL renderer of RGB-D frames with ground truth: shaded colour, metric depth, the
// instance shown at each pixel, the grasp region shown at each pixel, and the incidence angle
// (for the depth-sensor model). The GL context (EGL, no X server) is an implementation detail
// behind the factory: Mesa's surfaceless platform (llvmpipe) where there is no GPU, the EGL device
// platform on an NVIDIA machine, chosen at run time.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/model/triangle_mesh.h"

namespace meshgrasp::sim {

struct RendererOptions {
  /// "auto" tries the EGL device platform (GPU) first, then Mesa's surfaceless platform;
  /// "device" or "surfaceless" forces one. Overridden by $MESHGRASP_EGL_PLATFORM when set.
  std::string egl_platform = "auto";
};

/// A procedural surface pattern over the albedo, a function of the point in the object's own
/// frame O (so it moves with the object): a texture without image files.
struct SurfacePattern {
  enum class Kind {
    kPlain,    ///< color_rgb everywhere
    kChecker,  ///< cubes of side scale_m, alternately color_rgb and second_rgb
    kStripes,  ///< bands across `axis` of period scale_m, warped a little (wood grain, cloth)
    kSpeckle,  ///< value noise of cell scale_m between the two colours (laminate, stone, print)
    kBand,     ///< second_rgb between heights band_m[0] and band_m[1] along `axis`: a label
  };
  Kind kind = Kind::kPlain;
  Eigen::Vector3f second_rgb = {0.2f, 0.2f, 0.2f};
  float scale_m = 0.02f;
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();  ///< unit, in O
  Eigen::Vector2f band_m = {0.0f, 0.0f};
};

/// One mesh instance in the scene.
struct RenderInstance {
  int mesh = -1;  ///< id returned by RgbdRenderer::AddMesh
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  /// Per-axis scale of the mesh in its own frame, applied before X_WO, each > 0 (the room's
  /// furniture is one unit box uploaded once).
  Eigen::Vector3f scale = Eigen::Vector3f::Ones();
  Eigen::Vector3f color_rgb = {0.7f, 0.7f, 0.7f};  ///< albedo, 0..1
  SurfacePattern pattern;                          ///< over the albedo; plain by default
  std::uint16_t instance_id = 0;                   ///< written to the instance mask; 0 = none
};

struct RenderLight {
  Eigen::Vector3d direction_W = Eigen::Vector3d(-0.3, 0.2, -1.0);  ///< towards which light travels
  double intensity = 0.8;                                          ///< diffuse, 0..1+
  double ambient = 0.3;                                            ///< 0..1 (the main light's only)
  Eigen::Vector3f color_rgb = {1.0f, 1.0f, 1.0f};  ///< the light's colour (its temperature)
};

struct RenderScene {
  std::vector<RenderInstance> instances;
  RenderLight light;
  /// Further directional lights (their ambient is unused), at most kMaxExtraLights.
  std::vector<RenderLight> extra_lights;
  static constexpr int kMaxExtraLights = 3;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< camera C in world W (OpenCV axes)
  double near_m = 0.05;
  double far_m = 10.0;
  Eigen::Vector3f background_rgb = {0.0f, 0.0f, 0.0f};
};

/// Row-major, width * height (* 3 for colour), top row first, pixel (u, v) at index v*width + u.
struct RenderOutput {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> color_rgb;
  std::vector<float> depth_m;           ///< z along the optical axis; 0 where nothing was hit
  std::vector<std::uint16_t> instance;  ///< RenderInstance::instance_id; 0 = background/none
  std::vector<std::uint16_t> region;    ///< the triangle's region label (see AddMesh); 0 = none
  std::vector<float>
      cos_incidence;  ///< |cos| of angle between surface normal and the ray; 0 = none
};

class RgbdRenderer {
 public:
  virtual ~RgbdRenderer() = default;

  /// Creates a renderer with its own GL context. Throws std::runtime_error with a clear message
  /// naming what was tried when no EGL platform works.
  static std::unique_ptr<RgbdRenderer> Create(const RendererOptions& options = {});

  /// Uploads a mesh (metres, its own frame); `triangle_labels` gives each triangle's region label
  /// for the region mask (empty = all 0). Returns the mesh id.
  virtual int AddMesh(const TriangleMesh& mesh,
                      const std::vector<std::uint16_t>& triangle_labels) = 0;

  /// Frees mesh `mesh` (an id AddMesh returned): a scene that names it is then refused, and a
  /// later AddMesh may return the id again. A renderer that meets a new mesh per scene (random
  /// primitives) frees the old ones so that its memory stays flat. Throws InputError for an id
  /// that is not a live mesh.
  virtual void RemoveMesh(int mesh) = 0;

  /// Meshes uploaded and not removed.
  virtual int MeshCount() const = 0;

  /// Renders all outputs at the scene's intrinsics. Deterministic: the same scene gives the same
  /// bytes.
  virtual RenderOutput Render(const RenderScene& scene) = 0;

  /// Same as Render, into `output`, reusing its buffers when the size is unchanged: rendering frame
  /// after frame this way avoids allocating (and page-faulting) ~4.6 MB per 640x480 frame. On
  /// llvmpipe also see KeepHeapPages() in tests/sim/render/rgbd_renderer_benchmark.cpp.
  virtual void RenderInto(const RenderScene& scene, RenderOutput* output) {
    *output = Render(scene);
  }

  /// Which EGL platform and GL renderer are in use, e.g. "surfaceless: llvmpipe (LLVM 15.0.6)".
  virtual std::string Description() const = 0;
};

}  // namespace meshgrasp::sim
