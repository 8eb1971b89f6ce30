// A BOP scene's JSON (BopScene: scene_camera.json and scene_gt.json, then each image it lists) on
// any bytes: the input up to its first NUL byte is scene_camera.json, the rest scene_gt.json.
// The scene has no image files, so each listed image ends in an InputError at the latest.
// Seeds: a dataset `meshgrasp datagen` wrote (tests/fuzz/run_fuzzers.sh makes a small one).
#include <algorithm>
#include <cstdint>
#include <filesystem>

#include "perception/core/error.h"
#include "perception/frame/bop_dataset.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string scene = meshgrasp::fuzz::InputDir() + "/scene";
  std::filesystem::create_directories(scene);
  const std::uint8_t* split = std::find(data, data + size, std::uint8_t{0});
  meshgrasp::fuzz::WriteInput("scene/scene_camera.json", data,
                              static_cast<std::size_t>(split - data));
  const std::uint8_t* rest = split == data + size ? split : split + 1;
  meshgrasp::fuzz::WriteInput("scene/scene_gt.json", rest,
                              static_cast<std::size_t>(data + size - rest));
  try {
    const meshgrasp::BopScene bop(scene, {64, 48});
    for (int image : bop.images()) {
      try {
        bop.ReadImage(image);
      } catch (const meshgrasp::InputError&) {
      }
    }
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
