#pragma once
// FPFH correspondences between a model and a scene by cosine similarity of their descriptors.

#include <Eigen/Core>
#include <vector>

#include "perception/registration/fpfh_features.h"

namespace meshgrasp {

/// The descriptors as the columns of a 33 x n matrix, each scaled to unit length (a zero
/// descriptor stays zero), so that the cosine similarities of all pairs are one matrix product.
Eigen::MatrixXf NormalisedFeatures(const std::vector<FpfhDescriptor>& features);

/// A correspondence: a model point and a scene point (indices into the caller's lists).
struct FeaturePair {
  int model = -1;
  int scene = -1;
};

/// For each scene descriptor, in order, its most similar model descriptor
/// when their cosine similarity exceeds `sim` (Algorithm 2's sim). Computed a block of scene
/// points at a time, so that each block's similarities (a column per scene point) stay in cache
/// while their maxima are read.
std::vector<FeaturePair> MatchFeatures(const std::vector<FpfhDescriptor>& model_features,
                                       const std::vector<FpfhDescriptor>& scene_features,
                                       double sim);

}  // namespace meshgrasp
