#include "perception/evaluation/detection_scoring.h"

#include "perception/core/error.h"

namespace meshgrasp {

ObjectSegment FindObjectSegment(const SegmentationResult& segmentation, const RgbdFrame& frame,
                                const std::vector<std::uint16_t>& labels, std::uint16_t label,
                                double min_object_fraction) {
  MESHGRASP_DEMAND(labels.size() == frame.depth_m.size());
  ObjectSegment found;
  int best_count = 0;
  for (size_t s = 0; s < segmentation.segments.size(); ++s) {
    const Segment& segment = segmentation.segments[s];
    MESHGRASP_DEMAND(segment.mask.size() == labels.size());
    int count = 0;
    for (size_t i = 0; i < segment.mask.size(); ++i) {
      count += segment.mask[i] && labels[i] == label && IsValidDepth(frame.depth_m[i]);
    }
    if (count > best_count) {
      best_count = count;
      found.segment = static_cast<int>(s);
    }
  }
  if (found.segment < 0) return found;
  const Segment& segment = segmentation.segments[found.segment];
  found.pixels = segment.pixel_count;
  found.purity =
      segment.pixel_count > 0 ? static_cast<double>(best_count) / segment.pixel_count : 0.0;
  found.segmented = found.purity >= min_object_fraction;
  return found;
}

std::vector<RegionScore> ScoreRegions(const std::vector<TransferredRegion>& transferred,
                                      const std::vector<TruthRegion>& truth) {
  MESHGRASP_DEMAND(transferred.size() == truth.size());
  std::vector<RegionScore> scores;
  for (size_t r = 0; r < transferred.size(); ++r) {
    RegionScore score;
    score.region = transferred[r].region;
    score.predicted = transferred[r].rect;
    score.predicted_hidden = transferred[r].hidden;
    score.truth = truth[r].rect;
    score.truth_hidden = truth[r].hidden;
    score.jaccard = score.truth_hidden ? 0.0 : Jaccard(score.predicted, score.truth);
    scores.push_back(score);
  }
  return scores;
}

double MeanJaccard(const std::vector<RegionScore>& regions) {
  double sum = 0.0;
  int scored = 0;
  for (const RegionScore& r : regions) {
    if (r.truth_hidden) continue;
    sum += r.jaccard;
    ++scored;
  }
  return scored > 0 ? sum / scored : 0.0;
}

std::vector<TruthRegion> TruthRegionsFromPose(const PreparedModel& model,
                                              const Eigen::Isometry3d& X_CO_true,
                                              const RgbdFrame& frame,
                                              const std::vector<std::uint16_t>& visible_mask,
                                              const RegionTransferOptions& options,
                                              int min_truth_pixels) {
  MESHGRASP_DEMAND(visible_mask.size() == frame.depth_m.size());
  RegionTransferOptions truth_rule = options;
  truth_rule.rule = RegionTransferOptions::Rule::kSceneSupport;
  truth_rule.visible_fallback = false;  // a region the object's pixels do not show is hidden
  truth_rule.min_scene_pixels = min_truth_pixels;
  std::vector<std::uint8_t> mask(visible_mask.size());
  for (size_t i = 0; i < mask.size(); ++i) mask[i] = visible_mask[i] != 0;
  const std::vector<TransferredRegion> transferred =
      TransferGraspRegions(model.regions, X_CO_true, frame, mask, truth_rule);
  std::vector<TruthRegion> truth(transferred.size());
  for (size_t r = 0; r < truth.size(); ++r) {
    truth[r].hidden = transferred[r].hidden;
    if (!truth[r].hidden) truth[r].rect = transferred[r].rect;
  }
  return truth;
}

DetectionScore ScoreDetection(const Detection& detection, const PreparedModel& model,
                              const Eigen::Isometry3d& X_CO_true,
                              const std::vector<TruthRegion>& truth) {
  DetectionScore score;
  if (detection.registration.status != RegistrationStatus::kOk) return score;
  score.error =
      ComputePoseError(*model.model, model.error_points_O, detection.registration.X_CM, X_CO_true);
  score.pose_success = score.error.add_s_pass;
  score.strict_pose_success = score.error.strict_pass;
  score.regions = ScoreRegions(detection.regions, truth);
  score.pose_jaccard = MeanJaccard(score.regions);
  return score;
}

}  // namespace meshgrasp
