// write_converge (converge.hpp): convergence.csv, work_precision.csv, orders.json,
// cost_to_reach.csv, reference.json, config.ini, manifest.json.
#include <cmath>

#include "varp/sim/files.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/converge/converge.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/version.hpp"

namespace varp::studies {

namespace {

std::string convergence_csv(const ConvergeResult& r) {
  std::string s = converge_run_header() + '\n';
  for (const auto& run : r.runs) s += run.csv_row() + '\n';
  return s;
}

std::string work_precision_csv(const ConvergeResult& r) {
  std::string s = "scheme,kind,h,error,rhs_evals,wall_s_median\n";
  for (const auto& run : r.runs)
    s += run.scheme + ',' + run.kind() + ',' + csv_number(run.h) + ',' + csv_number(run.error) + ',' +
         std::to_string(run.rhs_evals) + ',' + csv_number(run.wall_s) + '\n';
  return s;
}

void write_order(JsonWriter& j, const SchemeOrder& o) {
  j.key(o.scheme).begin_object();
  j.key("kind").value(o.adaptive ? "tol" : "dt");
  j.key("nominal_order").value(o.nominal_order);
  if (const auto& fit = o.estimate.fit) {
    j.key("order").value(fit->slope);
    j.key("range").begin_array(true).value(o.estimate.h_min).value(o.estimate.h_max).end_array();
    j.key("residual").value(fit->residual);
    j.key("points").value(fit->n);
    j.key("error_constant").value(std::exp(fit->intercept));
    if (const auto d = o.deficient()) j.key("deficient").value(*d);
  } else {
    j.key("order").null().key("range").null().key("residual").null();
    j.key("note").value(o.estimate.note);
  }
  j.end_object();
}

std::string orders_json(const ConvergeResult& r) {
  JsonWriter j;
  j.begin_object();
  for (const auto& o : r.orders) write_order(j, o);
  j.end_object();
  return j.str();
}

std::string cost_to_reach_csv(const ConvergeResult& r) {
  const auto cell = [](const std::optional<double>& x) { return x ? csv_number(*x) : std::string(); };
  std::string s = "scheme,target_error,rhs_evals,wall_s\n";
  for (const auto& o : r.orders)
    for (const auto& c : o.costs)
      s += o.scheme + ',' + csv_number(c.target) + ',' + cell(c.rhs_evals) + ',' + cell(c.wall_s) + '\n';
  return s;
}

std::string reference_json(const ConvergeResult& r) {
  JsonWriter j;
  j.begin_object().key("problem").value(r.options.problem).key("tf").value(r.tf);
  j.key("primary").value(r.reference.primary).key("secondary").value(r.reference.secondary);
  j.key("reference_difference").value(r.reference.difference);
  j.key("error_floor").value(r.reference.floor);
  j.key("note").value("orders are fitted to errors above the floor = max(100 x reference difference, 1e-13)");
  j.end_object();
  return j.str();
}

/// The study's own manifest (not engine::manifest_json: it records the problem, the parallelism
/// and what was resumed, and its layout is that of the published results).
std::string manifest_json(const ConvergeResult& r, const engine::RunRecord& run) {
  JsonWriter j;
  j.begin_object().key("tool").value("varp").key("version").value(VARP_VERSION);
  j.key("study").value("converge").key("problem").value(r.options.problem);
  j.key("command").value(text::shell_join(run.argv)).key("utc").value(utc_timestamp());
  j.key("seed").value(r.options.seed).key("jobs").value(r.threads);
  j.key("mpi_ranks").value(r.ranks);
  j.key("evaluated").value(r.evaluated).key("resumed").value(r.resumed);
  j.key("note").value(
      "wall_s_median in work_precision.csv is a measurement (it varies run to run and with --jobs); every other "
      "column is reproducible");
  j.end_object();
  return j.str();
}

}  // namespace

const std::vector<std::string>& converge_files() {
  static const std::vector<std::string> f{"convergence.csv", "work_precision.csv", "orders.json", "cost_to_reach.csv",
                                          "reference.json",  "config.ini",         "manifest.json"};
  return f;
}

void write_converge(const ConvergeResult& r, const engine::RunRecord& run, const std::filesystem::path& out) {
  OutputDir dir(out);
  write_file_atomic(dir.path() / "convergence.csv", convergence_csv(r));
  write_file_atomic(dir.path() / "work_precision.csv", work_precision_csv(r));
  write_file_atomic(dir.path() / "orders.json", orders_json(r));
  write_file_atomic(dir.path() / "cost_to_reach.csv", cost_to_reach_csv(r));
  write_file_atomic(dir.path() / "reference.json", reference_json(r));
  write_file_atomic(dir.path() / "config.ini", to_ini(r.config));
  write_file_atomic(dir.path() / "manifest.json", manifest_json(r, run));
  dir.commit();
}

}  // namespace varp::studies
