#pragma once
// A faster form of the paper's Algorithm 2 (the proposed method's default): RANSAC over each
// scene point's best FPFH match, 3-point samples prerejected by edge lengths (as Open3D's
// CorrespondenceCheckerBasedOnEdgeLength), hypotheses judged by how much of the view they
// explain, and several ICP starts that compete. A round runs in named steps, each its own file
// pair: the scene thinned once and matched (fast_problem), the judge (fast_judge), the sampler
// (fast_sampler), the start generator (fast_starts) and the refiner (fast_refiner), which polishes
// every competing pose on the mesh's surface (surface_polish); a poor round is run again from a
// new seed.

#include <cstdint>
#include <vector>

#include "perception/registration/icp_refinement.h"
#include "perception/registration/registration.h"

namespace meshgrasp {

struct FastRansacOptions {
  // ---- Algorithm 2's symbols, as the fast form reads them.
  /// Min cosine similarity of FPFH descriptors, in [-1, 1): the pairs are each scene point's
  /// most similar model point above it (computed once per registration).
  double sim = 0.7;
  double mad = 0.01;  ///< max acceptable distance (m) for an also-inlier among all pairs
  int mi = 20000;     ///< max iterations, >= 1
  /// Acceptable number of also-inliers: stop once an iteration has more. 0 = automatic: 30% of
  /// the correspondences (at least 3).
  int an = 0;
  /// After ICP, a fitness below this (in [0, 1]) means the model does not explain the segment:
  /// the result is kNeedsNewViewpoint (the project's gate, not the paper's), with the estimate
  /// kept. The ICP baselines are judged by the same value (RegisterModel).
  double min_fitness = 0.3;

  // ---- The scene (fast_problem).
  /// A scene with more registration points than this is thinned to this many
  /// (FastRegistrationPoints) for correspondences and ICP; the final score uses every point of the
  /// scene cloud. >= 3.
  int max_scene_points = 500;

  // ---- The sampler (fast_sampler).
  double edge_similarity = 0.9;  ///< min ratio of corresponding edge lengths, in (0, 1]
  /// Probability of having drawn one all-inlier sample, in (0, 1): the iterations stop when the
  /// standard RANSAC bound says a better sample is unlikely.
  double confidence = 0.999;
  /// A hypothesis is scored on the probe points when it explains at least this share of the best
  /// pair count so far, in [0, 1] (cheap pairs filter, then the scene decides).
  double probe_ratio = 0.5;
  /// How many of the best distinct hypotheses are refined by ICP (>= 1); the refined pose with
  /// the best score wins (1 = only the best hypothesis, as Algorithm 2).
  int refined_hypotheses = 3;

  // ---- The judge (fast_judge).
  int probe_points = 150;  ///< scene points a promising hypothesis is scored on, >= 3
  /// With the frame (RegistrationView::frame): the model's camera-facing points are held
  /// against the depth image, and a reading more than free_space_m (m, > 0) behind one is seen
  /// free space where the model claims surface. Hypotheses then compete on fitness x the share
  /// of facing points the readings confirm, instead of fitness x coverage of the segment. Off,
  /// or without a frame, coverage decides.
  bool free_space_check = true;
  double free_space_m = 0.01;
  /// With an upright axis (RegistrationView::upright_axis_C): poses whose model z axis leans
  /// more than this (rad, in (0, pi]) from it score nothing.
  double upright_tolerance_rad = 0.5;

  // ---- The start generator (fast_starts).
  /// One more start competes, the baselines' (model centroid on segment centroid, no rotation)
  /// refined by point-to-plane ICP: a box seen steeply from above can leave every FPFH
  /// hypothesis and turn a quarter-turn off where this start finds the pose.
  bool centroid_start = true;
  /// With centroid_start: that start also moved this many steps (0..10) away from the camera
  /// along the ray through the segment's centroid, in equal steps up to the model's radius (the
  /// camera sees only the near side: a can seen from above shows its top, and a start there is
  /// further from every model point than ICP's correspondence distance). Tried only when no other
  /// start refines to a fit (or its fitness is under retry_below_fitness).
  int centroid_depth_starts = 2;
  /// After ICP, the winner turned about the model's centroid (the 23 quarter-turns of a cube,
  /// and eighth-turns about z upright and upside down: 31 turns) is scored too, and the
  /// `turned_hypotheses` (0..31) best turns are refined by ICP and compete. FPFH pairs come
  /// mostly from an object's large smooth parts, which fit as well turned (a cup's body whatever
  /// side the handle is on, a teapot's body with handle and spout swapped, a box's faces); the
  /// turn that also explains the small distinctive part wins. 0 turns this off. The turns'
  /// settled scores rank them only roughly (a teapot turned end for end needs ICP's rotation,
  /// not just a settled translation, before it fits), so several are screened by ICP.
  int turned_hypotheses = 6;
  /// Point-to-point steps (0..50, on the probe points, within 3 mad) that settle each turn's
  /// translation before it is judged.
  int turn_settle_steps = 5;
  /// How many of the screened turned hypotheses converge and compete (>= 1). A few ICP
  /// iterations on the probe rank a cup's turns only roughly when its handle shows in few
  /// points; the right turn is often second or third.
  int turned_finalists = 3;

  // ---- The refiner (fast_refiner).
  /// Each hypothesis is refined by the paper's classic ICP and also by point-to-plane ICP, and
  /// the refined poses compete: from a start a quarter-turn off, classic ICP cannot slide a
  /// box's faces into place, point-to-plane can, and either finds boxes the other loses. NaN
  /// estimates (PCL's point-to-plane on cylinders) come back as kDiverged and lose.
  bool point_to_plane_too = true;
  /// Every start (the refined hypotheses, each by classic and point-to-plane ICP, and the
  /// centroid start) first runs `screen_iterations` (>= 0) ICP iterations on the probe points;
  /// the `screen_finalists` (>= 1) best by score then go on to converge; of the turned
  /// hypotheses, the best screened one does. A start that ends far off tends to spend all of
  /// ICP's max_iterations getting there. 0 = every start converges (each is refined in full).
  int screen_iterations = 10;
  int screen_finalists = 2;
  /// The most ICP iterations a start converges with (>= 0; 0 = IcpOptions::max_iterations). From
  /// a start the screening kept, ICP mostly settles within 20 iterations or never meets PCL's
  /// convergence test at all: on a can it turns about the axis (which no score can see) until
  /// max_iterations.
  int converge_iterations = 25;
  /// With the model's surface (ModelFeatures::surface): every converged start is polished on it
  /// and its fitness scored against it before the judge compares them (surface_polish.h). The
  /// voxel-averaged model cloud ICP fits sits inside a thin wall's seen face, so a converged
  /// pose rides a few millimetres and degrees off, and the judge then prefers whichever start
  /// the bias favours (on a cup, often a wrong turn of the handle) to the right one.
  /// surface_samples is the number of samples ModelDatabase draws; 0 turns the polish off.
  SurfacePolishOptions polish;

  // ---- Rounds (fast_registration).
  /// While the refined fitness is under retry_below_fitness (in [0, 1]), the whole round is run
  /// again from a new seed (at most `retries`, 0..10, times) and the better score kept.
  double retry_below_fitness = 0.8;
  /// With the frame (free_space_check), a round is also run again while its fitness x confirmed
  /// share is under this, in [0, 1] (a right fit scores close to 1).
  double retry_below_score = 0.9;
  int retries = 2;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// The points (indices, ascending) the fast form reads of a scene with `scene_size` registration
/// points: a spread subset of at most max_scene_points drawn from `seed` (every point of a
/// smaller scene). The one place where a scene is thinned: a caller that computes features only
/// there (ComputeSceneFeatures) and the fast form handed a larger scene draw the same points.
std::vector<int> FastRegistrationPoints(int scene_size, const FastRansacOptions& options,
                                        std::uint64_t seed);

/// Registers the model to the scene's registration points (thinned to FastRegistrationPoints when
/// there are more than max_scene_points) and judges the winner on the whole scene cloud. `view`
/// adds the free-space test (its frame) and the upright prior (its axis). Draws come from `seed`:
/// the same seed, the same result. Sets every RegistrationResult field, `score` included;
/// ransac_ms and icp_ms add up every round's, ransac_iterations every round's iterations.
/// Throws InputError for invalid options or a non-finite upright axis.
RegistrationResult RegisterFastRansac(const ModelFeatures& model, const SceneFeatures& scene,
                                      const FastRansacOptions& options, const IcpOptions& icp,
                                      std::uint64_t seed, const RegistrationView& view = {});

}  // namespace meshgrasp
