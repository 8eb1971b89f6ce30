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
  check(dark_grey >= 0.0 && dark_grey <= 1.0, "dark_grey", dark_grey);
  check(dark_dropout_probability >= 0.0 && dark_dropout_probability <= 1.0,
        "dark_dropout_probability", dark_dropout_probability);
  if (disparity_step_px > 0.0 && !(baseline_m > 0.0)) {
    throw InputError(source, "disparity_step_px", "needs a baseline_m above 0");
  }
}

namespace {

// The bilinear blend of four corner values at fractions (a, b) from the first.
double Bilinear(double a, double b, double c00, double c10, double c01, double c11) {
  return (1 - b) * ((1 - a) * c00 + a * c10) + b * ((1 - a) * c01 + a * c11);
}

// A Gaussian random field of unit variance and correlation length `sigma_px`: white noise on a
// grid `step` times coarser than the image, blurred there by sigma / step (a full-resolution blur
// costs more than the render), read bilinearly, and rescaled to unit variance over the image.
std::vector<float> CorrelatedField(double sigma_px, int width, int height, Random* random) {
  const int step = std::max(1, static_cast<int>(sigma_px / 2.0));
  const int cw = width / step + 2, ch = height / step + 2;
  std::vector<float> coarse(static_cast<size_t>(cw) * ch);
  for (float& f : coarse) f = static_cast<float>(random->Normal());
  GaussianBlurPlane(static_cast<float>(sigma_px / step), cw, ch, &coarse);
  std::vector<float> field(static_cast<size_t>(width) * height);
  double sum_sq = 0.0;
  for (int v = 0; v < height; ++v) {
    const double y = static_cast<double>(v) / step;
    const int y0 = static_cast<int>(y);
    const double b = y - y0;
    for (int u = 0; u < width; ++u) {
      const double x = static_cast<double>(u) / step;
      const int x0 = static_cast<int>(x);
      const double a = x - x0;
      const size_t c = static_cast<size_t>(y0) * cw + x0;
      const double value =
          Bilinear(a, b, coarse[c], coarse[c + 1], coarse[c + cw], coarse[c + cw + 1]);
      field[static_cast<size_t>(v) * width + u] = static_cast<float>(value);
      sum_sq += value * value;
    }
  }
  const double scale = 1.0 / std::sqrt(std::max(1e-30, sum_sq / field.size()));
  for (float& f : field) f = static_cast<float>(f * scale);
  return field;
}

}  // namespace

std::vector<float> GreyLevels(const std::vector<std::uint8_t>& rgb) {
  std::vector<float> grey(rgb.size() / 3);
  for (size_t i = 0; i < grey.size(); ++i) {
    grey[i] = (rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / (3.0f * 255.0f);
  }
  return grey;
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
  // 2. Grazing incidence and depth edges. The incidence angle of every pixel lit here is kept
  // for step 3, which reads it for the pixel and for its lateral source (lit here too).
  std::vector<double> incidence(count, 0.0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * width + u;
      if (!valid[i]) continue;
      const double theta = std::acos(std::clamp(static_cast<double>(cos_incidence[i]), 0.0, 1.0));
      incidence[i] = theta;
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
  // 2b. Dark surfaces, in blobs where the noise is correlated (a uniform deviate from a field).
  if (options.grey != nullptr && spec.dark_grey > 0.0 && spec.dark_dropout_probability > 0.0) {
    MESHGRASP_DEMAND(options.grey->size() == count);
    bool any_dark = false;
    for (size_t i = 0; i < count && !any_dark; ++i) {
      any_dark = valid[i] && (*options.grey)[i] < spec.dark_grey;
    }
    std::vector<float> blobs;
    if (any_dark && spec.noise_correlation_px > 0.0) {
      Random blob_random(options.seed ^ 0xda4cb10bULL);
      blobs = CorrelatedField(spec.noise_correlation_px, width, height, &blob_random);
    }
    for (size_t i = 0; i < count; ++i) {
      const double grey = (*options.grey)[i];
      if (!valid[i] || grey >= spec.dark_grey) continue;
      const double p = spec.dark_dropout_probability * (1.0 - grey / spec.dark_grey);
      const double uniform =
          blobs.empty() ? random.Uniform() : 0.5 * std::erfc(-blobs[i] / std::sqrt(2.0));
      if (uniform < p) valid[i] = 0;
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
      *field = CorrelatedField(spec.noise_correlation_px, width, height, &field_random);
    }
  }
  const bool correlated = !axial_field.empty();
  const auto at = [width](int u, int v) { return static_cast<size_t>(v) * width + u; };
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = at(u, v);
      if (!valid[i]) continue;
      const double theta = incidence[i];
      const double sigma_l = spec.lateral_noise_scale * LateralNoiseSigmaPx(theta);
      const double x =
          std::clamp(u + sigma_l * (correlated ? u_field[i] : random.Normal()), 0.0, width - 1.0);
      const double y =
          std::clamp(v + sigma_l * (correlated ? v_field[i] : random.Normal()), 0.0, height - 1.0);
      const size_t j = at(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
      const size_t source = valid[j] ? j : i;
      double z = clean_depth_m[source];
      if (correlated) {
        const int u0 = std::min(static_cast<int>(x), width - 2),
                  v0 = std::min(static_cast<int>(y), height - 2);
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
          z = Bilinear(a, b, clean_depth_m[c[0]], clean_depth_m[c[1]], clean_depth_m[c[2]],
                       clean_depth_m[c[3]]);
        }
      }
      const double theta_source = incidence[source];
      const double deviate = correlated ? axial_field[i] : random.Normal();
      const double noisy = z + spec.axial_noise_scale * AxialNoiseSigma(z, theta_source) * deviate;
      if (noisy > 0.0) measured[i] = quantise(noisy);
    }
  }
  return measured;
}

}  // namespace meshgrasp::sim
