#include "perception/registration/alignment_score.h"

#include <cmath>

#include "perception/registration/rigid_transform.h"

namespace meshgrasp {

AlignmentScore ScoreAlignment(const CloudKdTree& model_tree_M, const PointCloud& scene_C,
                              const Eigen::Isometry3d& X_CM, double inlier_distance_m) {
  AlignmentScore score;
  if (!IsFinite(X_CM)) return score;
  const Eigen::Isometry3d X_MC = X_CM.inverse();
  const double inlier_squared = inlier_distance_m * inlier_distance_m;
  double squared_sum = 0.0;
  int index = -1;
  double squared_distance = 0.0;
  for (const Eigen::Vector3d& p_C : scene_C.points) {
    if (!p_C.allFinite()) continue;
    ++score.scored_points;
    if (!model_tree_M.Nearest(X_MC * p_C, &index, &squared_distance)) continue;
    if (squared_distance <= inlier_squared) {
      ++score.inliers;
      squared_sum += squared_distance;
    }
  }
  if (score.scored_points > 0) {
    score.fitness = static_cast<double>(score.inliers) / score.scored_points;
  }
  if (score.inliers > 0) score.inlier_rmse_m = std::sqrt(squared_sum / score.inliers);
  return score;
}

void ScoreAlignment(const PointCloud& model_M, const PointCloud& scene_C,
                    const Eigen::Isometry3d& X_CM, double inlier_distance_m, double* fitness,
                    double* rmse) {
  const AlignmentScore score =
      ScoreAlignment(CloudKdTree(model_M), scene_C, X_CM, inlier_distance_m);
  *fitness = score.fitness;
  *rmse = score.inlier_rmse_m;
}

FreeSpaceCounts CountFreeSpace(const RgbdFrame& frame, const PointCloud& model_M,
                               const std::vector<int>& indices, const Eigen::Isometry3d& X_CM,
                               double free_space_m) {
  const CameraIntrinsics& K = frame.intrinsics;
  FreeSpaceCounts counts;
  for (int i : indices) {
    const Eigen::Vector3d p = X_CM * model_M.points[i];
    if (!(p.z() > 0.0)) continue;
    if (model_M.HasNormals() && (X_CM.linear() * model_M.normals[i]).dot(-p) <= 0.0) {
      continue;  // faces away
    }
    const Eigen::Vector2d uv = K.Project(p);
    const long u = std::lround(uv.x()), v = std::lround(uv.y());
    if (u < 0 || v < 0 || u >= K.width_px || v >= K.height_px) continue;
    const float z = frame.Depth(static_cast<int>(u), static_cast<int>(v));
    if (!IsValidDepth(z)) continue;
    const double behind = z - p.z();
    if (behind > free_space_m) {
      ++counts.violated;
    } else if (behind >= -free_space_m) {
      ++counts.supported;
    }
  }
  return counts;
}

}  // namespace meshgrasp
