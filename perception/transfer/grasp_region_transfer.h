#pragma once
// Grasp regions carried from the model into the scene (the paper's Eq. 3, p_c = R p_m + t), their
// image rectangles (Fig. 4d) and the Jaccard overlap of predicted and true rectangles (Eq. 4).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/frame/pixel_rect.h"
#include "perception/model/object_model.h"

namespace meshgrasp {

/// Eq. 4: J = |P ∩ G| / |P ∪ G| of the rectangles' areas; 0 when either is empty.
double Jaccard(const PixelRect& predicted, const PixelRect& truth);

/// Surface samples of one grasp region, in the object frame.
struct RegionSamples {
  std::string name;
  std::vector<Eigen::Vector3d> points_O;
  /// Outward surface normals of the samples (same length), or empty: then every sample may be
  /// seen.
  std::vector<Eigen::Vector3d> normals_O;
  /// Samples of the rest of the object's surface (not this region), as dense, with normals:
  /// for RegionTransferOptions::nearest_surface. May be empty.
  std::vector<Eigen::Vector3d> rest_points_O;
  std::vector<Eigen::Vector3d> rest_normals_O;
};
/// `count` area-uniform samples on each region's triangles (seeded), less those buried in the rest
/// of the object (within 3 mm of its surface, where a part's end sits inside a wall: the cup's
/// handle), which are never seen and would claim the scene points of the wall's other side.
std::vector<RegionSamples> SampleGraspRegions(const ObjectModel& model, int count,
                                              std::uint64_t seed);

struct RegionTransferOptions {
  /// How a transferred region becomes a rectangle. kSceneSupport (the project's): the segment's
  /// scene points near the moved region, as the options below refine it. kProjection (the
  /// paper's Eq. 3 and Fig. 4d: the moved region's bounding box in the image): the bounding box
  /// of the projections of the moved samples that face the camera (the paper is silent on the
  /// far side; leaving it out is the project's choice). The options below are kSceneSupport's.
  enum class Rule { kSceneSupport, kProjection };
  Rule rule = Rule::kSceneSupport;
  /// A scene point within d of the transferred region belongs to it (m, > 0): the project's
  /// rule (the paper has no d). Kept small: a larger d grows a rectangle by the surface beside
  /// the region, most for small regions.
  double d_m = 0.004;
  int min_scene_pixels = 10;  ///< fewer supporting pixels: the region is hidden from the camera
  /// A scene point within d of the region is claimed only when no camera-facing sample of the
  /// rest of the surface is nearer (the renderer's truth labels each pixel by its triangle the
  /// same way). Without it, a cup's body beside the roots of its handle joins the handle.
  bool nearest_surface = true;
  /// For a region with too few supporting scene points (`hidden`): its rectangle bounds the
  /// projections of its camera-facing samples that the depth image does not put behind
  /// hide). Without it the region has no rectangle (scores 0 where the truth shows it).
  bool visible_fallback = true;
  /// For a region with scene support: pixels without a depth reading onto which its
  /// camera-facing samples project join its rectangle. The sensor drops what the image still
  /// shows (the projector's shadow band beside an object, grazing and thin surfaces).
  bool unread_pixels_join = true;
  double occlusion_m = 0.01;  ///< m, > 0: a depth reading this far in front hides a sample
  /// Only the region's samples the rest of the posed model leaves in view take part (a z-buffer
  /// of its facing samples; a sample more than self_occlusion_m behind it is hidden). Facing the
  /// camera is not enough: a cup's handle behind the cup faces it through the opening, and its
  /// lower root behind the back wall would claim the inner wall's points. Needs
  /// nearest_surface's rest samples.
  bool self_occlusion = true;
  double self_occlusion_m = 0.003;  ///< m, > 0: see self_occlusion

  void Validate() const;
};

struct TransferredRegion {
  std::string region;
  std::vector<Eigen::Vector3d> points_C;  ///< Eq. 3: the region's samples moved by X_CO
  PixelRect rect;                         ///< the predicted rectangle
  int supporting_pixels = 0;
  /// The region is hidden (fewer than min_scene_pixels scene points near it, or, by kProjection,
  /// no facing sample in the image): `rect` is then the bounding box of the projections of its
  /// visible samples (RegionTransferOptions::visible_fallback), and empty when none is visible.
  bool hidden = false;
};

/// Moves each region by X_CO (Eq. 3) and finds its rectangle: the image bounding box of the
/// segment's pixels whose back-projected point lies within d of the transferred region (Fig. 4d).
/// Only samples that face the camera under X_CO count (when the samples carry normals): a region
/// that wraps round the object, like a box's top and bottom, otherwise claims the scene points
/// beside its hidden part (the box's sides next to the bottom face on the table), and its
/// rectangle covers the whole box.
/// `segment_mask` (width * height, non-zero = in the segment) limits the pixels; empty = all.
std::vector<TransferredRegion> TransferGraspRegions(const std::vector<RegionSamples>& regions,
                                                    const Eigen::Isometry3d& X_CO,
                                                    const RgbdFrame& frame,
                                                    const std::vector<std::uint8_t>& segment_mask,
                                                    const RegionTransferOptions& options);

/// The true rectangle of region `region_index` of an object: the bounding box of its visible
/// pixels in the renderer's grasp-region mask (label region_index + 1, on that object's instance;
/// both masks `width` pixels wide). A region with fewer than `min_visible_pixels` visible is
/// hidden: `hidden` is set and the rectangle is empty (the camera does not show it: nothing to
/// score).
PixelRect GroundTruthRegionRect(const std::vector<std::uint16_t>& region_mask,
                                const std::vector<std::uint16_t>& instance_mask,
                                std::uint16_t instance, int region_index, int width,
                                int min_visible_pixels, bool* hidden);

/// Bounding box of the projections of points in C (those in front of the camera), clipped to the
/// image.
PixelRect ProjectedBoundingRect(const std::vector<Eigen::Vector3d>& points_C,
                                const CameraIntrinsics& intrinsics);

}  // namespace meshgrasp
