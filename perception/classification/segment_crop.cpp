#include "perception/classification/segment_crop.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/core/error.h"

namespace meshgrasp {

BoxSize SegmentBoxSize(const CameraIntrinsics& intrinsics, int w_px, int h_px, double distance_m) {
  return {w_px * distance_m / intrinsics.fx_px, h_px * distance_m / intrinsics.fy_px};
}

std::vector<std::uint8_t> CropSegment(const RgbdFrame& frame, int x, int y, int w, int h) {
  const int width = frame.width(), height = frame.height();
  const cv::Rect box =
      cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
  MESHGRASP_DEMAND(box.area() > 0);
  const cv::Mat rgb(height, width, CV_8UC3, const_cast<std::uint8_t*>(frame.color_rgb.data()));
  cv::Mat gray;
  cv::cvtColor(rgb(box), gray, cv::COLOR_RGB2GRAY);
  cv::Mat resized;
  const bool shrink = box.width > kCropSize || box.height > kCropSize;
  cv::resize(gray, resized, cv::Size(kCropSize, kCropSize), 0, 0,
             shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return std::vector<std::uint8_t>(resized.data, resized.data + resized.total());
}

std::vector<std::uint8_t> CropSegmentDepth(const RgbdFrame& frame, int x, int y, int w, int h,
                                           double reference_m) {
  const int width = frame.width(), height = frame.height();
  const cv::Rect box =
      cv::Rect(x, y, std::max(1, w), std::max(1, h)) & cv::Rect(0, 0, width, height);
  MESHGRASP_DEMAND(box.area() > 0);
  cv::Mat relief(box.height, box.width, CV_8UC1);
  for (int v = 0; v < box.height; ++v) {
    for (int u = 0; u < box.width; ++u) {
      const float z = frame.Depth(box.x + u, box.y + v);
      relief.at<std::uint8_t>(v, u) = IsValidDepth(z)
                                          ? static_cast<std::uint8_t>(std::clamp(
                                                128.0 + (reference_m - z) * 1270.0, 1.0, 255.0))
                                          : 0;
    }
  }
  cv::Mat resized;
  // Nearest neighbour: averaging would blend missing depth (0) into the relief.
  cv::resize(relief, resized, cv::Size(kCropSize, kCropSize), 0, 0, cv::INTER_NEAREST);
  return std::vector<std::uint8_t>(resized.data, resized.data + resized.total());
}

void CropSegmentContext(const RgbdFrame& frame, int x, int y, int w, int h, double reference_m,
                        std::vector<std::uint8_t>* gray, std::vector<std::uint8_t>* depth) {
  const int margin = static_cast<int>(std::lround(kContextMargin * std::max(w, h)));
  const cv::Rect box =
      cv::Rect(x - margin, y - margin, std::max(1, w) + 2 * margin, std::max(1, h) + 2 * margin) &
      cv::Rect(0, 0, frame.width(), frame.height());
  const auto shrink = [](const std::vector<std::uint8_t>& crop, int interpolation) {
    const cv::Mat image(kCropSize, kCropSize, CV_8UC1, const_cast<std::uint8_t*>(crop.data()));
    cv::Mat small;
    cv::resize(image, small, cv::Size(kContextSize, kContextSize), 0, 0, interpolation);
    return std::vector<std::uint8_t>(small.data, small.data + small.total());
  };
  // Through the 64 x 64 crops, so the context is made exactly as the crops are.
  *gray = shrink(CropSegment(frame, box.x, box.y, box.width, box.height), cv::INTER_AREA);
  *depth = shrink(CropSegmentDepth(frame, box.x, box.y, box.width, box.height, reference_m),
                  cv::INTER_NEAREST);
}

LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, int x, int y, int w, int h,
                             double distance_m) {
  LabelledCrop crop;
  crop.gray = CropSegment(frame, x, y, w, h);
  crop.depth = CropSegmentDepth(frame, x, y, w, h, distance_m);
  CropSegmentContext(frame, x, y, w, h, distance_m, &crop.context_gray, &crop.context_depth);
  const BoxSize size = SegmentBoxSize(frame.intrinsics, w, h, distance_m);
  crop.width_m = size.width_m;
  crop.height_m = size.height_m;
  crop.at_border = x <= 0 || y <= 0 || x + w >= frame.width() || y + h >= frame.height();
  return crop;
}

std::array<double, 3> SegmentExtents(const RgbdFrame& frame,
                                     const std::vector<std::uint8_t>& box_mask, int x, int y, int w,
                                     int h) {
  MESHGRASP_DEMAND(w >= 1 && h >= 1 && box_mask.size() == static_cast<size_t>(w) * h);
  MESHGRASP_DEMAND(x >= 0 && y >= 0 && x + w <= frame.width() && y + h <= frame.height());
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      if (!box_mask[static_cast<size_t>(v) * w + u]) continue;
      const float z = frame.Depth(x + u, y + v);
      if (!IsValidDepth(z)) continue;
      points.push_back(frame.intrinsics.BackProject(x + u, y + v, z));
      sum += points.back();
    }
  }
  if (points.size() < 10) return {0.0, 0.0, 0.0};
  const Eigen::Vector3d mean = sum / static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  std::array<double, 3> extents{};
  std::vector<double> along(points.size());
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d axis = solver.eigenvectors().col(2 - a);  // largest eigenvalue first
    for (size_t i = 0; i < points.size(); ++i) along[i] = axis.dot(points[i]);
    const size_t low = static_cast<size_t>(0.02 * (points.size() - 1));
    const size_t high = static_cast<size_t>(0.98 * (points.size() - 1));
    std::nth_element(along.begin(), along.begin() + low, along.end());
    const double lo = along[low];
    std::nth_element(along.begin(), along.begin() + high, along.end());
    extents[a] = along[high] - lo;
  }
  std::sort(extents.begin(), extents.end(), std::greater<double>());
  return extents;
}

std::vector<std::uint8_t> SegmentBoxMask(const Segment& segment, int image_width) {
  std::vector<std::uint8_t> box_mask(static_cast<size_t>(segment.w) * segment.h);
  for (int v = 0; v < segment.h; ++v) {
    for (int u = 0; u < segment.w; ++u) {
      box_mask[static_cast<size_t>(v) * segment.w + u] =
          segment.mask[static_cast<size_t>(segment.y + v) * image_width + segment.x + u] != 0;
    }
  }
  return box_mask;
}

LabelledCrop MakeSegmentCrop(const RgbdFrame& frame, const Segment& segment) {
  MESHGRASP_DEMAND(segment.mask.size() == static_cast<size_t>(frame.width()) * frame.height());
  LabelledCrop crop =
      MakeSegmentCrop(frame, segment.x, segment.y, segment.w, segment.h, segment.distance_m);
  crop.extents_m = SegmentExtents(frame, SegmentBoxMask(segment, frame.width()), segment.x,
                                  segment.y, segment.w, segment.h);
  crop.extents_known = true;
  crop.top_height_m = segment.top_height_m;
  return crop;
}

}  // namespace meshgrasp
