#pragma once
// How one detection of a known object is scored against its truth, the rules the bench's trials
// and `meshgrasp evaluate` share (README, "How Table 1 is scored"): the object's segment is the
// one holding most of its visible pixels; the pose by ADD-S and by the strict criterion
// (pose_error.h); each grasp region by the Jaccard (Eq. 4) of the predicted rectangle and the
// true one, averaged over the regions the truth shows (a hidden one is left out).

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/pixel_rect.h"
#include "perception/pipeline/detection_pipeline.h"
#include "perception/transfer/pose_error.h"

namespace meshgrasp {

/// An object's segment among a frame's main segments.
struct ObjectSegment {
  int segment = -1;        ///< the segment holding most of the object's visible pixels, or -1
  int pixels = 0;          ///< that segment's pixel count
  double purity = 0.0;     ///< share of the segment's pixels that are the object's
  bool segmented = false;  ///< purity >= min_object_fraction
};
/// The object is the pixels of `labels` (width * height of the frame) equal to `label` that
/// have a depth reading (IsValidDepth); its segment is the main segment holding most of them
/// (coverage of the object, not IoU), found when the object makes up at least
/// `min_object_fraction` of it (in (0, 1]).
ObjectSegment FindObjectSegment(const SegmentationResult& segmentation, const RgbdFrame& frame,
                                const std::vector<std::uint16_t>& labels, std::uint16_t label,
                                double min_object_fraction);

/// The true rectangle of one grasp region, or hidden (not scored: the camera does not show it).
struct TruthRegion {
  PixelRect rect;
  bool hidden = false;
};

struct RegionScore {
  std::string region;
  PixelRect predicted, truth;
  bool predicted_hidden = false;
  bool truth_hidden = false;  ///< left out of the mean
  double jaccard = 0.0;       ///< 0 when the truth is hidden (not scored)
};

/// Each transferred region against its truth (the same regions in the same order). A region the
/// truth does not show is left out; where the truth shows a region the estimate finds no scene
/// support for, the estimate's own rectangle (TransferGraspRegions' fallback) is judged.
std::vector<RegionScore> ScoreRegions(const std::vector<TransferredRegion>& transferred,
                                      const std::vector<TruthRegion>& truth);

/// The mean Jaccard over the regions the truth shows; 0 when it shows none.
double MeanJaccard(const std::vector<RegionScore>& regions);

/// The true rectangles of a prepared model's grasp regions when no rendered region mask exists
/// (a BOP dataset, real or synthetic): the regions carried into the image by the true pose with
/// the estimate's own rule (TransferGraspRegions), claiming only the object's visible pixels
/// (`visible_mask`, width * height, non-zero = the object), without the fallback for a region
/// without support; a region that claims fewer than `min_truth_pixels` pixels is hidden.
std::vector<TruthRegion> TruthRegionsFromPose(const PreparedModel& model,
                                              const Eigen::Isometry3d& X_CO_true,
                                              const RgbdFrame& frame,
                                              const std::vector<std::uint16_t>& visible_mask,
                                              const RegionTransferOptions& options,
                                              int min_truth_pixels);

/// A registration scored against the truth.
struct DetectionScore {
  PoseError error;                   ///< meaningful when the registration's status is kOk
  bool pose_success = false;         ///< status ok and ADD-S under 0.1 x diameter
  bool strict_pose_success = false;  ///< status ok, 5 degrees and 1 cm (PoseError::strict_pass)
  std::vector<RegionScore> regions;  ///< empty unless the status is kOk
  /// MeanJaccard of `regions` (0 for a failed registration, and when the truth shows no region).
  double pose_jaccard = 0.0;
};
/// `detection` of `model` (its registration and transferred regions) against the true pose
/// X_CO_true and the true region rectangles `truth` (one per region of the model).
DetectionScore ScoreDetection(const Detection& detection, const PreparedModel& model,
                              const Eigen::Isometry3d& X_CO_true,
                              const std::vector<TruthRegion>& truth);

}  // namespace meshgrasp
