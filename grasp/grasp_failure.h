#pragma once
// Why a trial's grasp failed, from perception (the target not found, misclassified, not
// registered) through the planner (no executable frame) to the simulated execution (the approach
// hit something, the fingers closed on nothing, the object slipped out).

#include "perception/registration/registration.h"

namespace meshgrasp::grasp {

enum class GraspFailure {
  kNone,               ///< the grasp succeeded (or has not failed yet)
  kNotSegmented,       ///< no segment is mostly the target's (TrialOptions::min_target_fraction)
  kMisclassified,      ///< the decided class is not the target's
  kNeedsNewViewpoint,  ///< the registration found no pose (RegistrationStatus::kNeedsNewViewpoint)
  kTooFewPoints,       ///< the registration had too few points (RegistrationStatus::kTooFewPoints)
  kDiverged,           ///< the registration's estimate diverged (RegistrationStatus::kDiverged)
  kNoFeasibleGrasp,    ///< the planner discarded every grasp frame
  kCollisionOnApproach,  ///< the approach hit the table or another object, or pushed the target
  kMissed,               ///< closed without holding the object between both fingers
  kSlipped,              ///< held after closing, then lost
};

/// The records' spelling: "" for kNone, "not_segmented", "misclassified", the registration
/// status's own ("needs_new_viewpoint", "too_few_points", "diverged"), "no_feasible_grasp",
/// "collision_on_approach", "missed", "slipped".
const char* ToString(GraspFailure failure);

/// The failure of a grasp that a registration with `status` (not kOk) leaves without a pose.
GraspFailure RegistrationFailure(RegistrationStatus status);

}  // namespace meshgrasp::grasp
