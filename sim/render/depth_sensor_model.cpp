#include "sim/render/depth_sensor_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "perception/core/error.h"
#include "perception/core/random.h"
#include "sim/render/image_blur.h"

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
  check(std::isfinite(noise_correlation_px) && noise_correlation_px >= 0.0 &&
            noise_correlation_px <= 64.0,
        "noise_correlation_px", noise_correlation_px);
  check(std::isfinite(disparity_step_px) && disparity_step_px >= 0.0 && disparity_step_px <= 1.0,
        "disparity_step_px", disparity_step_px);
  if (disparity_step_px > 0.0 && !(baseline_m > 0.0)) {
    throw InputError(source, "disparity_step_px", "needs a baseline_m above 0");
  }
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
  // z from a disparity in whole steps of disparity_step_px, then the output unit.
  const double fb = intrinsics.fx_px * spec.baseline_m;
  const auto quantise = [&spec, fb](double z) {
    if (spec.disparity_step_px > 0.0) {
      const double steps = std::max(1.0, std::round(fb / z / spec.disparity_step_px));
      z = fb / (steps * spec.disparity_step_px);
    }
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
  // quantisation. Independent noise draws per pixel. Correlated noise takes three Gaussian random
  // fields (white noise blurred and rescaled to unit variance, from a stream of their own): the
  // axial deviate and a smooth lateral displacement, read bilinearly within a surface (so a plane
  // stays a plane) and from the nearest valid pixel across a depth edge (so edges wobble).
  std::vector<float> axial_field, u_field, v_field;
  if (spec.noise_correlation_px > 0.0) {
    Random field_random(options.seed ^ 0xc0aa37edULL);
    for (std::vector<float>* field : {&axial_field, &u_field, &v_field}) {
      field->resize(count);
      for (float& f : *field) f = static_cast<float>(field_random.Normal());
      const double std_left =
          GaussianBlurPlane(static_cast<float>(spec.noise_correlation_px), width, height, field);
      for (float& f : *field) f = static_cast<float>(f / std_left);
    }
  }
  const bool correlated = !axial_field.empty();
  const auto at = [width](int u, int v) { return static_cast<size_t>(v) * width + u; };
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = at(u, v);
      if (!valid[i]) continue;
      const double theta = std::acos(std::clamp(static_cast<double>(cos_incidence[i]), 0.0, 1.0));
      const double sigma_l = spec.lateral_noise_scale * LateralNoiseSigmaPx(theta);
      const double x = std::clamp(u + sigma_l * (correlated ? u_field[i] : random.Normal()), 0.0,
                                  width - 1.0);
      const double y = std::clamp(v + sigma_l * (correlated ? v_field[i] : random.Normal()), 0.0,
                                  height - 1.0);
      const size_t j = at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
      const size_t source = valid[j] ? j : i;
      double z = clean_depth_m[source];
      if (correlated) {
        const int u0 = std::min(static_cast<int>(x), width - 2), v0 = std::min(static_cast<int>(y), height - 2);
        const size_t c[4] = {at(u0, v0), at(u0 + 1, v0), at(u0, v0 + 1), at(u0 + 1, v0 + 1)};
        float low = clean_depth_m[c[0]], high = low;
        bool all_valid = true;
        for (size_t k : c) {
          all_valid = all_valid && valid[k];
          low = std::min(low, clean_depth_m[k]);
          high = std::max(high, clean_depth_m[k]);
        }
        if (all_valid && high - low < spec.edge_jump_m) {
          const double a = x - u0, b = y - v0;
          z = (1 - b) * ((1 - a) * clean_depth_m[c[0]] + a * clean_depth_m[c[1]]) +
              b * ((1 - a) * clean_depth_m[c[2]] + a * clean_depth_m[c[3]]);
        }
      }
      const double theta_source =
          std::acos(std::clamp(static_cast<double>(cos_incidence[source]), 0.0, 1.0));
      const double deviate = correlated ? axial_field[i] : random.Normal();
      const double noisy = z + spec.axial_noise_scale * AxialNoiseSigma(z, theta_source) * deviate;
      if (noisy > 0.0) measured[i] = quantise(noisy);
    }
  }
  return measured;
}

}  // namespace meshgrasp::sim
