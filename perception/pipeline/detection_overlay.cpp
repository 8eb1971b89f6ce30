#include "perception/pipeline/detection_overlay.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace meshgrasp {

std::vector<std::uint8_t> DrawDetectionOverlay(const RgbdFrame& frame,
                                               const FrameDetections& detections,
                                               ModelDatabase* database,
                                               const ObjectLibrary* library,
                                               const ObjectModel* fixed_model) {
  const CameraIntrinsics& k = frame.intrinsics;
  cv::Mat image(k.height_px, k.width_px, CV_8UC3);
  std::copy(frame.color_rgb.begin(), frame.color_rgb.end(), image.data);
  // Segments: a tint per main segment, and its bounding box in white (the paper's Fig. 3e).
  static const cv::Vec3b kTints[] = {{230, 25, 75},  {60, 180, 75},  {0, 130, 200},
                                     {245, 130, 48}, {145, 30, 180}, {70, 240, 240}};
  for (size_t s = 0; s < detections.segmentation.segments.size(); ++s) {
    const Segment& segment = detections.segmentation.segments[s];
    const cv::Vec3b tint = kTints[s % 6];
    for (int i = 0; i < k.width_px * k.height_px; ++i) {
      if (!segment.mask[i]) continue;
      cv::Vec3b& pixel = image.at<cv::Vec3b>(i / k.width_px, i % k.width_px);
      for (int c = 0; c < 3; ++c) pixel[c] = static_cast<uchar>((pixel[c] + tint[c]) / 2);
    }
    cv::rectangle(image, cv::Rect(segment.x, segment.y, segment.w, segment.h),
                  cv::Scalar(255, 255, 255), 1);
  }
  for (const Detection& detection : detections.detections) {
    if (detection.registration.status != RegistrationStatus::kOk) continue;
    // A class the pose check rejected shows its model in red: the pose that gave it away.
    const bool rejected = detection.rejected_class_id != 0;
    const int class_id = rejected ? detection.rejected_class_id : detection.class_id;
    const ObjectModel* model = fixed_model != nullptr
                                   ? fixed_model
                                   : (library != nullptr ? library->FindClass(class_id) : nullptr);
    const cv::Scalar colour = rejected ? cv::Scalar(255, 40, 40) : cv::Scalar(0, 255, 0);
    if (model != nullptr) {
      // The registered model: its cloud projected, in green (red when rejected).
      for (const Eigen::Vector3d& p_M : database->Get(*model).features.cloud.points) {
        const Eigen::Vector3d p_C = detection.registration.X_CM * p_M;
        if (p_C.z() <= 0.0) continue;
        const Eigen::Vector2d uv = k.Project(p_C);
        cv::circle(image, cv::Point(static_cast<int>(uv.x()), static_cast<int>(uv.y())), 1, colour,
                   cv::FILLED);
      }
    }
    for (const TransferredRegion& region : detection.regions) {
      // Grasp region points in yellow, the predicted rectangle in blue (the paper's Fig. 4d).
      for (const Eigen::Vector3d& p_C : region.points_C) {
        if (p_C.z() <= 0.0) continue;
        const Eigen::Vector2d uv = k.Project(p_C);
        const cv::Point point(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
        if (point.x >= 0 && point.y >= 0 && point.x < k.width_px && point.y < k.height_px) {
          image.at<cv::Vec3b>(point) = cv::Vec3b(255, 230, 0);
        }
      }
      if (!region.rect.Empty()) {
        cv::rectangle(image, cv::Rect(region.rect.x, region.rect.y, region.rect.w, region.rect.h),
                      cv::Scalar(30, 60, 255), 2);
        cv::putText(image, region.region, cv::Point(region.rect.x, std::max(10, region.rect.y - 3)),
                    cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(30, 60, 255), 1);
      }
    }
  }
  return std::vector<std::uint8_t>(image.data, image.data + image.total() * 3);
}

}  // namespace meshgrasp
