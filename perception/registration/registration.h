#pragma once
// Registration of an object model to a scene segment: the paper's Algorithm 2 (RANSAC over FPFH
// correspondences, then classic ICP), PCL's SampleConsensusPrerejective as an alternative, and the
// three ICP baselines of Table 1. Every result says what happened (status), never a silent
// identity.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/registration/fpfh_features.h"
#include "perception/registration/point_cloud.h"

namespace meshgrasp {

enum class RegistrationStatus {
  kOk,
  kNeedsNewViewpoint,  ///< no transform found (the paper's identity case): move the camera
  kTooFewPoints,       ///< the segment or model has too few points to register
  kDiverged,           ///< the estimate became non-finite (kept as a result, not a crash)
};
const char* ToString(RegistrationStatus status);  ///< "ok", "needs_new_viewpoint", ...

struct RegistrationResult {
  RegistrationStatus status = RegistrationStatus::kNeedsNewViewpoint;
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();  ///< model frame M in camera frame C
  double fitness = 0.0;  ///< fraction of scene points with a model point within the inlier distance
  double inlier_rmse_m = 0.0;
  /// How well the pose explains the view, in [0, 1]: the proposed fast form's own judge (fitness
  /// x the share of camera-facing model points the depth image confirms, when the frame is
  /// given; else x coverage of the segment); every other method's fitness. 0 unless kOk.
  double score = 0.0;
  int ransac_iterations = 0;
  int icp_iterations = 0;
  int correspondences = 0;  ///< feature correspondences RANSAC drew from
  double ransac_ms = 0.0;
  double icp_ms = 0.0;
};

/// The paper's Algorithm 2 parameters, by its symbols, plus the implementation's own.
struct RansacOptions {
  double sim = 0.7;   ///< min cosine similarity of FPFH descriptors for a pair
  double mad = 0.01;  ///< max acceptable distance (m) for an also-inlier
  int mi = 20000;     ///< max iterations
  /// Acceptable number of also-inliers: stop once an iteration has more. 0 = automatic: 30% of
  /// the subset (kPaper) or of the correspondences (kFast).
  int an = 0;
  /// kPaper: each iteration draws random subsets mrs (model) and pcrs (scene) of `subset_size`
  /// points, pairs each model point with its most similar scene point when the similarity exceeds
  /// `sim`, fits all pairs by least squares (Umeyama), and counts the also-inliers among the rest
  /// of mrs, exactly as Algorithm 2 is written (keeping the best iteration, not the last).
  /// kFast (default): the pairs are each scene point's most similar model point above `sim`
  /// (computed once); each iteration draws 3 of them, prerejects them by edge-length consistency
  /// (as Open3D's CorrespondenceCheckerBasedOnEdgeLength), fits them, and counts the also-inliers
  /// among all pairs; it stops at the same `an` criterion or when the standard RANSAC bound
  /// (`confidence`) says a better sample is unlikely. Both run side by side in the benchmarks.
  enum class Variant { kPaper, kFast };
  Variant variant = Variant::kFast;
  int subset_size = 100;         ///< kPaper: |mrs| = |pcrs|
  double edge_similarity = 0.9;  ///< kFast: min ratio of corresponding edge lengths
  double confidence = 0.999;     ///< kFast: probability of having drawn one all-inlier sample
  /// kFast: larger segments are thinned to this many RegistrationPoints for correspondences and
  /// ICP (their features are all it reads); the final score uses every point.
  int max_scene_points = 500;
  int probe_points = 150;  ///< kFast: scene points a promising hypothesis is scored on
  /// kFast: a hypothesis is scored on the probe points when it explains at least this share of
  /// the best pair count so far (cheap pairs filter, then the scene decides).
  double probe_ratio = 0.5;
  /// kFast: how many of the best distinct hypotheses are refined by ICP; the refined pose with the
  /// best score wins (1 = only the best hypothesis, as Algorithm 2).
  int refined_hypotheses = 3;
  /// kFast: after ICP, the winner turned about the model's centroid (the 23 quarter-turns of a
  /// cube, and eighth-turns about z upright and upside down: 31 turns) is scored too, and the
  /// `turned_hypotheses` best turns are refined by ICP and compete. FPFH pairs come mostly from an
  /// object's large smooth parts, which fit as well turned (a cup's body whatever side the handle
  /// is on, a teapot's body with handle and spout swapped, a box's faces); the turn that also
  /// explains the small distinctive part wins. 0 turns this off. The turns' settled scores rank
  /// them only roughly (a teapot turned end for end needs ICP's rotation, not just a settled
  /// translation, before it fits), so six are screened by ICP: on bench seeds 0, 5 and 7 (10, 30
  /// and 20 trials) the teapot's Jaccard rose from 0.60 / 0.81 / 0.76 with two to
  /// 0.76 / 0.87 / 0.80.
  int turned_hypotheses = 6;
  /// kFast: point-to-point steps (on the probe points, within 3 mad) that settle each turn's
  /// translation before it is judged.
  int turn_settle_steps = 5;
  /// kFast, when the frame is given (RegisterFpfhRansac's `view`): the model's camera-facing
  /// points are held against the depth image, and a reading more than free_space_m behind one
  /// is seen free space where the model claims surface. Hypotheses then compete on fitness x
  /// the share of facing points the readings confirm (instead of fitness x coverage of the
  /// segment). Off, or without a frame, coverage decides as before.
  bool free_space_check = true;
  double free_space_m = 0.01;
  /// kFast: each hypothesis is refined by the paper's classic ICP and also by point-to-plane ICP,
  /// and the refined poses compete. From a start a quarter-turn off,
  /// classic ICP cannot slide a box's faces into place; point-to-plane can, but on 20 single-object
  /// views it alone lost two boxes that classic ICP found. NaN estimates (PCL's point-to-plane on
  /// cylinders) come back as kDiverged and lose.
  bool point_to_plane_too = true;
  /// kFast: every start (the refined hypotheses, each by classic and point-to-plane ICP, and the
  /// centroid start) first runs `screen_iterations` ICP iterations; the `screen_finalists` best
  /// by score then go on to converge; of the turned hypotheses, the best screened one does. A
  /// start that ends far off tends to spend all of ICP's max_iterations getting there. 0 = every
  /// start converges (each is refined in full).
  int screen_iterations = 10;
  int screen_finalists = 2;
  /// kFast: the most ICP iterations a start converges with (0 = IcpOptions::max_iterations).
  /// From a start the screening kept, ICP mostly settles within 20 iterations or never meets
  /// PCL's convergence test at all: on a can it turns about the axis (which no score can see)
  /// until max_iterations. Of 210 converging starts on cup, can and box views, 84 ran all 50
  /// iterations and 10 stopped between 25 and 50.
  int converge_iterations = 25;
  /// kFast: one more start competes, the baselines' (model centroid on segment centroid, no
  /// rotation) refined by point-to-plane ICP: on a box seen steeply from above, every FPFH
  /// hypothesis and turn settled a quarter-turn off (fitness 0.91) where this start found the
  /// pose (0.99).
  bool centroid_start = true;
  /// kFast, with centroid_start: that start also moved this many steps away from the camera
  /// along the ray through the segment's centroid, in equal steps up to the model's radius (the
  /// camera sees only the near side: a can seen from above shows its top, 61 mm above its centre,
  /// and a start there is further from every model point than ICP's correspondence distance).
  /// Tried only when no other start refines to a fit (or its fitness is under
  /// retry_below_fitness).
  int centroid_depth_starts = 2;
  /// kFast: when non-zero, the up direction in C (the support plane's normal, towards the
  /// camera) for an object that can only stand upright: poses whose model z axis leans more than
  /// upright_tolerance_rad from it score nothing, so an upside-down or toppled fit cannot win.
  /// Set per model by the detector (DetectorOptions::upright_prior); zero = no prior.
  Eigen::Vector3d upright_axis_C = Eigen::Vector3d::Zero();
  double upright_tolerance_rad = 0.5;
  /// kFast: while the refined fitness is under retry_below_fitness, run the whole round again
  /// from a new seed (at most `retries` times) and keep the better score.
  double retry_below_fitness = 0.8;
  /// With the frame (free_space_check), a round is also run again while its fitness x confirmed
  /// share is under this (a right fit scores 0.95-0.99; on 12 views each, 0.8 found the teapot's
  /// spout side in 9, 0.9 in 11).
  double retry_below_score = 0.9;
  int retries = 2;
  /// After ICP, a fitness below this means the model does not explain the segment: the result is
  /// kNeedsNewViewpoint (the paper's identity case), with the estimate kept for inspection.
  double min_fitness = 0.3;
  std::uint64_t seed = 0;  ///< the caller's seed: the same seed gives the same result

  void Validate() const;
};

struct IcpOptions {
  enum class Variant { kClassic, kWithNormals, kNonLinear };  ///< Table 1's three baselines
  Variant variant = Variant::kClassic;
  double max_correspondence_distance_m = 0.02;
  int max_iterations = 50;
  double transformation_epsilon = 1e-8;
  double euclidean_fitness_epsilon = 1e-10;
  double inlier_distance_m = 0.005;  ///< for fitness and RMSE of the result

  void Validate() const;
};

/// A model prepared once (cloud and features), reused for every frame.
struct ModelFeatures {
  PointCloud cloud;  ///< model frame M, with outward normals
  std::vector<FpfhDescriptor> features;
};

/// The ICP correspondence distance the Table 1 baselines use from their centroid start (a start
/// centimetres off needs more than IcpOptions' default 2 cm to pull in).
constexpr double kBaselineCorrespondenceDistance = 0.05;

/// Algorithm 2: RANSAC over FPFH correspondences, then classic ICP on the result. The scene
/// cloud must have normals and features from the same options as the model's. `view`, when
/// given, is the frame the scene cloud came from (same camera frame C): the fast form then
/// checks hypotheses against its depth image (RansacOptions::free_space_check).
RegistrationResult RegisterFpfhRansac(const ModelFeatures& model, const PointCloud& scene,
                                      const std::vector<FpfhDescriptor>& scene_features,
                                      const RansacOptions& ransac, const IcpOptions& icp,
                                      const RgbdFrame* view = nullptr);

/// The scene points (indices, ascending) whose features RegisterFpfhRansac reads: for kFast, a
/// spread subset of at most `max_scene_points` drawn from `seed` (every point of a smaller
/// segment); for kPaper, all. Features elsewhere may be left zero (ComputeFpfhAt), which saves
/// most of the segment's FPFH time on a large segment.
std::vector<int> RegistrationPoints(int scene_size, const RansacOptions& ransac);

/// PCL's SampleConsensusPrerejective (Buch et al. 2013) then classic ICP, for comparison.
RegistrationResult RegisterPrerejective(const ModelFeatures& model, const PointCloud& scene,
                                        const std::vector<FpfhDescriptor>& scene_features,
                                        const RansacOptions& ransac, const IcpOptions& icp);

/// ICP alone from `X_CM_initial` (PCL's IterativeClosestPoint, ...WithNormals, ...NonLinear).
RegistrationResult RefineIcp(const PointCloud& model, const PointCloud& scene,
                             const Eigen::Isometry3d& X_CM_initial, const IcpOptions& options);

/// The baselines' initial guess: identity rotation, model centroid on the segment centroid.
Eigen::Isometry3d CentroidInitialGuess(const PointCloud& model, const PointCloud& scene);

/// Fitness and inlier RMSE of the model posed at X_CM against a scene cloud, as RegistrationResult
/// defines them (the share of finite scene points with a model point within inlier_distance_m).
void ScoreAlignment(const PointCloud& model_M, const PointCloud& scene_C,
                    const Eigen::Isometry3d& X_CM, double inlier_distance_m, double* fitness,
                    double* rmse);

/// Least-squares rigid transform (Umeyama 1991 without scale) taking `from` onto `to`.
Eigen::Isometry3d EstimateRigidTransform(const std::vector<Eigen::Vector3d>& from,
                                         const std::vector<Eigen::Vector3d>& to);

}  // namespace meshgrasp
