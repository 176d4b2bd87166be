#include "awquad/run/outputs.hpp"

#include <memory>
#include <utility>

#include "awquad/io/disk_budget.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/report/report.hpp"

namespace awquad::run {

namespace {
std::vector<std::size_t> columns_of(const OutputRequest& req) {
  return req.trace_columns.empty() ? io::all_trace_columns() : req.trace_columns;
}
}  // namespace

void check_output_disk(const sim::Scenario& sc, std::size_t cases, const OutputRequest& req) {
  io::RunDiskPlan disk;  // what the outputs take on disk, before any is written
  disk.cases = cases;
  disk.trace_csv = req.trace_files && io::writes_csv(req.trace_format);
  disk.trace_hdf5 = req.trace_files && io::writes_hdf5(req.trace_format);
  disk.trace_columns = columns_of(req).size();
  disk.trace_every = req.trace_every;
  disk.mat = req.mat;
  disk.figures = req.figures;
  io::check_run_disk(sc, disk, req.out_dir);
}

// The lock first: a second awquad writing into the same directory fails here, at once. The
// stage is made before the runs, so an --out that cannot be written fails now, not after the
// simulation.
OutputSet::OutputSet(OutputRequest req)
    : req_(std::move(req)),
      lock_(req_.out_dir),
      stage_(req_.out_dir, "summary.json", req_.stop_requested),
      columns_(columns_of(req_)) {}

TraceSinks OutputSet::open_trace_sinks(const sim::CaseSpec& cs) const {
  TraceSinks sinks;
  if (!req_.trace_files) return sinks;
  const std::string dir = stage_.staging() + "/" + cs.name;
  io::make_directories(dir);
  if (io::writes_csv(req_.trace_format))
    sinks.push_back(std::make_unique<io::CsvTraceWriter>(dir + "/" + io::kTraceCsvName, columns_));
  if (io::writes_hdf5(req_.trace_format))
    sinks.push_back(io::open_hdf5_trace(dir + "/" + io::kTraceHdf5Name, columns_, cs.name));
  return sinks;
}

SinkFactory OutputSet::sink_factory() const {
  if (!req_.trace_files) return {};
  return [this](const sim::CaseSpec& cs) { return open_trace_sinks(cs); };
}

CommitResult commit_outputs(OutputSet& set, const sim::Scenario& sc, CasesResult& res) {
  const OutputRequest& req = set.request();
  io::OutputStage& stage = set.stage_;
  CommitResult out;
  try {
    const CaseTables t = case_tables(sc, res.runs);
    const std::string scenario_toml = io::write_scenario(sc);
    for (auto& sinks : res.sinks)
      for (auto& sink : sinks) sink->close(scenario_toml, t.summary_json);
    stage.write("scenario.toml", scenario_toml);
    stage.write("table.md", t.table_md);
    stage.write("table.csv", t.table_csv);
    // Figures, report.html and .mat (docs/report.md); a missing gnuplot is a warning.
    if (req.needs_traces()) {
      report::ReportRequest rr;
      rr.out_dir = stage.staging();
      rr.shown_dir = req.out_dir;
      rr.scenario = &sc;
      rr.runs = &res.runs;
      rr.options.figures = req.figures;
      rr.options.html = req.html;
      rr.options.mat = req.mat;
      rr.options.trace_every = req.trace_every;
      rr.options.video = req.video;
      rr.messages = req.messages;
      rr.stop_requested = req.stop_requested;
      report::write_all(rr);
    }
    stage.write("summary.json", t.summary_json);  // the marker: moved last
    stage.commit();
    out.table_md = t.table_md;
  } catch (const io::OutputStage::Interrupted&) {
    out.status = CommitResult::Status::Interrupted;
  }
  return out;
}

}  // namespace awquad::run
