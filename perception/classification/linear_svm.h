#pragma once
// A linear SVM (Cortes and Vapnik 1995) as its decision function: score = weights . x - rho,
// positive on its class's side. Trained with OpenCV's C-SVC and a linear kernel, whose model is
// then reduced to its weight vector; OpenCV's ml::SVM stays inside the .cpp files.

#include <vector>

namespace meshgrasp {

struct LinearSvmOptions {
  double c = 0.1;             ///< soft-margin weight C, > 0
  int max_iterations = 2000;  ///< the solver's most iterations, >= 1
  double epsilon = 1e-4;      ///< the solver's tolerance, > 0
  /// true: positives and negatives are weighted so that both sides count equally.
  bool balance_classes = false;

  /// Throws InputError naming the field and its value.
  void Validate() const;
};

/// Feature rows of equal length, row-major.
struct FeatureMatrix {
  int rows = 0;
  int columns = 0;
  std::vector<float> values;  ///< rows * columns

  /// Appends a row; every row must have the first row's length.
  void AppendRow(const std::vector<float>& row);
};

struct LinearSvm {
  std::vector<float> weights;
  double rho = 0.0;

  /// weights . x - rho, for `x` of weights.size() values.
  double Score(const std::vector<float>& x) const;
};

/// Trains a linear SVM that scores the rows marked in `positive` (one flag per row) above 0 and
/// the others below. Both sides need at least one row (an internal invariant: callers check it).
LinearSvm TrainLinearSvm(const FeatureMatrix& features, const std::vector<bool>& positive,
                         const LinearSvmOptions& options);

}  // namespace meshgrasp
