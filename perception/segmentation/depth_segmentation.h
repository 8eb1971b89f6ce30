#pragma once
// The paper's Algorithm 1: segmentation of a depth image into main segments by region growing
// (depth-connected regions DCR and black regions BCR), the topk largest DCR as main segments MS,
// and every point of the other regions merged into the main segment whose convex hull contains
// it with the closest Distance (mean depth). Extension (on by default, switchable off to run the
// paper's version): the dominant support plane (the table) is removed first by a RANSAC plane fit,
// since an object standing on a table is depth-connected to it. Pixels on the far side of that
// plane (the floor or the table's legs seen past its edge) are removed with it.
//
// Frames and units: pixels (u right, v down, centres at integer coordinates), depth in metres along
// the optical axis of camera C (OpenCV convention, see camera.h).
// Failure modes: invalid options or a depth image whose size disagrees with the intrinsics throw
// InputError; an image with no usable depth (all black, NaN, empty) gives no segments.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "perception/frame/camera.h"

namespace meshgrasp {

struct SegmentationOptions {
  /// Number of main segments kept (the paper's topk; its Fig. 3 shows 5, PaperPipelineOptions'
  /// value). 8: on a cluttered real frame the floor, chairs and walls take five slots before a
  /// small can on a desk gets one.
  int topk = 8;
  double depth_jump_m = 0.015;       ///< region growing: neighbours closer in depth are connected
  double depth_jump_per_m = 0.01;    ///< ... plus this much per metre of depth (noise grows with z)
  int min_region_pixels = 50;        ///< smaller depth regions are "small regions" to merge
  bool remove_support_plane = true;  ///< the documented extension
  double plane_distance_m = 0.008;   ///< RANSAC inlier distance of the support plane
  int plane_iterations = 200;        ///< most RANSAC draws, >= 1
  double plane_confidence = 0.999;   ///< RANSAC stops early at this confidence, in (0, 1)
  double plane_min_fraction = 0.2;   ///< the plane must hold this fraction of the valid pixels
  /// Further support surfaces (extension, with remove_support_plane): after the dominant plane,
  /// up to this many more planes parallel to it (within support_max_tilt_rad) are fitted to the
  /// pixels left. Each connected patch of a plane's pixels is removed as the dominant plane is
  /// (its far side is kept) when it has at least support_min_area_m2 of surface and something
  /// stands on it: at least support_min_standing_px pixels beside it, depth-connected to it, rise
  /// above the plane. A chair seat or a desk with objects on it above the floor is one; an
  /// object's flat top is not (its sides fall away below it). 0 = the dominant plane alone.
  int further_support_planes = 2;
  double support_max_tilt_rad = 0.26;  ///< (0, pi/2]
  double support_min_area_m2 = 0.02;   ///< > 0
  int support_min_standing_px = 20;    ///< >= 1
  std::uint64_t seed = 0;              ///< RANSAC draws

  /// Throws InputError naming "SegmentationOptions", the field and its value.
  void Validate() const;
};

struct Segment {
  std::vector<std::uint8_t> mask;  ///< width * height, 1 = in the segment (after merging)
  int pixel_count = 0;             ///< pixels of the merged mask
  int region_pixel_count = 0;      ///< pixels of the main segment itself (its DCR, before merging)
  int x = 0, y = 0, w = 0, h = 0;  ///< bounding box in pixels (of the merged mask)
  double distance_m = 0.0;         ///< the paper's Distance: mean depth of the main segment
  std::vector<Eigen::Vector2i> hull;  ///< convex hull of the main segment (pixel coordinates)
  /// The 98th percentile height of the merged mask's points above the support plane (m), when a
  /// plane was found (else NaN): an object's height on the table, whatever the view.
  double top_height_m = std::numeric_limits<double>::quiet_NaN();
  /// Index into SegmentationResult::support_planes of the surface the segment stands on (the
  /// one its lowest points are closest to), -1 when no plane was found.
  int support_plane = -1;
};

struct SegmentationResult {
  std::vector<Segment> segments;  ///< the main segments MS, largest first
  /// Pixels removed by the extension: 1 = on a support surface, 2 = on the dominant plane's far
  /// side (below the table); width * height when a plane was found, else empty.
  std::vector<std::uint8_t> plane_mask;
  /// n.x + d = 0 in C with |n| = 1 and d > 0 (n points to the camera's side), when found.
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();
  bool plane_found = false;  ///< a plane held >= plane_min_fraction of the valid pixels
  /// Every support surface removed: `plane` first, then the further ones
  /// (SegmentationOptions::further_support_planes); empty when no plane was found.
  std::vector<Eigen::Vector4d> support_planes;
  int plane_pixels = 0;        ///< pixels removed on a support surface (plane_mask 1)
  int below_plane_pixels = 0;  ///< pixels farther than plane_distance_m on its far side
  int valid_pixels = 0;        ///< pixels with depth > 0 (NaN and negative count as 0)
  int depth_regions = 0;       ///< |DCR| after plane removal
  int black_regions = 0;       ///< |BCR|
  int unassigned_pixels = 0;   ///< non-plane pixels in no segment (outside every hull)
};

/// Algorithm 1 (plus the plane extension). An all-black image gives no segments.
SegmentationResult SegmentDepth(const RgbdFrame& frame, const SegmentationOptions& options);

/// Scratch memory of SegmentDepthInto (the region-growing queue, visit flags, RANSAC samples).
/// Holds no state that affects results: any workspace gives the same result as a fresh one.
class SegmentationWorkspace {
 public:
  SegmentationWorkspace();
  ~SegmentationWorkspace();
  SegmentationWorkspace(SegmentationWorkspace&&) noexcept;
  SegmentationWorkspace& operator=(SegmentationWorkspace&&) noexcept;

  struct Buffers;  ///< defined (and used) only in depth_segmentation.cpp

 private:
  friend void SegmentDepthInto(const RgbdFrame&, const SegmentationOptions&, SegmentationWorkspace*,
                               SegmentationResult*);
  std::unique_ptr<Buffers> buffers_;
};

/// Same as SegmentDepth, into `result`, reusing its masks and `workspace`'s scratch: segmenting
/// frame after frame this way allocates nothing once the sizes settle, which saves the first-touch
/// page faults of fresh buffers.
void SegmentDepthInto(const RgbdFrame& frame, const SegmentationOptions& options,
                      SegmentationWorkspace* workspace, SegmentationResult* result);

}  // namespace meshgrasp
