#pragma once
// The paper's Algorithm 2 as written: RANSAC over random subsets of model and scene points paired
// by FPFH similarity, then classic ICP. Where the paper is silent (the subsets' size, an's
// default, which iteration's transform ICP refines), the choice is named below.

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
  /// the subset, at least 3 (the project's choice: the paper gives no value).
  int an = 0;
  /// |mrs| = |pcrs|, the random subsets each iteration draws (>= 3; the paper gives no size).
  int subset_size = 100;
  /// After ICP, a fitness below this (in [0, 1]) means the model does not explain the segment:
  /// kNeedsNewViewpoint, with the estimate kept. Not in Algorithm 2 (the project's gate, shared
  /// with the other forms); 0 turns it off, as the paper's pipeline does (PaperPipelineOptions).
  double min_fitness = 0.3;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// Each iteration draws random subsets mrs (model) and pcrs (the scene's registration points) of
/// `subset_size` distinct points each, takes every pair of a model and a scene point whose
/// cosine similarity exceeds `sim` (similar-pairs), fits all pairs by least squares (Umeyama:
/// Estimate-TransformMatrix), and counts the also-inliers: the points of mrs in no pair within
/// `mad` of a point of pcrs under the fit. It stops after `mi` iterations or at one with more
/// than `an` also-inliers. Classic ICP then refines, on the whole scene cloud
/// (RefineHypothesis), the iteration with the most also-inliers (the paper returns its loop's
/// last (R, t); the best one is the project's reading). No iteration with a fit leaves R = I,
/// t = 0: the paper's identity case, kNeedsNewViewpoint. Draws come from `seed`: the same seed,
/// the same result.
/// `ransac_iterations` counts the iterations run; `correspondences` is 0 (pairs are drawn anew
/// each iteration); `score` is left 0.
RegistrationResult RegisterPaperRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                       const PaperRansacOptions& options, const IcpOptions& icp,
                                       std::uint64_t seed);

}  // namespace meshgrasp
