#pragma once
// A structured-light / active-stereo depth sensor's faults applied to a clean rendered depth image:
// range limits (out-of-range pixels read 0, the paper's black pixels), axial and lateral noise
// (Nguyen, Izadi, Lovell 2012, "Modeling Kinect sensor noise for improved 3D reconstruction and
// tracking"), dropout at grazing angles and in the projector's shadow along depth edges, and
// quantisation to the sensor's depth unit. Where the spec asks, the axial noise is spatially
// correlated (a window matcher's neighbours share most of their window) and the depth comes from
// a disparity quantised to a sub-pixel step (a structured-light sensor's output). Seeded: the
// same seed gives the same image.

#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"

namespace meshgrasp::sim {

struct DepthSensorSpec {
  double min_range_m = 0.2;     ///< nearer than this reads 0
  double max_range_m = 1.0;     ///< farther than this reads 0
  double depth_unit_m = 0.001;  ///< quantisation step of the sensor's output
  double baseline_m = 0.05;     ///< projector (or second imager) offset along +x of the camera
  /// Dropout at grazing incidence: none below `grazing_start_rad`, certain above
  /// `grazing_full_rad`, linear in between.
  double grazing_start_rad = 1.22;  // 70 deg
  double grazing_full_rad = 1.40;   // 80 deg
  /// Pixels next to a depth jump of at least `edge_jump_m` drop with this probability (the
  /// matcher fails on the mixed window), besides the projector's shadow.
  double edge_jump_m = 0.02;
  double edge_dropout_probability = 0.5;
  double axial_noise_scale = 1.0;    ///< multiplies sigma_z
  double lateral_noise_scale = 1.0;  ///< multiplies sigma_L
  /// The axial noise is a Gaussian random field of this correlation length (the Gaussian
  /// kernel's sigma, px) with sigma_z per pixel; 0: independent per pixel.
  double noise_correlation_px = 0.0;
  /// The sensor measures disparity d = fx baseline / z in steps of this many pixels and reports
  /// z from the step: depth steps grow as z^2. 0: no disparity quantisation.
  double disparity_step_px = 0.0;
  /// Dark surfaces return little of the projector's light: a pixel whose grey level (0..1, the
  /// colour image's) is below `dark_grey` drops with a probability rising linearly to
  /// `dark_dropout_probability` at black, in blobs of noise_correlation_px. 0: off.
  double dark_grey = 0.0;
  double dark_dropout_probability = 0.0;

  /// Throws InputError naming `source` and the field.
  void Validate(const std::string& source = "DepthSensorSpec") const;
};

/// sigma_z(z, theta) = 0.0012 + 0.0019 (z - 0.4)^2 + 0.0001 / sqrt(z) * theta^2 / (pi/2 - theta)^2
/// in metres (Nguyen et al. 2012, Eq. 6 with the angle term); theta is the angle between the
/// surface normal and the ray, in radians.
double AxialNoiseSigma(double z_m, double theta_rad);

/// sigma_L(theta) = 0.8 + 0.035 theta / (pi/2 - theta) in pixels (Nguyen et al. 2012).
double LateralNoiseSigmaPx(double theta_rad);

struct DepthSensorOptions {
  bool noise = true;  ///< false: an ideal sensor (range limits and quantisation only)
  std::uint64_t seed = 0;
  /// Grey level 0..1 per pixel of the colour image, for the dark-surface dropout; nullptr: no
  /// dark-surface dropout.
  const std::vector<float>* grey = nullptr;
};

/// The grey level 0..1 of each pixel of a row-major RGB image (the mean of its channels).
std::vector<float> GreyLevels(const std::vector<std::uint8_t>& rgb);

/// Applies the sensor model. `clean_depth_m` is z along the optical axis (0 = nothing hit) and
/// `cos_incidence` |cos theta| per pixel, both row-major at `intrinsics`. Returns the measured
/// depth in metres, quantised to the depth unit, 0 where there is no reading.
std::vector<float> ApplyDepthSensorModel(const DepthSensorSpec& spec,
                                         const CameraIntrinsics& intrinsics,
                                         const std::vector<float>& clean_depth_m,
                                         const std::vector<float>& cos_incidence,
                                         const DepthSensorOptions& options);

}  // namespace meshgrasp::sim
