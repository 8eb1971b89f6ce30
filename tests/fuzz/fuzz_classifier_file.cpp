// The classifier's model file (HogSvmClassifier::Load) on any bytes. Seeds: a model `meshgrasp
// train` wrote (tests/fuzz/run_fuzzers.sh trains a small one).
#include <cstdint>

#include "perception/classification/hog_svm_classifier.h"
#include "perception/core/error.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = meshgrasp::fuzz::WriteInput("classifier.yml", data, size);
  try {
    meshgrasp::HogSvmClassifier::Load(path);
  } catch (const meshgrasp::InputError&) {
  }
  return 0;
}
