#pragma once
// Which crops train the classifier and which evaluate it: a split by scene, so that no scene is
// seen in both, and the paper's per-object test samples (Table 1, first column).

#include <cstdint>
#include <vector>

#include "perception/classification/segment_crop.h"

namespace meshgrasp {

/// Splits crops by scene: a seeded draw puts about `test_fraction` of the scenes (never fewer
/// than one when there are two or more) in the test part; no scene is in both. Throws InputError
/// (field --test-fraction) for a fraction outside (0, 1).
void SplitByScene(const std::vector<LabelledCrop>& crops, double test_fraction, std::uint64_t seed,
                  std::vector<LabelledCrop>* train, std::vector<LabelledCrop>* test);

/// The crops of a per-object evaluation, the paper's test samples: for each object in each
/// image, its crop that holds the largest share of its visible pixels (a segment that split from
/// it, a bottle's cap, is not a sample of its own); and every background crop. Object crops
/// without an object index (a dataset of an older datagen) are left out and counted in
/// `*unknown` (may be null).
std::vector<LabelledCrop> PerObjectCrops(const std::vector<LabelledCrop>& crops, int* unknown);

}  // namespace meshgrasp
