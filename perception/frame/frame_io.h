#pragma once
// RGB-D frames on disk in the BOP conventions: colour PNG, 16-bit depth PNG whose value times
// depth_scale is millimetres, camera.json with fx, fy, cx, cy, width, height, depth_scale. The
// same files come from the simulator (`meshgrasp render`) or from a real camera.

#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"

namespace meshgrasp {

struct CameraFile {
  CameraIntrinsics intrinsics;
  double depth_scale_mm = 1.0;  ///< depth PNG value * depth_scale_mm = millimetres
};

/// Reads camera.json. Throws InputError naming the file and the field for a missing file, bad
/// JSON, a missing or non-numeric field, or invalid intrinsics.
CameraFile ReadCameraFile(const std::string& path);
void WriteCameraFile(const CameraFile& camera, const std::string& path);

/// Reads a colour image (any format OpenCV reads; converted to RGB8) and a depth image: a 16-bit
/// PNG in depth_scale units, or a 32-bit float TIFF/EXR in metres (NaN and infinity read as no
/// depth). Throws InputError naming the file for an unreadable image, a size that differs from the
/// camera's or from the other image, or a depth image of the wrong type.
RgbdFrame ReadRgbdFrame(const std::string& color_path, const std::string& depth_path,
                        const CameraFile& camera);

/// Writers. Each writes a temporary file beside the target and renames it, so a failure leaves
/// no half-written file; each throws InputError naming the file on failure.
void WriteColorPng(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb);
/// Depth in metres to 16-bit units of depth_scale_mm (0 stays 0). Throws InputError if a depth
/// does not fit in 16 bits at that scale.
void WriteDepthPng(const std::string& path, int width, int height,
                   const std::vector<float>& depth_m, double depth_scale_mm);
/// A label image: 8-bit when every label is under 256, else 16-bit.
void WriteLabelPng(const std::string& path, int width, int height,
                   const std::vector<std::uint16_t>& labels);
/// Reads a label PNG (8 or 16 bit) back.
std::vector<std::uint16_t> ReadLabelPng(const std::string& path, int* width, int* height);

/// BOP's file and folder numbering: six digits, zero-padded ("000042").
std::string BopIndex(int index);

}  // namespace meshgrasp
