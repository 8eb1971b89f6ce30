#include "sim/render/camera_presets.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "perception/core/error.h"
#include "perception/core/json_file.h"

namespace meshgrasp::sim {
namespace {

CameraIntrinsics Intrinsics(double fx, double fy, double cx, double cy) {
  CameraIntrinsics intrinsics;
  intrinsics.width_px = 640;
  intrinsics.height_px = 480;
  intrinsics.fx_px = fx;
  intrinsics.fy_px = fy;
  intrinsics.cx_px = cx;
  intrinsics.cy_px = cy;
  return intrinsics;
}

std::vector<CameraPreset> BuiltInPresets() {
  std::vector<CameraPreset> presets;
  {
    // Intel RealSense F200 (coded light), the paper's camera: depth field of view 68 x 54 deg
    // at 640 x 480 (fx = 320 / tan 34 deg, fy = 240 / tan 27 deg), indoor range 0.2-1.0 m, depth
    // in 1/32 mm units (librealsense camera specifications).
    CameraPreset f200{"realsense-f200", Intrinsics(474.4, 471.0, 319.5, 239.5), {}, ""};
    f200.sensor.min_range_m = 0.2;
    f200.sensor.max_range_m = 1.0;
    f200.sensor.depth_unit_m = 0.001 / 32.0;
    f200.sensor.baseline_m = 0.05;
    f200.source = "librealsense camera specs: F200 depth FoV 68x54 deg, range 0.2-1.0 m";
    presets.push_back(f200);
  }
  {
    // Intel RealSense D435 (active stereo) at 640 x 480: a typical factory calibration
    // (fx ~ 383 px, 80 x 64 deg), 50 mm stereo baseline, range 0.3-3 m, 1 mm depth unit.
    CameraPreset d435{"realsense-d435", Intrinsics(383.0, 383.0, 319.5, 239.5), {}, ""};
    d435.sensor.min_range_m = 0.3;
    d435.sensor.max_range_m = 3.0;
    d435.sensor.depth_unit_m = 0.001;
    d435.sensor.baseline_m = 0.05;
    // The stereo matcher's window correlates the noise: 6 px brings the 7 x 7 plane-fit residual
    // to the real D435-class frames' (DEVELOPERS.md, depth statistics).
    d435.sensor.noise_correlation_px = 6.0;
    // Dark surfaces return little of the projector's pattern (DEVELOPERS.md: the real frames'
    // holes by grey level).
    d435.sensor.dark_grey = 0.15;
    d435.sensor.dark_dropout_probability = 0.6;
    d435.source = "Intel D400 datasheet: 50 mm baseline, 0.3-3 m; typical 640x480 calibration";
    presets.push_back(d435);
  }
  {
    // Microsoft Kinect v1: fx = fy = 525, principal point at the image centre (the values used
    // by OpenNI/ROS defaults and the TUM RGB-D benchmark), range 0.8-4.0 m, 7.5 cm
    // projector-camera baseline, 1 mm depth unit.
    CameraPreset kinect{"kinect-v1", Intrinsics(525.0, 525.0, 319.5, 239.5), {}, ""};
    kinect.sensor.min_range_m = 0.8;
    kinect.sensor.max_range_m = 4.0;
    kinect.sensor.depth_unit_m = 0.001;
    kinect.sensor.baseline_m = 0.075;
    // Disparity in 1/8 px of the ~580 px IR camera (0.113 px at 525 px) and the correlation
    // window's noise: the real Xtion-class frames' residuals (DEVELOPERS.md, depth statistics).
    kinect.sensor.noise_correlation_px = 6.0;
    kinect.sensor.disparity_step_px = 0.113;
    kinect.sensor.dark_grey = 0.15;
    kinect.sensor.dark_dropout_probability = 0.6;
    kinect.source = "OpenNI/TUM RGB-D defaults fx=fy=525; Kinect range 0.8-4 m, 7.5 cm baseline";
    presets.push_back(kinect);
  }
  return presets;
}

}  // namespace

std::vector<std::string> CameraPresetNames() {
  std::vector<std::string> names;
  for (const CameraPreset& preset : BuiltInPresets()) names.push_back(preset.name);
  return names;
}

CameraPreset LoadCameraPreset(const std::string& name_or_file) {
  const auto by_name = [](const std::string& name, const std::string& file, const char* field) {
    for (const CameraPreset& preset : BuiltInPresets()) {
      if (preset.name == name) return preset;
    }
    std::string known;
    for (const std::string& n : CameraPresetNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(file, field, "unknown camera preset '" + name + "' (known: " + known + ")");
  };
  const bool is_file =
      name_or_file.size() > 5 && name_or_file.compare(name_or_file.size() - 5, 5, ".json") == 0;
  if (!is_file) return by_name(name_or_file, "", "--camera");

  const std::string& file = name_or_file;
  const nlohmann::json json = ReadJsonFile(file);
  const JsonObjectReader reader(file, json);
  CameraPreset preset = by_name(
      reader.Has("base") ? reader.String("base") : std::string(kDefaultCameraPreset), file, "base");
  preset.name = file;
  preset.source = "overrides from " + file + " on " + preset.source;
  const auto number = [&](const char* key, double* value) {
    if (reader.Has(key)) *value = reader.Number(key);
  };
  double width = preset.intrinsics.width_px, height = preset.intrinsics.height_px;
  number("width", &width);
  number("height", &height);
  if (width != std::floor(width) || height != std::floor(height) || width > 8192 || height > 8192) {
    throw InputError(file, "width", "image size must be whole pixels, at most 8192");
  }
  preset.intrinsics.width_px = static_cast<int>(width);
  preset.intrinsics.height_px = static_cast<int>(height);
  number("fx", &preset.intrinsics.fx_px);
  number("fy", &preset.intrinsics.fy_px);
  number("cx", &preset.intrinsics.cx_px);
  number("cy", &preset.intrinsics.cy_px);
  number("min_range_m", &preset.sensor.min_range_m);
  number("max_range_m", &preset.sensor.max_range_m);
  number("depth_unit_m", &preset.sensor.depth_unit_m);
  number("baseline_m", &preset.sensor.baseline_m);
  number("axial_noise_scale", &preset.sensor.axial_noise_scale);
  number("lateral_noise_scale", &preset.sensor.lateral_noise_scale);
  number("noise_correlation_px", &preset.sensor.noise_correlation_px);
  number("disparity_step_px", &preset.sensor.disparity_step_px);
  number("dark_grey", &preset.sensor.dark_grey);
  number("dark_dropout_probability", &preset.sensor.dark_dropout_probability);
  preset.intrinsics.Validate(file);
  preset.sensor.Validate(file);
  return preset;
}

}  // namespace meshgrasp::sim
