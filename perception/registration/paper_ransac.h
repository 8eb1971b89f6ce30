#pragma once
// The paper's Algorithm 2 exactly as written: RANSAC over random subsets of model and scene
// points paired by FPFH similarity, then classic ICP on the best iteration's transform.

#include <cstdint>

#include "perception/registration/icp_refinement.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

/// Algorithm 2's parameters, by the paper's symbols.
struct PaperRansacOptions {
  double sim = 0.7;   ///< min cosine similarity of FPFH descriptors for a pair, in [-1, 1)
  double mad = 0.01;  ///< max acceptable distance (m) for an also-inlier
  int mi = 20000;     ///< max iterations, >= 1
  /// Acceptable number of also-inliers: stop once an iteration has more. 0 = automatic: 30% of
  /// the subset (at least 3).
  int an = 0;
  int subset_size = 100;  ///< |mrs| = |pcrs|, the random subsets each iteration draws (>= 3)
  /// After ICP, a fitness below this (in [0, 1]) means the model does not explain the segment:
  /// the result is kNeedsNewViewpoint (the paper's identity case), with the estimate kept.
  double min_fitness = 0.3;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// Each iteration draws random subsets mrs (model) and pcrs (the scene's registration points) of
/// `subset_size` points, pairs each model point with its most similar scene point when the
/// similarity exceeds `sim`, fits all pairs by least squares (Umeyama), and counts the
/// also-inliers among the rest of mrs; it stops after `mi` iterations or at one with more than
/// `an`, keeping the best iteration (not the last), which classic ICP then refines on the whole
/// scene cloud (RefineHypothesis). Draws come from `seed`: the same seed, the same result.
/// `ransac_iterations` counts the iterations run; `correspondences` is 0 (pairs are drawn anew
/// each iteration); `score` is left 0.
RegistrationResult RegisterPaperRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                       const PaperRansacOptions& options, const IcpOptions& icp,
                                       std::uint64_t seed);

}  // namespace meshgrasp
