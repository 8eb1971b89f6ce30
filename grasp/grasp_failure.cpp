#include "grasp/grasp_failure.h"

#include "perception/core/error.h"

namespace meshgrasp::grasp {

const char* ToString(GraspFailure failure) {
  switch (failure) {
    case GraspFailure::kNone:
      return "";
    case GraspFailure::kNotSegmented:
      return "not_segmented";
    case GraspFailure::kMisclassified:
      return "misclassified";
    case GraspFailure::kNeedsNewViewpoint:
      return ToString(RegistrationStatus::kNeedsNewViewpoint);
    case GraspFailure::kTooFewPoints:
      return ToString(RegistrationStatus::kTooFewPoints);
    case GraspFailure::kDiverged:
      return ToString(RegistrationStatus::kDiverged);
    case GraspFailure::kNoFeasibleGrasp:
      return "no_feasible_grasp";
    case GraspFailure::kCollisionOnApproach:
      return "collision_on_approach";
    case GraspFailure::kMissed:
      return "missed";
    case GraspFailure::kSlipped:
      return "slipped";
  }
  return "unknown";
}

GraspFailure RegistrationFailure(RegistrationStatus status) {
  MESHGRASP_DEMAND(status != RegistrationStatus::kOk);
  switch (status) {
    case RegistrationStatus::kNeedsNewViewpoint:
      return GraspFailure::kNeedsNewViewpoint;
    case RegistrationStatus::kTooFewPoints:
      return GraspFailure::kTooFewPoints;
    case RegistrationStatus::kDiverged:
      return GraspFailure::kDiverged;
    case RegistrationStatus::kOk:
      break;
  }
  return GraspFailure::kNone;
}

}  // namespace meshgrasp::grasp
