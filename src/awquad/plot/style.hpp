#pragma once
/// @file The one look of every awquad figure (the report's figures and the sweep plots): the
/// style of an IEEE Transactions figure. 3.5 in wide (one column), Times 8 pt at that size,
/// boxed axes with inward ticks on all four sides, thin lines, a thin legend box, a faint grid,
/// and line styles that stay apart in greyscale. docs/report.md shows it.
///
/// Scripts are gnuplot text: user text (scenario and case names) never appears here; a script
/// that prints such text passes it through its own quoting and marks it `noenhanced`.
#include <cstddef>
#include <string>

namespace awquad::plot {

/// The printed size of a figure [in]. 3.5 in is one IEEE column, 7.16 in the full page.
struct FigureSize {
  double width_in = 3.5;
  double height_in = 2.6;
};

/// The gnuplot lines that start every figure script: the size variables (width_in, height_in,
/// png_dpi, fontname, fontsize; edit them in the script), the enhanced-text encoding, the
/// border, ticks, grid, legend box and the line widths. `formats` is the list of files the
/// script writes (any of "png svg pdf").
std::string gnuplot_style(FigureSize size, const std::string& formats);

/// The `set terminal` command for the format held in the gnuplot string variable `fmt`
/// ('png', 'svg' or 'pdf'), sized from the variables of gnuplot_style(), on one line each.
/// The PNG is rendered at png_dpi with the same proportions as the PDF at its printed size.
std::string gnuplot_terminals(const std::string& indent);

/// The dash pattern of line style i (0-based; cycles after kDashPatterns), as a gnuplot
/// `dashtype` argument: "1" (solid) for i = 0, else an explicit pattern such as "(7,4)" (solid
/// and empty lengths in line widths). Explicit patterns scale with the line width and with the
/// PNG terminal's `dashlength`, so the PNG at 300 dpi shows the dashes of the PDF; gnuplot's
/// numbered dash types (dt 2, dt 4) do not, and read as solid in a short key sample.
std::string dash_pattern(std::size_t i);
/// How many distinct dash patterns dash_pattern() has.
inline constexpr std::size_t kDashPatterns = 6;
/// The pattern of thin commanded-value lines (dots).
inline constexpr const char* kDottedPattern = "(1,2.5)";

}  // namespace awquad::plot
