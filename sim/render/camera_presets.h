#pragma once
// Depth-camera presets with published intrinsics and ranges, overridable from JSON.

#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "sim/render/depth_sensor_model.h"

namespace meshgrasp::sim {

struct CameraPreset {
  std::string name;
  CameraIntrinsics intrinsics;
  DepthSensorSpec sensor;
  std::string source;  ///< where the figures come from
};

/// "realsense-f200" (the paper's camera; the default), "realsense-d435", "kinect-v1".
std::vector<std::string> CameraPresetNames();
inline constexpr const char* kDefaultCameraPreset = "realsense-f200";

/// A preset by name, or a JSON file: {"base": PRESET (optional, default the paper's camera),
/// "fx", "fy", "cx", "cy", "width", "height", "min_range_m", "max_range_m", "depth_unit_m",
/// "baseline_m", "axial_noise_scale", "lateral_noise_scale"}, each field optional and overriding
/// the base. Throws InputError naming the preset or file and the field.
CameraPreset LoadCameraPreset(const std::string& name_or_file);

}  // namespace meshgrasp::sim
