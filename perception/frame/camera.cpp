#include "perception/frame/camera.h"

#include <cmath>

#include "perception/core/error.h"

namespace meshgrasp {

void CameraIntrinsics::Validate(const std::string& source) const {
  const auto positive = [&source](double value, const char* field) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw InputError(source, field, "must be positive and finite, got " + std::to_string(value));
    }
  };
  positive(width_px, "width");
  positive(height_px, "height");
  positive(fx_px, "fx");
  positive(fy_px, "fy");
  if (!(std::isfinite(cx_px) && cx_px >= 0.0 && cx_px <= width_px)) {
    throw InputError(source, "cx", "principal point outside the image: " + std::to_string(cx_px));
  }
  if (!(std::isfinite(cy_px) && cy_px >= 0.0 && cy_px <= height_px)) {
    throw InputError(source, "cy", "principal point outside the image: " + std::to_string(cy_px));
  }
}

}  // namespace meshgrasp
