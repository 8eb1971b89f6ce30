// An object annotation (LoadObjectModel) on any bytes, beside a valid mesh "can.ply" (the
// built-in can's). Seeds: scenes/objects/*.json.
#include <cstdint>
#include <filesystem>

#include "perception/core/error.h"
#include "perception/model/object_model.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool mesh_copied = [] {
    std::filesystem::copy_file(std::string(MESHGRASP_SOURCE_DIR) + "/scenes/objects/can.ply",
                               meshgrasp::fuzz::InputDir() + "/can.ply",
                               std::filesystem::copy_options::overwrite_existing);
    return true;
  }();
  (void)mesh_copied;
  const std::string path = meshgrasp::fuzz::WriteInput("object.json", data, size);
  try {
    meshgrasp::LoadObjectModel(path);
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
