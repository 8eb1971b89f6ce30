#include "perception/registration/fast_starts.h"

#include <algorithm>
#include <cmath>

#include "perception/registration/rigid_transform.h"

namespace meshgrasp {

StartSet MakeStarts(const FastProblem& problem, const SampledHypotheses& sampled,
                    const CentroidSphere& model_sphere) {
  const FastRansacOptions& options = problem.options;
  const PointCloud& scene = problem.scene_C;
  StartSet starts;
  for (const ScoredHypothesis& scored : sampled.top) {
    starts.first.push_back({scored.hypothesis, false});
  }
  if (options.point_to_plane_too) {
    for (const ScoredHypothesis& scored : sampled.top) {
      starts.first.push_back({scored.hypothesis, true});
    }
  }
  starts.support = std::max(3, sampled.best.also_inliers);
  if (!options.centroid_start) return starts;
  const Eigen::Vector3d& model_centroid = model_sphere.centroid;
  Eigen::Vector3d scene_centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : scene.points) scene_centroid += p;
  scene_centroid /= static_cast<double>(std::max<size_t>(1, scene.size()));
  Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
  X_CM.translation() = scene_centroid - model_centroid;
  starts.first.push_back({{X_CM, starts.support}, true});
  const double radius = model_sphere.radius_m;
  const Eigen::Vector3d ray = scene_centroid.normalized();
  for (int k = 1; k <= options.centroid_depth_starts && ray.allFinite(); ++k) {
    Eigen::Isometry3d X_deeper = X_CM;
    X_deeper.translation() += ray * (radius * k / options.centroid_depth_starts);
    starts.deeper.push_back({{X_deeper, starts.support}, true});
  }
  return starts;
}

const std::vector<Eigen::Matrix3d>& TurnSet() {
  static const std::vector<Eigen::Matrix3d> turns = [] {
    std::vector<Eigen::Matrix3d> out;
    const auto add = [&](const Eigen::Matrix3d& R) {
      for (const Eigen::Matrix3d& other : out) {
        if ((other - R).cwiseAbs().maxCoeff() < 1e-6) return;
      }
      out.push_back(R);
    };
    const Eigen::Matrix3d flip =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    // Cube group: any z direction (six), then four quarter-turns about it.
    const Eigen::Matrix3d to_z[6] = {
        Eigen::Matrix3d::Identity(),
        flip,
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
        Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
        Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix()};
    for (const Eigen::Matrix3d& base : to_z) {
      for (int k = 0; k < 4; ++k) {
        add(base * Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix());
      }
    }
    for (int k = 0; k < 4; ++k) {
      const Eigen::Matrix3d eighth =
          Eigen::AngleAxisd(M_PI / 4 + k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      add(eighth);
      add(flip * eighth);
    }
    out.erase(out.begin());  // identity: the pose itself
    return out;
  }();
  return turns;
}

Eigen::Isometry3d SettleOnProbe(const FastProblem& problem, const HypothesisJudge& judge,
                                Eigen::Isometry3d X_CM) {
  const FastRansacOptions& options = problem.options;
  const std::vector<int>& probe = judge.probe();
  // Every third probe point is enough to settle a translation.
  constexpr size_t kSettleStride = 3;
  std::vector<Eigen::Vector3d> from, to;
  const double reach_squared = 9.0 * options.mad * options.mad;
  for (int step = 0; step < options.turn_settle_steps; ++step) {
    const Eigen::Isometry3d X_MC = X_CM.inverse();
    from.clear();
    to.clear();
    int index = 0;
    double squared = 0.0;
    for (size_t k = 0; k < probe.size(); k += kSettleStride) {
      const Eigen::Vector3d& p = problem.scene_C.points[probe[k]];
      if (problem.model_tree_M.Nearest(X_MC * p, &index, &squared) && squared < reach_squared) {
        from.push_back(problem.model_M.points[index]);
        to.push_back(p);
      }
    }
    if (from.size() < 3) break;
    const Eigen::Isometry3d next = EstimateRigidTransform(from, to);
    if (!IsFinite(next)) break;
    const Eigen::Isometry3d step_motion = next * X_CM.inverse();
    X_CM = next;
    if (step_motion.translation().norm() < 0.1 * options.mad &&
        Eigen::AngleAxisd(step_motion.linear()).angle() < 0.01) {
      break;  // settled
    }
  }
  return X_CM;
}

bool MapsModelOntoItself(const FastProblem& problem, const Eigen::Isometry3d& T_M) {
  // On the dense surface when there is one (samples about 2 mm apart), else on the voxel cloud
  // (its points up to half a voxel's diagonal from the surface); the turns are about the model
  // cloud's centroid, which sits a millimetre or two from the shape's centre.
  const bool dense = problem.surface != nullptr;
  const CloudKdTree& tree = dense ? problem.surface->tree : problem.model_tree_M;
  const double tolerance_m = dense ? 0.004 : 0.006;
  constexpr size_t kChecked = 64;
  const std::vector<Eigen::Vector3d>& points = problem.model_M.points;
  const size_t stride = std::max<size_t>(1, points.size() / kChecked);
  int index = 0;
  double squared = 0.0;
  for (size_t i = 0; i < points.size(); i += stride) {
    if (!tree.Nearest(T_M * points[i], &index, &squared) || squared > tolerance_m * tolerance_m) {
      return false;
    }
  }
  return !points.empty();
}

std::vector<Start> TurnedStarts(const FastProblem& problem, const HypothesisJudge& judge,
                                const Eigen::Isometry3d& X_CM,
                                const Eigen::Vector3d& model_centroid_M, int support) {
  std::vector<ScoredHypothesis> turned;
  for (const Eigen::Matrix3d& R : TurnSet()) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = model_centroid_M - R * model_centroid_M;
    // A turn the shape maps onto itself (a bottle about its axis, a can end for end) is the
    // pose again, not a hypothesis: it would take a slot from one that differs.
    if (MapsModelOntoItself(problem, T)) continue;
    const Eigen::Isometry3d X_turned = SettleOnProbe(problem, judge, X_CM * T);
    turned.push_back(
        {{X_turned, support}, judge.ProbeScore(X_turned, judge.ProbeFitness(X_turned))});
  }
  std::stable_sort(
      turned.begin(), turned.end(),
      [](const ScoredHypothesis& a, const ScoredHypothesis& b) { return a.score > b.score; });
  std::vector<Start> starts;
  const int count = std::min<int>(problem.options.turned_hypotheses, turned.size());
  for (int k = 0; k < count; ++k) {
    starts.push_back({turned[k].hypothesis, problem.options.point_to_plane_too});
  }
  return starts;
}

}  // namespace meshgrasp
