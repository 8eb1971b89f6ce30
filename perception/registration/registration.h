#pragma once
// What every registration of an object model to a scene segment shares: its inputs (the model and
// the scene prepared once, and what the caller knows of the frame) and its result, which always
// says what happened (status), never a silent identity. The registrations themselves:
// fpfh_ransac_registration.h (the paper's Algorithm 2 in its two forms),
// prerejective_registration.h (PCL's SampleConsensusPrerejective) and icp_refinement.h (ICP, and
// the three baselines of Table 1).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/registration/fpfh_features.h"
#include "perception/registration/point_cloud.h"
#include "perception/registration/surface_polish.h"

namespace meshgrasp {

enum class RegistrationStatus {
  kOk,
  /// No acceptable transform: none found (the paper's identity case, R = I and t = 0), or a fit
  /// under the fitness gate (the project's). The paper's answer: move the camera.
  kNeedsNewViewpoint,
  kTooFewPoints,  ///< the segment or model has too few points to register
  kDiverged,      ///< the estimate became non-finite (kept as a result, not a crash)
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
  /// ICP runs of this registration that stopped for want of correspondences (PCL prints "Not
  /// enough correspondences found" for each, on a console the tool keeps quiet): a start too far
  /// off for the correspondence distance.
  int icp_without_correspondences = 0;
  double ransac_ms = 0.0;
  double icp_ms = 0.0;
};

/// Fewest points (and correspondences) that fix a rigid transform; below this a registration
/// returns RegistrationStatus::kTooFewPoints. PCL's ICP needs 3 correspondences too.
constexpr int kMinRegistrationPoints = 3;

/// A model prepared once (cloud and features), reused for every frame.
struct ModelFeatures {
  PointCloud cloud;                      ///< model frame M, with outward normals
  std::vector<FpfhDescriptor> features;  ///< one per point of `cloud`
  /// The mesh's dense surface (SampleModelSurface); empty = none. The fast form polishes its
  /// competing poses on it and scores their fitness against it (FastRansacOptions::polish).
  ModelSurface surface;
};

/// A scene segment prepared once for registration, the scene's side as ModelFeatures is the
/// model's: its cloud and the points registration reads, chosen once (RegistrationPoints in
/// fpfh_ransac_registration.h thins a large segment for the fast form), with their features.
/// Correspondences and ICP read `points`; the fast form's final score reads every point.
struct SceneFeatures {
  PointCloud cloud;                      ///< camera frame C, with normals
  std::vector<int> points;               ///< indices into `cloud`, ascending, each at most once
  std::vector<FpfhDescriptor> features;  ///< features[k] is the FPFH at cloud.points[points[k]]

  /// Fewer registration points than cloud points.
  bool thinned() const { return points.size() < cloud.size(); }
};

/// A scene whose registration points are all of `cloud`'s, with `features` one per point.
SceneFeatures SceneAtEveryPoint(PointCloud cloud, std::vector<FpfhDescriptor> features);

/// Sets `scene`'s registration points to `points` (ascending indices into its cloud) and computes
/// their features: ComputeFpfhAt when they are fewer than the cloud's points (so a large segment
/// pays for those alone), else exact FPFH at every point (ComputeFpfh).
void ComputeSceneFeatures(SceneFeatures* scene, const FpfhOptions& fpfh, std::vector<int> points);

/// The indices 0 .. size - 1: every point of a cloud of `size` points.
std::vector<int> EveryPoint(int size);

/// The input check every registration starts with. Features must be one per model point and one
/// per scene registration point, each inside the scene cloud (a broken invariant of the caller's
/// preparation: InternalError). Returns false, with result->status = kTooFewPoints, when the
/// model, the scene cloud or its registration points number fewer than kMinRegistrationPoints.
bool CheckRegistrationInputs(const ModelFeatures& model, const SceneFeatures& scene,
                             RegistrationResult* result);

/// What the caller knows of the frame beyond the segment, per call (inputs, not options): the
/// fast form of Algorithm 2 reads both; the other registrations ignore them.
struct RegistrationView {
  /// The frame the scene cloud came from (same camera frame C), for the free-space test
  /// (FastRansacOptions::free_space_check); null = none.
  const RgbdFrame* frame = nullptr;
  /// With the frame: its pixels without depth that the colour image labels as the segment's
  /// object or as background (ColourSupportedHoles, width * height), which the fast form's judge
  /// scores the pose's silhouette against (HypothesisJudge::ColourExplained). Null = none.
  const std::vector<std::uint8_t>* colour_holes = nullptr;
  /// The segment's pixels in the frame, the scale the colour holes are counted on; 0 = the scene
  /// cloud's points.
  int segment_pixels = 0;
  /// The up direction in C (the support plane's normal, towards the camera) for an object that
  /// can only stand upright: poses whose model z axis leans more than
  /// FastRansacOptions::upright_tolerance_rad from it score nothing, so an upside-down or toppled
  /// fit cannot win. Zero = no prior.
  Eigen::Vector3d upright_axis_C = Eigen::Vector3d::Zero();
  /// The support plane's normal in C (towards the camera) when one was found, whatever the
  /// prior: the ICP baselines' upright starts stand the model on it. Zero = none.
  Eigen::Vector3d support_normal_C = Eigen::Vector3d::Zero();
};

}  // namespace meshgrasp
