#pragma once
// The labels of a frame's pixels without depth that the colour image says something of
// (ColourSupportedHoles, perception/segmentation/colour_holes.h; read by the proposed method's
// judge, perception/registration/fast_judge.h). 0: nothing said (a pixel with depth, the
// segment's own, a hole far from it, or one of the object's colour not joined to it).

#include <cstdint>

namespace meshgrasp {

constexpr std::uint8_t kObjectHole = 1;  ///< no depth; its colour and place: the object's
constexpr std::uint8_t kBackgroundHole =
    2;  ///< no depth, near the segment; not the object's colour

}  // namespace meshgrasp
