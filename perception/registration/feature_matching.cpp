#include "perception/registration/feature_matching.h"

#include <algorithm>

namespace meshgrasp {

Eigen::MatrixXf NormalisedFeatures(const std::vector<FpfhDescriptor>& features) {
  Eigen::MatrixXf matrix(33, static_cast<Eigen::Index>(features.size()));
  for (size_t i = 0; i < features.size(); ++i) {
    const float norm = features[i].norm();
    matrix.col(static_cast<Eigen::Index>(i)) =
        norm > 0.0f ? Eigen::VectorXf(features[i] / norm) : Eigen::VectorXf::Zero(33);
  }
  return matrix;
}

std::vector<FeaturePair> MatchFeatures(const std::vector<FpfhDescriptor>& model_features,
                                       const std::vector<FpfhDescriptor>& scene_features,
                                       double sim) {
  const Eigen::MatrixXf model_n = NormalisedFeatures(model_features);  // 33 x model
  const Eigen::MatrixXf scene_n = NormalisedFeatures(scene_features);
  constexpr Eigen::Index kBlock = 32;
  std::vector<FeaturePair> pairs;
  Eigen::MatrixXf similarity;
  for (Eigen::Index first = 0; first < scene_n.cols(); first += kBlock) {
    const Eigen::Index count = std::min(kBlock, scene_n.cols() - first);
    similarity.noalias() = model_n.transpose() * scene_n.middleCols(first, count);
    for (Eigen::Index c = 0; c < count; ++c) {
      Eigen::Index m = 0;
      const float best = similarity.col(c).maxCoeff(&m);
      if (best > sim) pairs.push_back({static_cast<int>(m), static_cast<int>(first + c)});
    }
  }
  return pairs;
}

}  // namespace meshgrasp
