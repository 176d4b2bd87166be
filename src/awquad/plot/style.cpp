#include "awquad/plot/style.hpp"

#include <fmt/format.h>

namespace awquad::plot {

std::string gnuplot_style(FigureSize size, const std::string& formats) {
  std::string s;
  s += "# ---- The awquad figure style (docs/report.md): the same lines start every figure ----\n";
  s += fmt::format("formats = '{}'   # the files to write: any of png svg pdf\n", formats);
  s += fmt::format(
      "width_in = {:g}; height_in = {:g}   # the printed size [in]: 3.5 in is one IEEE column\n",
      size.width_in, size.height_in);
  s += "fontname = 'Times'; fontsize = 8   # [pt] at the printed size\n"
       "png_dpi = 300   # the PNG's resolution [pixels per inch of the printed size]\n"
       "set encoding utf8\n"
       "set datafile missing 'NaN'\n"
       "# Boxed axes, ticks inward on all four sides, a faint grid behind the data.\n"
       "set border 15 lw 0.5 lc rgb 'black'\n"
       "set xtics in mirror scale 0.5 nooffset; set ytics in mirror scale 0.5 nooffset\n"
       "set mxtics default; set mytics default\n"
       "set grid xtics ytics lw 0.35 lc rgb '#dcdcdc' dt 1 back\n"
       "# Labels clear of the tick labels.\n"
       "set xlabel offset 0, 0.4; set ylabel offset 1.2, 0\n"
       "# The legend: a thin box, short samples, opaque so the grid does not cross it; each\n"
       "# entry is its sample then its label, left-aligned, so that the entries of a horizontal\n"
       "# key do not run into each other.\n"
       "set key box lw 0.35 lc rgb '#808080' opaque reverse Left samplen 3.0 spacing 1.0 width 0 "
       "height 0.4 font ',7'\n"
       "# Line types 1..8 (plot ... lt N, and the default of the N-th curve): a colour and an\n"
       "# explicit dash pattern each (solid and empty lengths in line widths), so that curves\n"
       "# stay apart in greyscale.\n";
  const char* const colours[8] = {"#0b3c8c", "#c0392b", "#1e7b34", "#7a4a00",
                                  "#6a3d9a", "#4d4d4d", "#0e7c86", "#b03a8c"};
  const int points[8] = {4, 6, 8, 10, 12, 14, 5, 7};
  for (std::size_t i = 0; i < 8; ++i)
    s += fmt::format("set linetype {} lw 1.0 lc rgb '{}' dt {} pt {}\n", i + 1, colours[i],
                     dash_pattern(i), points[i]);
  s += "set linetype cycle 8\n"
       "set style line 9 lw 0.6 lc rgb 'black' dt 1   # limits (e.g. omega_max)\n";
  return s;
}

std::string dash_pattern(std::size_t i) {
  // Solid, dashed, dash-dot, dash-dot-dot, long-short, dotted: told apart at a glance and in
  // a key sample (samplen 3). Dotted comes last: thin dotted lines are the commanded values.
  static const char* const kPatterns[kDashPatterns] = {
      "1", "(7,4)", "(9,3,2,3)", "(9,3,2,3,2,3)", "(14,4,5,4)", "(1.5,2.5)"};
  return kPatterns[i % kDashPatterns];
}

std::string gnuplot_terminals(const std::string& indent) {
  // pngcairo lays text out at 96 pixels per inch: scale fonts, lines and dash lengths by
  // png_dpi/96 so the PNG is the printed figure at png_dpi. svg and pdf are at the printed size (72
  // pt per inch).
  return indent +
         "if (fmt eq 'png') { set terminal pngcairo size width_in*png_dpi, height_in*png_dpi "
         "enhanced font sprintf('%s,%g', fontname, fontsize) fontscale png_dpi/96.0 linewidth "
         "png_dpi/96.0 dashlength png_dpi/96.0 background rgb 'white' }\n" +
         indent +
         "if (fmt eq 'svg') { set terminal svg size width_in*72, height_in*72 dynamic enhanced "
         "font "
         "sprintf('%s,%g', fontname, fontsize) linewidth 1 background rgb 'white' }\n" +
         indent +
         "if (fmt eq 'pdf') { set terminal pdfcairo size width_in, height_in enhanced font "
         "sprintf('%s,%g', fontname, fontsize) linewidth 1 }\n";
}

}  // namespace awquad::plot
