#pragma once
// A separable Gaussian blur of one float image plane, shared by the colour camera model (defocus)
// and the depth sensor model (its spatially correlated noise fields).

#include <vector>

namespace meshgrasp::sim {

/// Blurs a width x height row-major plane in place with a normalised Gaussian of `sigma_px`
/// (> 0), truncated at 2.5 sigma, edges clamped.
void GaussianBlurPlane(float sigma_px, int width, int height, std::vector<float>* plane);

}  // namespace meshgrasp::sim
