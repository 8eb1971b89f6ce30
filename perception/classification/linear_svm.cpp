#include "perception/classification/linear_svm.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <string>

#include "perception/classification/linear_svm_internal.h"
#include "perception/core/error.h"

namespace meshgrasp {

void LinearSvmOptions::Validate() const {
  if (!(c > 0.0)) {
    throw InputError("", "LinearSvmOptions.c", "must be positive, got " + std::to_string(c));
  }
  if (max_iterations < 1) {
    throw InputError("", "LinearSvmOptions.max_iterations",
                     "at least 1, got " + std::to_string(max_iterations));
  }
  if (!(epsilon > 0.0)) {
    throw InputError("", "LinearSvmOptions.epsilon",
                     "must be positive, got " + std::to_string(epsilon));
  }
}

void FeatureMatrix::AppendRow(const std::vector<float>& row) {
  if (rows == 0) columns = static_cast<int>(row.size());
  MESHGRASP_DEMAND(static_cast<int>(row.size()) == columns);
  values.insert(values.end(), row.begin(), row.end());
  ++rows;
}

double LinearSvm::Score(const std::vector<float>& x) const {
  MESHGRASP_DEMAND(x.size() == weights.size());
  const int n = static_cast<int>(x.size());
  const cv::Mat w(1, n, CV_32F, const_cast<float*>(weights.data()));
  const cv::Mat v(1, n, CV_32F, const_cast<float*>(x.data()));
  return w.dot(v) - rho;
}

LinearSvm TrainLinearSvm(const FeatureMatrix& features, const std::vector<bool>& positive,
                         const LinearSvmOptions& options) {
  MESHGRASP_DEMAND(static_cast<int>(positive.size()) == features.rows && features.rows > 0);
  const cv::Mat samples(features.rows, features.columns, CV_32F,
                        const_cast<float*>(features.values.data()));
  cv::Mat labels(features.rows, 1, CV_32S);
  int positives = 0;
  for (int i = 0; i < features.rows; ++i) {
    labels.at<int>(i) = positive[i] ? 1 : -1;
    positives += positive[i];
  }
  MESHGRASP_DEMAND(positives > 0 && positives < features.rows);
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::LINEAR);
  svm->setC(options.c);
  if (options.balance_classes) {
    // Weights in the order of the sorted labels (-1, +1): each side's total weight is equal.
    const int negatives = features.rows - positives;
    cv::Mat weights = (cv::Mat_<double>(2, 1) << 0.5 * features.rows / negatives,
                       0.5 * features.rows / positives);
    svm->setClassWeights(weights);
  }
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        options.max_iterations, options.epsilon));
  svm->train(samples, cv::ml::ROW_SAMPLE, labels);
  return internal::ToLinearSvm(*svm);
}

namespace internal {

LinearSvm ToLinearSvm(const cv::ml::SVM& svm) {
  const cv::Mat support = svm.getSupportVectors();  // compressed: one row for a linear SVM
  cv::Mat alpha, index;
  const double rho = svm.getDecisionFunction(0, alpha, index);
  alpha.convertTo(alpha, CV_64F);
  cv::Mat w = cv::Mat::zeros(1, support.cols, CV_64F);
  for (int k = 0; k < static_cast<int>(index.total()); ++k) {
    cv::Mat row;
    support.row(index.at<int>(k)).convertTo(row, CV_64F);
    w += alpha.at<double>(k) * row;
  }
  const double norm_squared = w.dot(w);
  MESHGRASP_DEMAND(norm_squared > 0.0);
  cv::Mat probe;
  w.convertTo(probe, CV_32F);
  probe *=
      static_cast<float>(2.0 * (std::abs(rho) + 1.0) / norm_squared);  // w.x - rho >= |rho| + 2
  cv::Mat raw, label;
  svm.predict(probe, raw, cv::ml::StatModel::RAW_OUTPUT);
  svm.predict(probe, label);
  cv::Mat probe64;
  probe.convertTo(probe64, CV_64F);
  const double mine = w.dot(probe64) - rho;
  MESHGRASP_DEMAND(std::abs(std::abs(mine) - std::abs(raw.at<float>(0))) <=
                   1e-3 * (1.0 + std::abs(mine)));
  const double orientation = label.at<float>(0) > 0 ? 1.0 : -1.0;
  const cv::Mat oriented = orientation * w;
  cv::Mat weights;
  oriented.convertTo(weights, CV_32F);
  LinearSvm linear;
  linear.weights.assign(weights.ptr<float>(), weights.ptr<float>() + weights.cols);
  linear.rho = orientation * rho;
  return linear;
}

}  // namespace internal
}  // namespace meshgrasp
