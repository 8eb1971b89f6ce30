#include "grasp/grasp_planner.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "perception/core/error.h"
#include "sim/physics/mass_properties.h"

namespace meshgrasp::grasp {
namespace {

// A frame's symmetric copies: the frame carried by each rotation of the object's symmetry (about
// its axis in `continuous_steps` steps, or the listed rotations), with the turn in degrees, the
// identity first. Copies that repeat a frame already listed (same pad centre and approach, and
// the same closing line: a parallel jaw closes both ways) are left out.
struct FrameCopy {
  Eigen::Isometry3d X_OG;
  int frame = -1;
  double turn_deg = 0.0;
};
std::vector<FrameCopy> SymmetricFrames(const ObjectModel& model, int continuous_steps) {
  std::vector<std::pair<Eigen::Matrix3d, double>> turns = {{Eigen::Matrix3d::Identity(), 0.0}};
  const Symmetry& symmetry = model.symmetry;
  if (symmetry.type == Symmetry::Type::kContinuous) {
    for (int k = 1; k < continuous_steps; ++k) {
      const double angle = 2.0 * M_PI * k / continuous_steps;
      turns.emplace_back(Eigen::AngleAxisd(angle, symmetry.axis_O).toRotationMatrix(),
                         angle * 180.0 / M_PI);
    }
    if (symmetry.flip) {  // each turn also end for end
      const Eigen::Matrix3d flip = symmetry.FlipRotation();
      const size_t unflipped = turns.size();
      for (size_t k = 0; k < unflipped; ++k) {
        turns.emplace_back(turns[k].first * flip,
                           Eigen::AngleAxisd(turns[k].first * flip).angle() * 180.0 / M_PI);
      }
    }
  } else if (symmetry.type == Symmetry::Type::kDiscrete) {
    for (const Eigen::Matrix3d& R : symmetry.rotations) {
      turns.emplace_back(R, Eigen::AngleAxisd(R).angle() * 180.0 / M_PI);
    }
  }
  std::vector<FrameCopy> copies;
  const auto repeats = [&](const Eigen::Isometry3d& X_OG) {
    for (const FrameCopy& other : copies) {
      if ((other.X_OG.translation() - X_OG.translation()).norm() < 1e-3 &&
          other.X_OG.linear().col(2).dot(X_OG.linear().col(2)) > 0.9999 &&
          std::abs(other.X_OG.linear().col(1).dot(X_OG.linear().col(1))) > 0.9999) {
        return true;
      }
    }
    return false;
  };
  for (const auto& [R, turn_deg] : turns) {
    Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
    S.linear() = R;
    S.translation() = symmetry.point_O - R * symmetry.point_O;
    for (size_t f = 0; f < model.grasp_frames.size(); ++f) {
      const Eigen::Isometry3d X_OG = S * model.grasp_frames[f].X_OG();
      if (!repeats(X_OG)) copies.push_back({X_OG, static_cast<int>(f), turn_deg});
    }
  }
  return copies;
}

}  // namespace

void GraspPlannerOptions::Validate() const {
  const auto require = [](bool ok, const char* field) {
    if (!ok) throw InputError("", std::string("GraspPlannerOptions.") + field, "out of range");
  };
  require(std::isfinite(pregrasp_distance_m) && pregrasp_distance_m >= 0.0, "pregrasp_distance_m");
  require(std::isfinite(table_clearance_m) && table_clearance_m >= 0.0, "table_clearance_m");
  require(std::isfinite(obstacle_inflation_m) && obstacle_inflation_m >= 0.0,
          "obstacle_inflation_m");
  require(max_obstacle_points >= 0, "max_obstacle_points");
  require(symmetry_steps >= 1 && symmetry_steps <= 360, "symmetry_steps");
  require(std::isfinite(approach_down_weight), "approach_down_weight");
  require(std::isfinite(camera_side_weight), "camera_side_weight");
  require(std::isfinite(torsion_weight) && torsion_weight >= 0.0, "torsion_weight");
}

const GraspCandidate* GraspPlan::best() const {
  if (candidates.empty() || !candidates.front().rejected.empty()) return nullptr;
  return &candidates.front();
}

GraspPlan PlanGrasp(const ObjectModel& model, const Eigen::Isometry3d& X_WO,
                    const GraspScene& scene, const GripperGeometry& gripper,
                    const GraspPlannerOptions& options) {
  options.Validate();
  MESHGRASP_DEMAND(X_WO.matrix().allFinite());
  GraspPlan plan;
  const Eigen::Vector3d p_WCoM = X_WO * sim::ComputeMeshMassProperties(model.mesh).p_OC;
  const Eigen::Vector3d view_W = (X_WO.translation() - scene.camera_position_W).normalized();
  for (const FrameCopy& copy : SymmetricFrames(model, options.symmetry_steps)) {
    const GraspFrame& frame = model.grasp_frames[copy.frame];
    GraspCandidate candidate;
    candidate.frame = copy.frame;
    candidate.symmetry_turn_deg = copy.turn_deg;
    candidate.name = frame.name;
    if (copy.turn_deg != 0.0) {
      candidate.name += "@" + std::to_string(static_cast<int>(std::lround(copy.turn_deg)));
    }
    candidate.X_WG = X_WO * copy.X_OG;
    candidate.opening_m = frame.opening_width_m;
    const Eigen::Vector3d approach_W = candidate.X_WG.linear().col(2);
    const Eigen::Vector3d lever_W = p_WCoM - candidate.X_WG.translation();
    candidate.torsion_lever_m =
        std::abs(lever_W.cross(-Eigen::Vector3d::UnitZ()).dot(candidate.X_WG.linear().col(1)));
    candidate.score = options.approach_down_weight * -approach_W.z() +
                      options.camera_side_weight * approach_W.dot(view_W) -
                      options.torsion_weight * candidate.torsion_lever_m / 0.1;
    if (frame.opening_width_m > gripper.max_opening_m) {
      candidate.rejected = "the gripper cannot open that wide";
      plan.candidates.push_back(candidate);
      continue;
    }
    const std::vector<GripperBox> boxes =
        SweptGripperBoxes(gripper, frame.opening_width_m, options.pregrasp_distance_m);
    candidate.lowest_z_m = std::numeric_limits<double>::infinity();
    for (const GripperBox& box : boxes) {
      for (int corner = 0; corner < 8; ++corner) {
        candidate.lowest_z_m =
            std::min(candidate.lowest_z_m, (candidate.X_WG * box.Corner(corner)).z());
      }
    }
    const Eigen::Isometry3d X_GW = candidate.X_WG.inverse();
    for (const Eigen::Vector3d& p_W : scene.seen_points_W) {
      const Eigen::Vector3d p_G = X_GW * p_W;
      for (const GripperBox& box : boxes) {
        if (box.Contains(p_G, options.obstacle_inflation_m)) {
          ++candidate.obstacle_points;
          break;
        }
      }
    }
    if (candidate.lowest_z_m < scene.table_top_z_m + options.table_clearance_m) {
      candidate.rejected = "the approach would hit the table";
    } else if (candidate.obstacle_points > options.max_obstacle_points) {
      candidate.rejected = "the open gripper would sweep through seen points";
    }
    plan.candidates.push_back(candidate);
  }
  std::stable_sort(plan.candidates.begin(), plan.candidates.end(),
                   [](const GraspCandidate& a, const GraspCandidate& b) {
                     if (a.rejected.empty() != b.rejected.empty()) return a.rejected.empty();
                     return a.score > b.score;
                   });
  return plan;
}

}  // namespace meshgrasp::grasp
