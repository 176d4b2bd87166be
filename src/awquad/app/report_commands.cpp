// `awquad report DIR`: report.html (and, with --figures, the gnuplot figures) from the outputs of
// an earlier `awquad paper` / `awquad run` in DIR (docs/report.md).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <optional>

#include "awquad/app/registry.hpp"
#include "awquad/io/output_stage.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/report/report.hpp"

namespace awquad::app {

void register_report_commands(CLI::App& app, CommandRegistry& reg) {
  struct Args {
    std::string dir = "out/paper";
    bool figures = false;
    std::vector<std::string> formats;
    std::string plotly;
    std::string gnuplot;
    int buckets = report::ReportOptions{}.buckets;
    std::string video;
    bool quiet = false;
  };
  static Args a;
  CLI::App* cmd = app.add_subcommand(
      "report", "Write DIR/report.html (Table I, settings, interactive 3D view, figures) from a run's outputs");
  cmd->add_option("dir", a.dir, "Output directory of `awquad paper` / `awquad run`")
      ->capture_default_str();
  cmd->add_flag("--figures", a.figures,
                "Redraw the gnuplot figures from the traces even if DIR/figures has them (without "
                "--figures they are drawn only when DIR has none and gnuplot is found)");
  cmd->add_option("--figure-formats", a.formats, "Formats of the figures drawn: png, svg, pdf (default: all three)")
      ->delimiter(',')
      ->check(CLI::IsMember({"png", "svg", "pdf"}));
  cmd->add_option("--buckets", a.buckets,
                  "M4 buckets per time series in the .dat files of the figures drawn (0 = every row)")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  cmd->add_option("--plotly", a.plotly, "plotly.min.js to inline (default: $AWQUAD_PLOTLY_JS, else share/awquad/plotly.min.js beside the binary)");
  cmd->add_option("--gnuplot", a.gnuplot, "gnuplot executable (default: $AWQUAD_GNUPLOT, else gnuplot on PATH)");
  cmd->add_option("--video", a.video,
                  "Also write an MP4 of the flight's playback to FILE (needs ffmpeg and gnuplot)");
  cmd->add_flag("-q,--quiet", a.quiet, "Print warnings only");
  reg.add(cmd, [] {
    report::ReportOptions opt;
    opt.video = a.video;
    if (!a.video.empty()) {
      io::check_output_file_path(a.video, "--video");
      if (const std::string why = report::video_unavailable(opt); !why.empty()) throw InputError(why);
    }
    opt.plotly_js = a.plotly;
    opt.gnuplot = a.gnuplot;
    opt.buckets = a.buckets;
    if (!a.formats.empty()) {
      opt.formats.clear();
      for (const auto& f : a.formats)
        opt.formats.push_back(f == "png"   ? report::FigureFormat::Png
                              : f == "svg" ? report::FigureFormat::Svg
                                           : report::FigureFormat::Pdf);
    }
    std::optional<io::OutputLock> lock;  // no other awquad writes into a.dir meanwhile
    if (std::filesystem::is_directory(a.dir)) lock.emplace(a.dir);
    const report::ReportResult r = report::write_report_from_dir(a.dir, opt, a.figures);
    // The report joins the run's set, so a later run in a.dir replaces or removes it.
    if (std::filesystem::exists(std::filesystem::path(a.dir) / io::kManifestName))
      io::add_to_manifest(a.dir, r.files);
    for (const auto& w : r.warnings) std::cerr << "awquad: warning: " << w << "\n";
    if (!a.quiet)
      for (const auto& n : r.notes) std::cout << n << "\n";
    return 0;
  });
}

}  // namespace awquad::app
