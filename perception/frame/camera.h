#pragma once
// Pinhole camera intrinsics and RGB-D frames, as perception reads them from any source: the
// simulator or a real camera's files. Camera frame C follows OpenCV: x right, y down, z forward.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace meshgrasp {

struct CameraIntrinsics {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;

  /// Throws InputError naming `source` (a file or a struct name) and the field for a non-positive
  /// size or focal length, or a principal point outside the image.
  void Validate(const std::string& source = "CameraIntrinsics") const;

  /// Back-projects pixel (u, v) (pixel centres at integer coordinates) at depth z (m) into C.
  Eigen::Vector3d BackProject(double u_px, double v_px, double z_m) const {
    return {(u_px - cx_px) * z_m / fx_px, (v_px - cy_px) * z_m / fy_px, z_m};
  }
  /// Projects a point of C (z > 0) to pixel coordinates.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx_px * p_C.x() / p_C.z() + cx_px, fy_px * p_C.y() / p_C.z() + cy_px};
  }
};

/// Whether a depth value is a reading: finite and positive. 0 is the paper's black point (out of
/// range or uncertain); NaN and infinity, which some cameras' files hold, are no reading either.
inline bool IsValidDepth(float z_m) { return std::isfinite(z_m) && z_m > 0.0f; }

/// Row-major images, all at the same intrinsics (colour registered to depth).
struct RgbdFrame {
  CameraIntrinsics intrinsics;
  std::vector<std::uint8_t> color_rgb;  ///< width * height * 3
  std::vector<float> depth_m;           ///< width * height; 0 = no reading (the paper's black)

  int width() const { return intrinsics.width_px; }
  int height() const { return intrinsics.height_px; }
  float Depth(int u, int v) const { return depth_m[static_cast<size_t>(v) * width() + u]; }
};

}  // namespace meshgrasp
