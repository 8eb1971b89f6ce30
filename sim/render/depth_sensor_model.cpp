#include "sim/render/depth_sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "perception/core/error.h"
#include "perception/core/random.h"

namespace meshgrasp::sim {

void DepthSensorSpec::Validate(const std::string& source) const {
  const auto check = [&source](bool ok, const char* field, double value) {
    if (!ok) throw InputError(source, field, "invalid value " + std::to_string(value));
  };
  check(std::isfinite(min_range_m) && min_range_m >= 0.0, "min_range_m", min_range_m);
  check(std::isfinite(max_range_m) && max_range_m > min_range_m, "max_range_m", max_range_m);
  check(std::isfinite(depth_unit_m) && depth_unit_m > 0.0, "depth_unit_m", depth_unit_m);
  check(std::isfinite(baseline_m) && baseline_m >= 0.0, "baseline_m", baseline_m);
  check(grazing_start_rad > 0.0 && grazing_start_rad <= grazing_full_rad &&
            grazing_full_rad <= M_PI / 2,
        "grazing_start_rad", grazing_start_rad);
  check(edge_jump_m > 0.0, "edge_jump_m", edge_jump_m);
  check(edge_dropout_probability >= 0.0 && edge_dropout_probability <= 1.0,
        "edge_dropout_probability", edge_dropout_probability);
  check(axial_noise_scale >= 0.0, "axial_noise_scale", axial_noise_scale);
  check(lateral_noise_scale >= 0.0, "lateral_noise_scale", lateral_noise_scale);
}

double AxialNoiseSigma(double z_m, double theta_rad) {
  const double theta = std::min(theta_rad, M_PI / 2 - 1e-3);
  const double grazing = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
  return 0.0012 + 0.0019 * (z_m - 0.4) * (z_m - 0.4) + 0.0001 / std::sqrt(z_m) * grazing;
}

double LateralNoiseSigmaPx(double theta_rad) {
  const double theta = std::min(theta_rad, M_PI / 2 - 1e-3);
  return 0.8 + 0.035 * theta / (M_PI / 2 - theta);
}

std::vector<float> ApplyDepthSensorModel(const DepthSensorSpec& spec,
                                         const CameraIntrinsics& intrinsics,
                                         const std::vector<float>& clean_depth_m,
                                         const std::vector<float>& cos_incidence,
                                         const DepthSensorOptions& options) {
  spec.Validate();
  const int width = intrinsics.width_px;
  const int height = intrinsics.height_px;
  const size_t count = static_cast<size_t>(width) * height;
  MESHGRASP_DEMAND(clean_depth_m.size() == count && cos_incidence.size() == count);
  const auto in_range = [&spec](float z) { return z >= spec.min_range_m && z <= spec.max_range_m; };
  const auto quantise = [&spec](double z) {
    return static_cast<float>(std::round(z / spec.depth_unit_m) * spec.depth_unit_m);
  };
  std::vector<float> measured(count, 0.0f);
  if (!options.noise) {
    for (size_t i = 0; i < count; ++i) {
      if (clean_depth_m[i] > 0.0f && in_range(clean_depth_m[i]))
        measured[i] = quantise(clean_depth_m[i]);
    }
    return measured;
  }

  Random random(options.seed);
  // 1. The projector's shadow: the projector sits `baseline` along +x; a surface point is lit
  // only if it is the nearest point along the projector's ray. Seen from the camera, the ray of
  // pixel column u at depth z meets the projector's image at u - fx b / z on the same row, so a
  // per-row z-buffer in projector coordinates finds the occluded pixels.
  std::vector<char> valid(count, 0);
  std::vector<float> projector_z(static_cast<size_t>(width));
  for (int v = 0; v < height; ++v) {
    std::fill(projector_z.begin(), projector_z.end(), std::numeric_limits<float>::infinity());
    const size_t row = static_cast<size_t>(v) * width;
    for (int u = 0; u < width; ++u) {
      const float z = clean_depth_m[row + u];
      if (!IsValidDepth(z)) continue;
      const long up = std::lround(u - intrinsics.fx_px * spec.baseline_m / z);
      if (up >= 0 && up < width) projector_z[up] = std::min(projector_z[up], z);
    }
    for (int u = 0; u < width; ++u) {
      const float z = clean_depth_m[row + u];
      if (!IsValidDepth(z) || !in_range(z)) continue;
      const long up = std::lround(u - intrinsics.fx_px * spec.baseline_m / z);
      // A 1% margin keeps a surface from shadowing itself through rounding of up.
      const bool lit = up < 0 || up >= width || z <= projector_z[up] * 1.01f;
      valid[row + u] = lit ? 1 : 0;
    }
  }
  // 2. Grazing incidence and depth edges.
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (!valid[i]) continue;
      const double theta = std::acos(std::clamp(static_cast<double>(cos_incidence[i]), 0.0, 1.0));
      if (theta >= spec.grazing_full_rad) {
        valid[i] = 0;
        continue;
      }
      if (theta > spec.grazing_start_rad &&
          random.Uniform() <
              (theta - spec.grazing_start_rad) / (spec.grazing_full_rad - spec.grazing_start_rad)) {
        valid[i] = 0;
        continue;
      }
      bool at_edge = false;
      const float z = clean_depth_m[i];
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nu = u + du, nv = v + dv;
        if (nu < 0 || nv < 0 || nu >= width || nv >= height) continue;
        const float zn = clean_depth_m[static_cast<size_t>(nv) * width + nu];
        if (zn <= 0.0f || std::abs(zn - z) >= spec.edge_jump_m) at_edge = true;
      }
      if (at_edge && random.Uniform() < spec.edge_dropout_probability) valid[i] = 0;
    }
  }
  // 3. Lateral noise (the reading comes from a neighbouring ray) and axial noise, then
  // quantisation.
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (!valid[i]) continue;
      const double theta = std::acos(std::clamp(static_cast<double>(cos_incidence[i]), 0.0, 1.0));
      const double sigma_l = spec.lateral_noise_scale * LateralNoiseSigmaPx(theta);
      const int su =
          std::clamp(static_cast<int>(std::lround(u + sigma_l * random.Normal())), 0, width - 1);
      const int sv =
          std::clamp(static_cast<int>(std::lround(v + sigma_l * random.Normal())), 0, height - 1);
      const size_t j = static_cast<size_t>(sv) * width + su;
      const size_t source = valid[j] ? j : i;
      const double z = clean_depth_m[source];
      const double theta_source =
          std::acos(std::clamp(static_cast<double>(cos_incidence[source]), 0.0, 1.0));
      const double noisy =
          z + spec.axial_noise_scale * AxialNoiseSigma(z, theta_source) * random.Normal();
      if (noisy > 0.0) measured[i] = quantise(noisy);
    }
  }
  return measured;
}

}  // namespace meshgrasp::sim
