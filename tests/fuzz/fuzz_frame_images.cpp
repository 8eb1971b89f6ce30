// Frame images on any bytes (ReadRgbdFrame, ReadLabelPng): the input as the colour image beside
// a valid depth PNG, and as the depth image (PNG and TIFF) beside a valid colour PNG, at the
// real frames' 640 x 480. Seeds: tests/data/real-rgbd/*/{color,depth}.png.
#include <cstdint>
#include <vector>

#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

struct Valid {
  meshgrasp::CameraFile camera;
  std::string color, depth;
};

const Valid& ValidFiles() {
  static const Valid valid = [] {
    Valid v;
    v.camera.intrinsics.fx_px = v.camera.intrinsics.fy_px = 500.0;
    v.camera.intrinsics.cx_px = 319.5;
    v.camera.intrinsics.cy_px = 239.5;
    v.camera.intrinsics.width_px = 640;
    v.camera.intrinsics.height_px = 480;
    v.color = meshgrasp::fuzz::InputDir() + "/valid_color.png";
    v.depth = meshgrasp::fuzz::InputDir() + "/valid_depth.png";
    meshgrasp::WriteColorPng(v.color, 640, 480, std::vector<std::uint8_t>(640 * 480 * 3, 128));
    meshgrasp::WriteDepthPng(v.depth, 640, 480, std::vector<float>(640 * 480, 0.8f), 1.0);
    return v;
  }();
  return valid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Valid& valid = ValidFiles();
  const std::string png = meshgrasp::fuzz::WriteInput("image.png", data, size);
  const std::string tiff = meshgrasp::fuzz::WriteInput("image.tiff", data, size);
  try {
    meshgrasp::ReadRgbdFrame(png, valid.depth, valid.camera);
  } catch (const meshgrasp::InputError&) {
  }
  for (const std::string& depth : {png, tiff}) {
    try {
      meshgrasp::ReadRgbdFrame(valid.color, depth, valid.camera);
    } catch (const meshgrasp::InputError&) {
    }
  }
  try {
    int width = 0, height = 0;
    meshgrasp::ReadLabelPng(png, &width, &height);
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
