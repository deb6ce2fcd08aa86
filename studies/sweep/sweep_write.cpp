// write_sweep (sweep.hpp): sweep.csv, summary.json, config.ini, manifest.json.
#include "varp/sim/files.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/sweep/sweep.hpp"
#include "varp/version.hpp"

namespace varp::studies {

namespace {

std::string sweep_csv(const SweepResult& r) {
  std::string s = sweep_header(r.plan) + '\n';
  for (const auto& p : r.points) s += p.csv_row() + '\n';
  return s;
}

void write_names(JsonWriter& j, const char* key, const std::vector<std::string>& names) {
  j.key(key).begin_array(true);
  for (const auto& n : names) j.value(n);
  j.end_array();
}

std::string summary_json(const SweepResult& r) {
  const SweepOptions& o = r.plan.options;
  JsonWriter j;
  j.begin_object();
  j.key("study").value("sweep");
  j.key("version").value(VARP_VERSION);
  j.key("scenario");
  if (r.plan.base.scenario.empty())
    j.null();
  else
    j.value(r.plan.base.scenario);
  j.key("method").value(o.method);
  if (o.method == "lhs") j.key("seed").value(o.seed);
  j.key("evaluations").value(r.points.size());
  std::vector<std::string> params;
  for (const auto* p : r.plan.design.params) params.push_back(p->name);
  write_names(j, "parameters", params);
  write_names(j, "responses", o.responses);
  j.key("status").begin_object();
  for (const auto& [s, k] : r.by_status) j.key(s).value(k);
  j.end_object();
  j.key("missing").begin_object();
  for (std::size_t i = 0; i < o.responses.size(); ++i) j.key(o.responses[i]).value(r.missing[i]);
  j.end_object();
  write_names(j, "files", sweep_files());
  j.end_object();
  return j.str();
}

}  // namespace

const std::vector<std::string>& sweep_files() {
  static const std::vector<std::string> f{"sweep.csv", "summary.json", "config.ini", "manifest.json"};
  return f;
}

std::filesystem::path write_sweep(const SweepResult& r, const engine::RunRecord& run,
                                  const std::filesystem::path& out) {
  OutputDir dir(out);
  write_file_atomic(dir.path() / "sweep.csv", sweep_csv(r));
  write_file_atomic(dir.path() / "summary.json", summary_json(r));
  engine::write_run_files(dir.path(), run, r.plan.base, sweep_files());
  dir.commit();
  return dir.final_path();
}

}  // namespace varp::studies
