#pragma once
// The perception pipeline on one RGB-D frame (the paper's sections 5.1 and 5.2): segment the depth
// image (Algorithm 1), classify each segment (or take the class given), back-project it, compute
// FPFH, register the class's model (Algorithm 2 + ICP, or a baseline), and carry the grasp regions
// into the image (Eq. 3). Runs on any frame: simulated or read from a real camera's files.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "perception/classification/segment_classifier.h"
#include "perception/model/object_library.h"
#include "perception/pipeline/pose_check.h"
#include "perception/registration/fpfh_ransac_registration.h"
#include "perception/segmentation/colour_holes.h"
#include "perception/segmentation/depth_segmentation.h"
#include "perception/transfer/grasp_region_transfer.h"

namespace meshgrasp {

/// kProposed: this project's pipeline (Algorithm 2's fast form, with its extensions). kPaper: the
/// paper's pipeline as written (PaperPipelineOptions). kPrerejective: PCL's
/// SampleConsensusPrerejective. The three ICP baselines of Table 1.
enum class RegistrationMethod {
  kProposed,
  kPaper,
  kPrerejective,
  kIcpClassic,
  kIcpWithNormals,
  kIcpNonLinear
};
/// A method's two spellings: its name on the command line (`detect --method icp-classic`) and its
/// key in JSON records (the bench's "icp_classic").
struct RegistrationMethodName {
  RegistrationMethod method;
  const char* name;
  const char* key;
};
/// Every method's names, in the enum's order: the one table both spellings come from.
inline constexpr RegistrationMethodName kRegistrationMethodNames[] = {
    {RegistrationMethod::kProposed, "proposed", "proposed"},
    {RegistrationMethod::kPaper, "paper", "paper"},
    {RegistrationMethod::kPrerejective, "prerejective", "prerejective"},
    {RegistrationMethod::kIcpClassic, "icp-classic", "icp_classic"},
    {RegistrationMethod::kIcpWithNormals, "icp-withnormals", "icp_withnormals"},
    {RegistrationMethod::kIcpNonLinear, "icp-nonlinear", "icp_nonlinear"}};
/// The command line's name: "proposed", "paper", "prerejective", "icp-classic",
/// "icp-withnormals", "icp-nonlinear".
const char* ToString(RegistrationMethod method);
/// The records' key: "proposed", "paper", "prerejective", "icp_classic", "icp_withnormals",
/// "icp_nonlinear".
const char* MethodKey(RegistrationMethod method);
/// The method of a command-line name; throws InputError naming `field` for an unknown name.
RegistrationMethod ParseRegistrationMethod(const std::string& name, const std::string& field);

struct DetectorOptions {
  SegmentationOptions segmentation;
  CloudOptions cloud;
  FpfhOptions fpfh;
  RansacOptions ransac;
  IcpOptions icp;
  RegionTransferOptions transfer;
  RegistrationMethod method = RegistrationMethod::kProposed;
  int model_samples = 20000;    ///< surface samples before the model's voxel down-sampling
  int region_samples = 1500;    ///< samples per grasp region for transfer and ground truth
  int min_segment_points = 30;  ///< smaller segment clouds are not registered (kTooFewPoints)
  std::uint64_t seed = 0;       ///< model sampling and RANSAC draws
  /// A prior for the proposed method: an object without a symmetry stands upright on the support
  /// plane (when one was found), so its fit may not lean more than
  /// FastRansacOptions::upright_tolerance_rad from the plane's normal (WithUprightPrior).
  /// True of the testbed's scenes, where only symmetric objects lie, but not of real scenes
  /// where a cup may lie on its side. Off by default: it showed no clear gain on the bench
  /// (DEVELOPERS.md).
  bool upright_prior = false;
  /// Class verification by model fit (DecideClass). When the classifier's best class is an
  /// object and the next object classes score within verify_margin of it (in SVM decision
  /// units), each of their models (at most verify_classes, the best first) is registered to the
  /// segment by the proposed method and the class whose fit explains the view best
  /// (RegistrationResult::score, at least verify_min_score for a rival) is taken. 0 = the
  /// classifier alone, as in the paper. The margin is wide enough to hold the SVM's confusions
  /// between objects (a bottle seen end-on read as a can); background is never re-decided.
  /// verify_classes 5 lets every object class the classifier hesitates between be fitted: on a
  /// real frame a synthetic-trained SVM can rank the right class third within the margin (a
  /// cracker box after bottle and teapot), where its model fits far better than theirs.
  double verify_margin = 1.0;
  int verify_classes = 5;
  /// A rival overrules the classifier only with a fit that explains the view: score at least
  /// this (and above the classifier's class's own), so that where no model fits (a failed
  /// registration) the fits decide nothing.
  double verify_min_score = 0.8;
  /// Segment completion for the proposed method (RegisterProposedCompleted): parts of the object
  /// that Algorithm 1 split into segments of their own join its segment when the joined cloud is
  /// better explained. false: the segment alone, as in the paper.
  bool complete_segments = true;
  /// The proposed method's judge also reads the colour image where depth is missing
  /// (ColourSupportedHoles, HypothesisJudge::ColourExplained): a pose is marked down for the
  /// object-coloured pixels without depth its silhouette leaves uncovered (a handle in the
  /// projector's shadow) and for the background-coloured ones it covers. Off by default: on a real
  /// frame (the red mug of shared/data/real-rgbd) it turned a right fit into one the pose check
  /// refused (DEVELOPERS.md, issue 15).
  bool colour_holes = false;
  ColourHoleOptions colour_hole_options;
  /// The ICP baselines' start, on which the paper is silent. kCentroid: identity rotation in C,
  /// the model's centroid on the segment's (CentroidInitialGuess). kUpright: the best start the
  /// paper allows without features: the model's up axis (z) along the support plane's normal
  /// (-y of the camera when no plane was found), and also lying across it, each at
  /// baseline_turns turns about the normal, centroids matched; ICP refines every start and the
  /// fit with the highest fitness is kept.
  enum class BaselineStart { kCentroid, kUpright };
  BaselineStart baseline_start = BaselineStart::kUpright;
  int baseline_turns = 8;  ///< kUpright's turns about the normal, >= 1
  /// The check a classified segment's registered model must pass for its class to stand
  /// (CheckPose); a segment that fails it is background. Not applied where the class is given.
  PoseCheckOptions pose_check;

  /// Throws InputError naming the field.
  void Validate() const;
};

/// "centroid" or "upright"; throws InputError naming `field` for another name.
DetectorOptions::BaselineStart ParseBaselineStart(const std::string& name,
                                                  const std::string& field);
const char* ToString(DetectorOptions::BaselineStart start);

/// The paper's pipeline as written, from `options` (its model, cloud and FPFH settings kept):
/// Algorithm 1 without the support-plane extension, with topk 5 (its Fig. 3) and without a
/// smallest main segment (min_region_pixels 1), the classifier's class without model-fit
/// verification (verify_margin 0), Algorithm 2 as written (RansacOptions::Variant::kPaper, without
/// the fitness gate) and its classic ICP, no segment completion and no upright prior, and Eq. 3's
/// transfer by projection (RegionTransferOptions::Rule::kProjection), and no pose check.
/// `method` becomes kPaper.
/// The classifier it needs is the paper's grey-HOG SVM (ClassifierFeatures::Paper()): that one
/// is the caller's to give.
DetectorOptions PaperPipelineOptions(DetectorOptions options);

/// What the pipeline needs of a model, prepared once: cloud with normals, FPFH, region samples
/// and the points pose errors are measured on.
struct PreparedModel {
  const ObjectModel* model = nullptr;
  ModelFeatures features;
  std::vector<RegionSamples> regions;
  std::vector<Eigen::Vector3d> error_points_O;
};

/// Prepares each model on first use and keeps it (trials run by the thousand).
class ModelDatabase {
 public:
  explicit ModelDatabase(const DetectorOptions& options);
  const PreparedModel& Get(const ObjectModel& model);

 private:
  DetectorOptions options_;
  std::map<std::string, std::unique_ptr<PreparedModel>> models_;
};

/// A segment's scene cloud, ready to register: the cloud (camera frame C, down-sampled, with
/// normals) and its registration points with their features, chosen once (ComputeSegmentFeatures).
using SegmentCloud = SceneFeatures;
/// Back-projects, down-samples and estimates normals; a cloud of at least min_segment_points
/// gets its features (ComputeSegmentFeatures), a smaller one none.
SegmentCloud MakeSegmentCloud(const RgbdFrame& frame, const Segment& segment,
                              const DetectorOptions& options);
/// The registration points and features MakeSegmentCloud gives a segment cloud: when the proposed
/// method's fast form is all that will read them, only its RegistrationPoints (a large segment
/// pays for those alone); else every point. RegisterModel computes what another method needs.
void ComputeSegmentFeatures(SegmentCloud* segment, const DetectorOptions& options);

/// The pixels grasp-region transfer (Fig. 4d) may claim: every scene point off the support
/// plane (all pixels when no plane was found). Not only the segment's: Algorithm 1 leaves a
/// handle that its hull does not contain (a teapot's, seen through its loop) out of the body's
/// segment, and the transfer claims the scene points within d of the moved region wherever
/// they are (RegionTransferOptions::Rule::kSceneSupport).
std::vector<std::uint8_t> TransferMask(const SegmentationResult& segmentation);

/// `view` with the support plane's normal from `segmentation` (when found) and the upright axis
/// set for `model` from it when `upright_prior` (DetectorOptions::upright_prior) holds and the
/// model has no symmetry.
RegistrationView WithUprightPrior(RegistrationView view, const ObjectModel& model,
                                  const SegmentationResult& segmentation, bool upright_prior);

/// Registers a prepared model to a segment cloud with `method`. `view` holds the frame the segment
/// came from (for the proposed method's free-space test, FastRansacOptions::free_space_check) and
/// the upright axis (WithUprightPrior); the other methods ignore it. The segment's registration
/// points stand as they are: the fast form reads them (thinning them itself only when there are
/// more than fast.max_scene_points), and the methods that read every point get features computed
/// for all of them when the segment was thinned.
RegistrationResult RegisterModel(const PreparedModel& model, const SegmentCloud& segment,
                                 RegistrationMethod method, const DetectorOptions& options,
                                 const RegistrationView& view = {});

/// Segments that Algorithm 1 split off the object posed at X_CM in `segment`: those whose pixels
/// touch the segment's (within 2 px, or across up to 12 px of pixels without depth: the shadow a
/// structured-light sensor leaves beside a depth jump) and whose points, at least 80% of them, lie
/// within the posed model's bounding sphere (its radius about its centroid, plus 1 cm). A cup's
/// handle seen edge-on beside its body is a region of its own (the depth jumps between them), and
/// without it the body alone leaves the cup's turn about its axis free.
std::vector<int> SplitOffSegments(const RgbdFrame& frame, const SegmentationResult& segmentation,
                                  int segment, const PreparedModel& model,
                                  const Eigen::Isometry3d& X_CM);

/// Segment `segment` of `segmentation` with the segments `parts` joined to it (mask, pixel count
/// and bounding box).
Segment JoinSegments(const SegmentationResult& segmentation, int segment,
                     const std::vector<int>& parts);

/// The proposed method with segment completion (DetectorOptions::complete_segments): registers
/// the model to the segment, then, when SplitOffSegments finds parts beside it, again to the
/// segment with those parts; the second pose is kept when it explains the joined cloud better
/// (its score, against the first pose's agreement times its fitness on the joined cloud).
/// `merged` (may be null) is set to the segments joined (empty when the first pose stands).
RegistrationResult RegisterProposedCompleted(const PreparedModel& model, const SegmentCloud& cloud,
                                             const RgbdFrame& frame,
                                             const SegmentationResult& segmentation, int segment,
                                             const DetectorOptions& options,
                                             std::vector<int>* merged);

/// A segment's class: the classifier's answer, re-decided by model fit where the classifier
/// hesitates between objects (DetectorOptions::verify_margin).
struct ClassDecision {
  ClassScore classifier;  ///< the classifier's answer (the ranking's front)
  int class_id = 0;       ///< the decision (0 = background)
  double score = 0.0;     ///< the classifier's score for the decided class
  /// Each class whose model was registered to decide, with its RegistrationResult::score, in the
  /// classifier's order; empty when the classifier's answer stood alone.
  std::vector<std::pair<int, double>> fits;
};
/// `ranking` is SegmentClassifier::Rank's (best first, not empty); `cloud` the segment's
/// (MakeSegmentCloud) and `segmentation` the frame's, for the upright prior. A verified class
/// missing from `library` is skipped.
ClassDecision DecideClass(const std::vector<ClassScore>& ranking, const RgbdFrame& frame,
                          const SegmentationResult& segmentation, const SegmentCloud& cloud,
                          const ObjectLibrary& library, ModelDatabase* database,
                          const DetectorOptions& options);

struct DetectionTiming {
  double segment_ms = 0.0;
  double classify_ms = 0.0;
  double cloud_ms = 0.0;  ///< back-projection, down-sampling, normals, FPFH of the segments
  double register_ms = 0.0;
  double transfer_ms = 0.0;
  double total_ms = 0.0;
};

struct Detection {
  int class_id = 0;  ///< 0 (background) when the pose check rejected the classified class
  std::string class_name;
  /// The classifier's class that the pose check rejected (0 when none was): the registration
  /// below is that class's model.
  int rejected_class_id = 0;
  PoseCheck pose_check;  ///< of the registered pose, when the classifier decided the class
  double score = 0.0;    ///< the classifier's score, else RegistrationResult::score
  int segment = -1;      ///< index into SegmentationResult::segments
  RegistrationResult registration;
  std::vector<TransferredRegion> regions;  ///< empty unless the registration succeeded
};

struct FrameDetections {
  SegmentationResult segmentation;
  std::vector<Detection> detections;  ///< best first: registered ones by score, then the rest
  DetectionTiming timing;
};

/// One segment's detection of a model, once the segment's cloud is made and its class chosen:
/// registers `model` to the cloud with `method` under the upright prior (WithUprightPrior), the
/// proposed method with segment completion (RegisterProposedCompleted) when
/// options.complete_segments holds, and on success carries the grasp regions into the image
/// (TransferGraspRegions on TransferMask). Detection::score is the registration's score.
/// `timing` (may be null) gains the registration and transfer times; `merged` (may be null) is
/// set to the segments the completion joined.
Detection DetectInSegment(const RgbdFrame& frame, const SegmentationResult& segmentation,
                          int segment, const SegmentCloud& cloud, const PreparedModel& model,
                          RegistrationMethod method, const DetectorOptions& options,
                          DetectionTiming* timing = nullptr, std::vector<int>* merged = nullptr);

/// The pose check (DetectorOptions::pose_check, CheckPose) of `registration`, the pose of `model`
/// registered to the segment whose cloud is `segment`; passes when the registration failed (no
/// pose to check). The one rule DetectWithClassifier, the grasp trial and `evaluate` apply before
/// a classified class stands.
PoseCheck CheckRegisteredPose(const RgbdFrame& frame, const PreparedModel& model,
                              const SegmentCloud& segment, const RegistrationResult& registration,
                              const DetectorOptions& options);

/// With the class known (`--object`): registers `model` to every main segment and reports each,
/// best first. An empty or all-black depth image gives no detections. options.method kPaper runs
/// the paper's pipeline (PaperPipelineOptions), here and in DetectWithClassifier.
FrameDetections DetectObject(const RgbdFrame& frame, const ObjectModel& model,
                             ModelDatabase* database, const DetectorOptions& options);

/// With a classifier: classifies every main segment and registers the model of each non-background
/// class found in the library. A registered model that fails the pose check
/// (DetectorOptions::pose_check) makes its segment background: Detection::class_id 0, the class in
/// rejected_class_id, no grasp regions.
FrameDetections DetectWithClassifier(const RgbdFrame& frame, const ObjectLibrary& library,
                                     const SegmentClassifier& classifier, ModelDatabase* database,
                                     const DetectorOptions& options);

}  // namespace meshgrasp
