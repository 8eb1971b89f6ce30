#pragma once
// OpenCV's trained SVM as a LinearSvm, for linear_svm.cpp (training) and classifier_model_file.cpp
// (format 2 model files held OpenCV's SVM objects). OpenCV types are allowed here because only
// .cpp files of meshgrasp_classification include this header (STYLE habit 7).

#include <opencv2/ml.hpp>

#include "perception/classification/linear_svm.h"

namespace meshgrasp::internal {

/// The decision function of a trained linear OpenCV SVM, oriented so that a positive score is the
/// label +1. OpenCV's raw output is sum(alpha_k sv_k . x) - rho with its sign tied to the order it
/// met the labels in; the orientation is read from its own prediction of a point far on the
/// positive side of the hyperplane, and the magnitude checked against its raw output.
LinearSvm ToLinearSvm(const cv::ml::SVM& svm);

}  // namespace meshgrasp::internal
