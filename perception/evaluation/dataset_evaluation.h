#pragma once
// The perception pipeline scored on a BOP-format dataset (bop_dataset.h), real or synthetic:
// every ground-truth object an image shows is a sample, scored as the bench scores its trials'
// targets (detection_scoring.h) so that the two tables read alike.
//
// Per image: Algorithm 1 segments the depth image once; a sample's segment is the main segment
// holding most of its visible pixels (mask_visib, with depth), found when the object makes up at
// least min_object_fraction of it (FindObjectSegment; else the sample is not segmented and scores
// 0 everywhere). Its class is the classifier's, re-decided by model fit where it hesitates
// (DecideClass), or given. Each method then registers the sample's true model to that segment
// (the proposed method first; the others on the segment it joined, as a trial does), so pose
// figures compare registration alone; Jaccard is 0 for a misclassified sample (the paper's rule).
// The true grasp-region rectangles come from the true pose (TruthRegionsFromPose): a BOP dataset
// has no rendered region masks. kPaper runs the paper's pipeline apart (its own segmentation,
// the classifier's answer without verification).

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "perception/classification/segment_classifier.h"
#include "perception/evaluation/detection_scoring.h"
#include "perception/model/object_library.h"
#include "perception/pipeline/detection_pipeline.h"

namespace meshgrasp {

/// The dataset's obj_ids and the library objects they are.
using ObjectMap = std::map<int, const ObjectModel*>;
/// obj_id k is the library object of class id k (as `meshgrasp datagen` writes).
ObjectMap DefaultObjectMap(const ObjectLibrary& library);
/// A JSON file {"OBJ_ID": "library object name", ...}. Throws InputError naming the file and the
/// field (the obj_id key) for a missing file, bad JSON, a key that is not an obj_id, a value that
/// is not a string, or a name the library does not have.
ObjectMap ReadObjectMap(const std::string& path, const ObjectLibrary& library);

struct DatasetEvaluationOptions {
  std::string data;   ///< the dataset directory
  std::string split;  ///< its split folder; "" = the first of kBopSplits present
  /// The pipeline's options; its segmentation and RANSAC seeds are the evaluation's (every image
  /// alike), its seed draws the models' samples.
  DetectorOptions detector;
  /// The methods scored, each at most once (registration_method names); kProposed by default.
  std::vector<RegistrationMethod> methods{RegistrationMethod::kProposed};
  /// At most this many images, spread evenly over the split's images in (scene, image) order:
  /// image floor(i * total / max_images) for i = 0..max_images-1. 0 = every image.
  int max_images = 0;
  /// Only the samples of these library objects (names); empty = every mapped object.
  std::vector<std::string> objects;
  /// A ground-truth object with fewer visible pixels (its mask_visib) is no sample (counted).
  int min_visible_pixels = 1;
  /// The object's share of its segment for the segment to be its, in (0, 1] (the bench's
  /// TrialOptions::min_target_fraction).
  double min_object_fraction = 0.5;
  /// A grasp region claiming fewer of the object's pixels under the true pose is hidden: left
  /// out of the Jaccard mean (the bench's TrialOptions::min_truth_pixels).
  int min_truth_pixels = 20;

  /// Throws InputError naming the field.
  void Validate() const;
};

/// One method's registration of a sample, scored.
struct SampleMethodResult {
  RegistrationMethod method = RegistrationMethod::kProposed;
  bool segmented = false;    ///< the pipeline found the sample's segment (kPaper: its own)
  int predicted_class = -1;  ///< the class this column is scored with (-1: not segmented)
  bool classified = false;   ///< predicted_class is the sample's
  RegistrationResult registration;
  DetectionScore score;
  double jaccard = 0.0;  ///< score.pose_jaccard when `classified`, else 0
  double register_ms = 0.0;
};

/// One ground-truth object of one image.
struct EvaluationSample {
  std::string scene;  ///< "test/000048"
  int image = 0;
  int gt_index = 0;  ///< its place in the image's scene_gt list
  int obj_id = 0;
  const ObjectModel* model = nullptr;  ///< the library object obj_id maps to
  int visible_pixels = 0;
  ObjectSegment segment;            ///< in the main pipeline's segmentation
  int predicted_class = -1;         ///< the decided class (-1: not segmented; 0: background)
  bool classified = false;          ///< the decided class is the sample's
  bool classifier_correct = false;  ///< the classifier's own answer is (before verification)
  /// The pose check of the proposed registration when the classifier decided the sample's class
  /// (DetectorOptions::pose_check); a failed one makes the decided class background.
  PoseCheck pose_check;
  int regions = 0;                          ///< the model's grasp regions
  int visible_regions = 0;                  ///< of them, those the truth shows
  std::vector<SampleMethodResult> methods;  ///< DatasetEvaluationOptions::methods' order
};

struct DatasetEvaluation {
  std::string split;
  int scenes = 0;
  int images = 0;          ///< evaluated
  int images_total = 0;    ///< in the split
  int gt_objects = 0;      ///< ground-truth objects in the evaluated images
  int unmapped = 0;        ///< of them, with an obj_id the map lacks (skipped)
  int not_selected = 0;    ///< mapped, but not of DatasetEvaluationOptions::objects (skipped)
  int barely_visible = 0;  ///< under min_visible_pixels (skipped)
  std::vector<EvaluationSample> samples;
  double seconds = 0.0;
};

/// Reports `done` of `total` images.
using EvaluationProgress = std::function<void(int done, int total)>;

/// Runs the pipeline on the dataset's images and scores every sample. `classifier` null: each
/// sample's class is given. Throws InputError naming the file and field for a dataset that is
/// not a BOP dataset or a broken file of it, and for an option that is out of range.
DatasetEvaluation EvaluateDataset(const DatasetEvaluationOptions& options,
                                  const ObjectLibrary& library, const ObjectMap& object_map,
                                  const SegmentClassifier* classifier,
                                  const EvaluationProgress& progress = {});

/// One method's figures over a class's samples.
struct MethodSummary {
  RegistrationMethod method = RegistrationMethod::kProposed;
  double pose_success = 0.0;         ///< share of the samples
  double strict_pose_success = 0.0;  ///< share of the samples
  /// Mean of the samples' scored Jaccard over the samples whose truth shows a region.
  double jaccard = 0.0;
  double pose_jaccard = 0.0;             ///< the same of the pose's own Jaccard (class not asked)
  double segmentation_accuracy = 0.0;    ///< share segmented (kPaper's is its own)
  double classification_accuracy = 0.0;  ///< share of its column's class right
};

/// One library object's samples summed up (the bench's per-class entry).
struct ClassSummary {
  const ObjectModel* model = nullptr;
  int samples = 0;
  double classification_accuracy = 0.0;  ///< the decided class
  double classifier_accuracy = 0.0;      ///< the classifier's own answer
  double segmentation_accuracy = 0.0;
  int samples_scored = 0;  ///< whose truth shows a grasp region
  int samples_without_visible_region = 0;
  int regions_left_out = 0;  ///< hidden regions of the scored samples
  std::vector<MethodSummary> methods;
};

/// Per library object (the library's order; objects without samples left out).
std::vector<ClassSummary> SummariseByClass(const DatasetEvaluation& evaluation,
                                           const ObjectLibrary& library,
                                           const std::vector<RegistrationMethod>& methods);

}  // namespace meshgrasp
