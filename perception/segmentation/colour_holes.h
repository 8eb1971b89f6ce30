#pragma once
// Where the depth image has no reading, the colour image often still sees the object: a cup's
// handle turned away from a structured-light sensor's projector lies in the shadow its body casts
// (sim/render/depth_sensor_model.h; a real F200 or Kinect does the same), and thin, dark or shiny
// parts drop out of real depth. ColourSupportedHoles marks those pixels from the segment's own
// colours, so that a pose which puts the model's surface there can be told from one that hides it
// (HypothesisJudge::ColourExplained). The project's extension; the paper reads depth alone.
//
// The test is a colour histogram's likelihood ratio (a back-projection): the segment's pixels with
// depth are the object's sample, the other pixels with depth around it the background's. A hole
// pixel whose colour is at least `min_ratio` times likelier under the object's histogram than
// under the background's is the object's when a chain of such pixels joins it to the segment
// within `reach_m` (at the segment's depth): a part in a shadow beside the object, not a patch of
// dark void past the table's edge that happens to share the object's shaded colours. More such
// pixels than `max_share` of the segment's say the colours cannot tell the object from what is
// around it, and none are given.
// Failure modes: invalid options throw InputError; a frame without a colour image, or a segment
// without pixels, gives an empty mask (no pixel supported).

#include <cstdint>
#include <string>
#include <vector>

#include "perception/frame/camera.h"
#include "perception/frame/hole_labels.h"
#include "perception/segmentation/depth_segmentation.h"

namespace meshgrasp {

struct ColourHoleOptions {
  /// How far (m, at the segment's mean depth) a hole pixel may lie from the segment; the
  /// background is sampled as far around the segment's box. > 0.
  double reach_m = 0.04;
  int bins_per_channel = 8;  ///< RGB histogram resolution: 2..64
  /// A hole's colour bin must hold at least this share of the segment's pixels (a colour the
  /// object shows, not a stray one), in (0, 1).
  double min_object_share = 0.003;
  double min_ratio = 3.0;  ///< object likelihood over background likelihood, > 0
  double max_share = 0.5;  ///< most hole pixels, as a share of the segment's pixels, > 0

  /// Throws InputError naming `source`, the field and its value.
  void Validate(const std::string& source = "ColourHoleOptions") const;
};

/// width * height, labelled kObjectHole, kBackgroundHole or 0; empty when the frame has no colour
/// image or the segment no pixel with depth. Background holes are labelled only where object holes
/// are given (under max_share).
std::vector<std::uint8_t> ColourSupportedHoles(const RgbdFrame& frame, const Segment& segment,
                                               const ColourHoleOptions& options = {});

}  // namespace meshgrasp
