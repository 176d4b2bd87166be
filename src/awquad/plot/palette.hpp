#pragma once
/// @file The one palette of awquad's pictures: case i has the same colour in every gnuplot
/// figure, in the video's frames and in report.html; rotor m the same colour in the figures of
/// the rotor speeds, the video and the report's playback. The colours are dark enough to stay
/// apart in greyscale beside the dash patterns of plot::dash_pattern().
#include <array>
#include <cstddef>

namespace awquad::plot {

/// The colours of cases 1..10 ('#rrggbb'); case_colour() cycles through them.
inline constexpr std::array<const char*, 10> kCaseColours = {
    "#0b3c8c", "#c0392b", "#1e7b34", "#7a4a00", "#6a3d9a",
    "#8c564b", "#e377c2", "#4d4d4d", "#bcbd22", "#17becf"};

/// The colours of rotors 1..4 ('#rrggbb').
inline constexpr std::array<const char*, 4> kRotorColours = {"#0b3c8c", "#c0392b", "#1e7b34",
                                                             "#7a4a00"};

/// The colour of case i (0-based, in output order).
constexpr const char* case_colour(std::size_t i) { return kCaseColours[i % kCaseColours.size()]; }

}  // namespace awquad::plot
