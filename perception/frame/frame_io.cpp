#include "perception/frame/frame_io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/core/atomic_file.h"
#include "perception/core/error.h"
#include "perception/core/json_file.h"

namespace meshgrasp {
namespace {

namespace fs = std::filesystem;

// OpenCV picks the encoder by the name's extension, so the temporary keeps it.
void WriteImageAtomically(const std::string& path, const cv::Mat& image) {
  WriteFileAtomically(
      path,
      [&](const std::string& temporary) {
        bool written = false;
        try {
          written = cv::imwrite(temporary, image);
        } catch (const cv::Exception& error) {
          throw InputError(path, "", std::string("cannot write image: ") + error.what());
        }
        if (!written) throw InputError(path, "", "cannot write image");
      },
      fs::path(path).extension().string());
}

cv::Mat ReadImage(const std::string& path, int flags) {
  if (!fs::exists(path)) throw InputError(path, "", "image file does not exist");
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& error) {
    throw InputError(path, "", std::string("image does not load: ") + error.what());
  }
  if (image.empty()) throw InputError(path, "", "image does not load (unreadable or corrupt)");
  return image;
}

}  // namespace

CameraFile ReadCameraFile(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  const JsonObjectReader reader(path, json);
  CameraFile camera;
  const double width = reader.Number("width");
  const double height = reader.Number("height");
  if (width != std::floor(width) || height != std::floor(height) || width < 1 || height < 1 ||
      width > 16384 || height > 16384) {
    throw InputError(path,
                     width != std::floor(width) || width < 1 || width > 16384 ? "width" : "height",
                     "must be a whole number of pixels, 1..16384");
  }
  camera.intrinsics.width_px = static_cast<int>(width);
  camera.intrinsics.height_px = static_cast<int>(height);
  camera.intrinsics.fx_px = reader.Number("fx");
  camera.intrinsics.fy_px = reader.Number("fy");
  camera.intrinsics.cx_px = reader.Number("cx");
  camera.intrinsics.cy_px = reader.Number("cy");
  camera.depth_scale_mm = reader.Has("depth_scale") ? reader.Number("depth_scale") : 1.0;
  if (camera.depth_scale_mm <= 0.0) throw InputError(path, "depth_scale", "must be positive");
  camera.intrinsics.Validate(path);
  return camera;
}

void WriteCameraFile(const CameraFile& camera, const std::string& path) {
  const CameraIntrinsics& k = camera.intrinsics;
  const nlohmann::json json{{"fx", k.fx_px},
                            {"fy", k.fy_px},
                            {"cx", k.cx_px},
                            {"cy", k.cy_px},
                            {"width", k.width_px},
                            {"height", k.height_px},
                            {"depth_scale", camera.depth_scale_mm}};
  WriteTextFileAtomically(path, json.dump(2) + "\n");
}

RgbdFrame ReadRgbdFrame(const std::string& color_path, const std::string& depth_path,
                        const CameraFile& camera) {
  const CameraIntrinsics& k = camera.intrinsics;
  const cv::Mat color = ReadImage(color_path, cv::IMREAD_COLOR);
  const cv::Mat depth = ReadImage(depth_path, cv::IMREAD_UNCHANGED);
  const auto check_size = [&k](const cv::Mat& image, const std::string& path) {
    if (image.cols != k.width_px || image.rows != k.height_px) {
      throw InputError(path, "",
                       "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           " but the camera is " + std::to_string(k.width_px) + "x" +
                           std::to_string(k.height_px));
    }
  };
  check_size(color, color_path);
  check_size(depth, depth_path);
  if (depth.channels() != 1) {
    throw InputError(depth_path, "",
                     "depth image must have one channel, has " + std::to_string(depth.channels()));
  }
  RgbdFrame frame;
  frame.intrinsics = k;
  cv::Mat rgb;
  cv::cvtColor(color, rgb, cv::COLOR_BGR2RGB);
  frame.color_rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  frame.depth_m.resize(static_cast<size_t>(k.width_px) * k.height_px);
  if (depth.depth() == CV_16U) {
    const double metres_per_unit = camera.depth_scale_mm * 0.001;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        frame.depth_m[static_cast<size_t>(v) * depth.cols + u] =
            static_cast<float>(depth.at<std::uint16_t>(v, u) * metres_per_unit);
      }
    }
  } else if (depth.depth() == CV_32F) {
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const float z = depth.at<float>(v, u);
        frame.depth_m[static_cast<size_t>(v) * depth.cols + u] = IsValidDepth(z) ? z : 0.0f;
      }
    }
  } else {
    throw InputError(depth_path, "",
                     "depth image must be 16-bit (depth_scale units) or 32-bit float (metres)");
  }
  return frame;
}

void WriteColorPng(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb) {
  MESHGRASP_DEMAND(rgb.size() == static_cast<size_t>(width) * height * 3);
  cv::Mat image(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  WriteImageAtomically(path, bgr);
}

void WriteDepthPng(const std::string& path, int width, int height,
                   const std::vector<float>& depth_m, double depth_scale_mm) {
  MESHGRASP_DEMAND(depth_m.size() == static_cast<size_t>(width) * height && depth_scale_mm > 0.0);
  cv::Mat image(height, width, CV_16UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float z = depth_m[static_cast<size_t>(v) * width + u];
      const double units = IsValidDepth(z) ? std::round(z * 1000.0 / depth_scale_mm) : 0.0;
      if (units > 65535.0) {
        throw InputError(path, "depth_scale",
                         "depth " + std::to_string(z) + " m does not fit 16 bits at " +
                             std::to_string(depth_scale_mm) + " mm per unit");
      }
      image.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(units);
    }
  }
  WriteImageAtomically(path, image);
}

void WriteLabelPng(const std::string& path, int width, int height,
                   const std::vector<std::uint16_t>& labels) {
  MESHGRASP_DEMAND(labels.size() == static_cast<size_t>(width) * height);
  const bool wide = !labels.empty() && *std::max_element(labels.begin(), labels.end()) > 255;
  cv::Mat image(height, width, wide ? CV_16UC1 : CV_8UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const std::uint16_t label = labels[static_cast<size_t>(v) * width + u];
      if (wide) {
        image.at<std::uint16_t>(v, u) = label;
      } else {
        image.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(label);
      }
    }
  }
  WriteImageAtomically(path, image);
}

std::vector<std::uint16_t> ReadLabelPng(const std::string& path, int* width, int* height) {
  const cv::Mat image = ReadImage(path, cv::IMREAD_UNCHANGED);
  if (image.channels() != 1) throw InputError(path, "", "label image must have one channel");
  cv::Mat wide;
  image.convertTo(wide, CV_16U);
  *width = wide.cols;
  *height = wide.rows;
  std::vector<std::uint16_t> labels(wide.total());
  for (int v = 0; v < wide.rows; ++v) {
    for (int u = 0; u < wide.cols; ++u) {
      labels[static_cast<size_t>(v) * wide.cols + u] = wide.at<std::uint16_t>(v, u);
    }
  }
  return labels;
}

std::string BopIndex(int index) {
  char text[16];
  std::snprintf(text, sizeof(text), "%06d", index);
  return text;
}

}  // namespace meshgrasp
