#pragma once
// The fast form's start generator: the poses ICP refines and the refined poses compete from. The
// sampled hypotheses, the baselines' centroid start and deeper centroid starts, and the winner's
// turns about the model's centroid.

#include <Eigen/Geometry>
#include <vector>

#include "perception/registration/fast_judge.h"
#include "perception/registration/fast_problem.h"
#include "perception/registration/fast_sampler.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/ransac_hypothesis.h"

namespace meshgrasp {

/// A pose to refine, and by which ICP (classic point-to-point or point-to-plane).
struct Start {
  Hypothesis hypothesis;
  bool point_to_plane = false;
};

struct StartSet {
  /// The sampled hypotheses by classic ICP, then (point_to_plane_too) by point-to-plane ICP, then
  /// (centroid_start) the centroid start by point-to-plane ICP.
  std::vector<Start> first;
  /// The centroid start moved away from the camera (centroid_depth_starts): tried only when none
  /// of `first` fits.
  std::vector<Start> deeper;
  /// The also-inliers every start not sampled carries: the best sampled hypothesis's, at least 3.
  /// The centroid start and the turns compete even when the sampler found no transform: on a
  /// cup's smooth body every scene descriptor's best match can fall on a dozen model points, so
  /// no three pairs agree, yet the shape is plain to ICP. Their fits are judged by min_fitness
  /// like any other.
  int support = 3;
};

/// The starts of a round from its sampled hypotheses. The centroid start puts the model's centroid
/// (`model_sphere`) on the registration points' centroid with no rotation; the camera sees the
/// near side only, so the object's centre lies behind the centroid of what it sees, by up to its
/// radius, and the deeper starts move it along the ray from the camera in equal steps up to the
/// model's radius.
StartSet MakeStarts(const FastProblem& problem, const SampledHypotheses& sampled,
                    const CentroidSphere& model_sphere);

/// The turns a refined pose is tried at, about the model's centroid: the 23 quarter-turn
/// rotations of a cube other than identity (a box's faces, an object on its side or upside
/// down), and the eighth-turns about z, upright and upside down (a cup's handle, a teapot's
/// spout; the annotated models stand on z). 31 in all, each a proper rotation, none repeated.
const std::vector<Eigen::Matrix3d>& TurnSet();

/// A turn about the centroid leaves the translation as it suited the old pose (a box's centre
/// sits elsewhere once its sides swap): up to turn_settle_steps point-to-point steps on every
/// third probe point (pairs within 3 mad) settle it, stopping once a step moves less than
/// 0.1 mad and 0.01 rad or fewer than 3 pairs remain.
Eigen::Isometry3d SettleOnProbe(const FastProblem& problem, const HypothesisJudge& judge,
                                Eigen::Isometry3d X_CM);

/// Whether the turn T_M (in the model frame) maps the model's surface onto itself: every one of
/// 64 spread model points lands within 4 mm of the dense surface (6 mm of the model cloud when
/// the model has no surface). Such a turn is a symmetry of the shape.
bool MapsModelOntoItself(const FastProblem& problem, const Eigen::Isometry3d& T_M);

/// The `turned_hypotheses` best turns of X_CM (TurnSet about `model_centroid_M`, less those
/// the shape maps onto itself (MapsModelOntoItself), each settled on the probe and scored by the
/// judge's ProbeScore), best first, each to be refined by point-to-plane ICP when
/// point_to_plane_too holds, with `support` also-inliers.
std::vector<Start> TurnedStarts(const FastProblem& problem, const HypothesisJudge& judge,
                                const Eigen::Isometry3d& X_CM,
                                const Eigen::Vector3d& model_centroid_M, int support);

}  // namespace meshgrasp
