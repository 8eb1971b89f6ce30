// Camera files on any bytes: camera.json of a frame (ReadCameraFile) and a camera preset file
// (LoadCameraPreset, with its sensor model). Seeds: tests/data/real-rgbd/*/camera.json.
#include <cstdint>

#include "perception/core/error.h"
#include "perception/frame/frame_io.h"
#include "sim/render/camera_presets.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = meshgrasp::fuzz::WriteInput("camera.json", data, size);
  try {
    meshgrasp::ReadCameraFile(path);
  } catch (const meshgrasp::InputError&) {
  }
  try {
    meshgrasp::sim::LoadCameraPreset(path);
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
