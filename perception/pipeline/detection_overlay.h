#pragma once
// A picture of what the pipeline found: segments tinted, the registered model's outline, the
// transferred grasp regions and their rectangles, over the frame's colour image.

#include <cstdint>
#include <vector>

#include "perception/pipeline/detection_pipeline.h"

namespace meshgrasp {

/// RGB8, the frame's size. `models` gives each detection's prepared model (for the outline);
/// a detection whose model is missing is drawn without it.
std::vector<std::uint8_t> DrawDetectionOverlay(const RgbdFrame& frame,
                                               const FrameDetections& detections,
                                               ModelDatabase* database,
                                               const ObjectLibrary* library,
                                               const ObjectModel* fixed_model);

}  // namespace meshgrasp
