#include "perception/classification/crop_selection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "perception/core/error.h"
#include "perception/core/random.h"

namespace meshgrasp {

void SplitByScene(const std::vector<LabelledCrop>& crops, double test_fraction, std::uint64_t seed,
                  std::vector<LabelledCrop>* train, std::vector<LabelledCrop>* test) {
  if (!(test_fraction > 0.0 && test_fraction < 1.0)) {
    throw InputError("", "--test-fraction",
                     "must be in (0, 1), got " + std::to_string(test_fraction));
  }
  std::set<std::string> scene_set;
  for (const LabelledCrop& crop : crops) scene_set.insert(crop.scene);
  std::vector<std::string> scenes(scene_set.begin(), scene_set.end());
  // A seeded shuffle (Fisher-Yates with the project's generator), then the first part is test.
  Random random(seed);
  for (size_t i = scenes.size(); i > 1; --i)
    std::swap(scenes[i - 1], scenes[random.Index(static_cast<int>(i))]);
  size_t test_count = static_cast<size_t>(std::lround(test_fraction * scenes.size()));
  if (scenes.size() >= 2) test_count = std::clamp<size_t>(test_count, 1, scenes.size() - 1);
  const std::set<std::string> test_scenes(scenes.begin(), scenes.begin() + test_count);
  for (const LabelledCrop& crop : crops) {
    (test_scenes.count(crop.scene) ? test : train)->push_back(crop);
  }
}

std::vector<LabelledCrop> PerObjectCrops(const std::vector<LabelledCrop>& crops, int* unknown) {
  std::vector<LabelledCrop> out;
  std::map<std::tuple<std::string, int, int>, size_t> best;  // (scene, image, object) -> in out
  int without_object = 0;
  for (const LabelledCrop& crop : crops) {
    if (crop.class_id == 0) {
      out.push_back(crop);
      continue;
    }
    if (crop.object_index < 0 || crop.image < 0) {
      ++without_object;
      continue;
    }
    const auto key = std::make_tuple(crop.scene, crop.image, crop.object_index);
    const auto it = best.find(key);
    if (it == best.end()) {
      best.emplace(key, out.size());
      out.push_back(crop);
    } else if (crop.object_share > out[it->second].object_share) {
      out[it->second] = crop;
    }
  }
  if (unknown != nullptr) *unknown = without_object;
  return out;
}

}  // namespace meshgrasp
