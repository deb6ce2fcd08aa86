// `varp sweep`: parameter studies in the manner of Dakota's parameter-study methods over any set of
// numeric `section.key` parameters (ParamType::number; a bare key such as C1 names gains.C1 when it
// is unique). Every point is one flight of the base configuration (defaults, --scenario, --config,
// parameter flags) with the point's values set; the flights keep the base sim.seed (common random
// numbers: with init.random every point starts from the same random state).
//
// Methods and their points (parameters in the order they are first named):
//   list      --points "C1=2,C2=0.01; C1=4,C2=0.02" (every point sets the same parameters), or
//             --points-file F: CSV, a header of parameter names, one point per line ('#' comments
//             and blank lines skipped).
//   vector    --from "a=v,..." --to "a=v,..." --steps N: N+1 points x_k = from + (k/N) (to - from),
//             both end points exact.
//   centered  --center "a=v,..." --step-sizes "a=d,..." --steps-per-axis K: the center, then for
//             each parameter in turn c - K d, ..., c - d, c + d, ..., c + K d (2 K d + 1 points).
//   grid      --bounds "a=lo:hi,..." --partitions "a=n,..." (or one n for all): n + 1 equally
//             spaced values per axis (end points exact), the full tensor grid, the first parameter
//             varying fastest.
//   lhs       --bounds ... --samples N --seed S: Latin hypercube; with varp::Rng(derive_seed(S, 0)),
//             for each parameter in turn a Fisher-Yates permutation p of the N strata (k from N-1
//             down to 1, j = floor(u (k + 1))), then x_i = lo + (hi - lo) (p_i + u_i) / N.
// Responses (--responses, default all): the metrics of metric_names().
//
// Outputs (--out DIR): sweep.csv (index, the parameter values, status, the responses; an empty cell
// for a time that never happened; shortest round-trip numbers), summary.json (counts), config.ini
// (the base configuration), manifest.json. Bad input is refused (exit 2) before anything is
// created or run.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "cli.hpp"
#include "flight.hpp"
#include "output.hpp"
#include "params.hpp"
#include "simulate.hpp"
#include "studies.hpp"
#include "study.hpp"
#include "text.hpp"
#include "varp/random.hpp"

namespace varp {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

using text::trim;
std::vector<std::string> split(std::string_view s, char sep) { return text::split_fields(s, sep); }

std::string squote(std::string_view s) { return "'" + std::string(s) + "'"; }

std::string joined(const std::vector<std::string>& v) { return text::join(v); }

/// The numeric parameter `name` (full name, or a key unique across sections); `opt` names the
/// option in messages.
const ParamSpec& numeric_param(const std::string& opt, std::string_view name) {
  name = trim(name);
  const ParamSpec* p = find_param(name);
  if (!p && name.find('.') == std::string_view::npos) {
    std::vector<std::string> matches;
    for (const auto& q : param_table())
      if (q.key() == name) {
        matches.push_back(q.name);
        p = &q;
      }
    if (matches.size() > 1)
      throw ConfigError(opt + ": ambiguous parameter " + squote(name) + " (" + joined(matches) + ")");
  }
  if (!p)
    throw ConfigError(opt + ": unknown parameter " + squote(name) +
                      " (a section.key name, see 'varp sweep --help')");
  if (p->type != ParamType::number || !p->number)
    throw ConfigError(opt + ": " + squote(p->name) + " is not a numeric parameter (" +
                      value_hint(p->type) + "); a sweep varies real-valued parameters only");
  return *p;
}

/// `text` parsed as a value of p, strictly (the parameter's own parser).
double parse_value(const std::string& opt, const ParamSpec& p, std::string_view text) {
  Config tmp;
  try {
    p.set(tmp, std::string(trim(text)));
  } catch (const ConfigError& e) {
    throw ConfigError(opt + ": " + e.what());
  }
  return *p.number(tmp);
}

/// "name=text,name=text": the parameters in order, each with its text; duplicates refused.
std::vector<std::pair<const ParamSpec*, std::string>> parse_assignments(const std::string& opt,
                                                                        std::string_view text) {
  std::vector<std::pair<const ParamSpec*, std::string>> out;
  if (trim(text).empty()) throw ConfigError(opt + ": expected 'name=value,...', got " + squote(text));
  for (const std::string& item : split(text, ',')) {
    const auto eq = item.find('=');
    if (item.empty() || eq == std::string::npos)
      throw ConfigError(opt + ": expected 'name=value', got " + squote(item) + " in " + squote(trim(text)));
    const ParamSpec& p = numeric_param(opt, std::string_view(item).substr(0, eq));
    for (const auto& [q, v] : out)
      if (q == &p) throw ConfigError(opt + ": parameter " + squote(p.name) + " given twice");
    out.emplace_back(&p, item.substr(eq + 1));
  }
  return out;
}

std::vector<std::pair<const ParamSpec*, double>> parse_values(const std::string& opt, std::string_view text) {
  std::vector<std::pair<const ParamSpec*, double>> out;
  for (const auto& [p, v] : parse_assignments(opt, text)) out.emplace_back(p, parse_value(opt, *p, v));
  return out;
}

int parse_count(const std::string& opt, std::string_view text, int min) {
  text = trim(text);
  int n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
    throw ConfigError(opt + ": expected an integer, got " + squote(text));
  if (n < min) throw ConfigError(opt + ": must be at least " + std::to_string(min) + ", got " + std::to_string(n));
  return n;
}

std::string names_of(const std::vector<const ParamSpec*>& ps) {
  std::string s;
  for (const auto* p : ps) s += (s.empty() ? "" : ", ") + p->name;
  return s;
}

/// The design: parameters (columns) and points (rows).
struct Design {
  std::vector<const ParamSpec*> params;
  std::vector<std::vector<double>> points;
};

/// `b` names the same parameters as `a` (in any order); returns b's values in a's order.
std::vector<double> align(const std::string& opt_a, const std::vector<const ParamSpec*>& a,
                          const std::string& opt_b, const std::vector<std::pair<const ParamSpec*, double>>& b) {
  std::vector<const ParamSpec*> bn;
  for (const auto& x : b) bn.push_back(x.first);
  std::vector<double> out;
  bool same = a.size() == b.size();
  for (const auto* p : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const auto& x) { return x.first == p; });
    if (it == b.end()) {
      same = false;
      break;
    }
    out.push_back(it->second);
  }
  if (!same)
    throw ConfigError(opt_b + ": must name the same parameters as " + opt_a + " (" + names_of(a) +
                      "), got " + names_of(bn));
  return out;
}

/// a + s (b - a), with the end points exact (s = 0 gives a, s = 1 gives b).
double lerp(double a, double b, double s) { return s == 1.0 ? b : a + s * (b - a); }

Design list_from_points(const std::string& text) {
  Design d;
  const auto items = split(text, ';');
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string opt = "--points: point " + std::to_string(k + 1);
    if (items[k].empty()) throw ConfigError(opt + " is empty in " + squote(trim(text)));
    const auto vals = parse_values(opt, items[k]);
    if (k == 0)
      for (const auto& v : vals) d.params.push_back(v.first);
    d.points.push_back(align("point 1", d.params, opt, vals));
  }
  return d;
}

Design list_from_file(const fs::path& file) {
  std::error_code ec;
  std::ifstream in(file, std::ios::binary);
  if (!in || fs::is_directory(file, ec)) throw ConfigError("--points-file: cannot open " + squote(file.string()));
  Design d;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const std::string where = "--points-file: " + file.string() + ":" + std::to_string(lineno);
    const auto fields = split(t, ',');
    if (!header) {
      for (const auto& f : fields) {
        const ParamSpec& p = numeric_param(where, f);
        if (std::find(d.params.begin(), d.params.end(), &p) != d.params.end())
          throw ConfigError(where + ": parameter " + squote(p.name) + " given twice");
        d.params.push_back(&p);
      }
      header = true;
      continue;
    }
    if (fields.size() != d.params.size())
      throw ConfigError(where + ": expected " + std::to_string(d.params.size()) + " values (" +
                        names_of(d.params) + "), got " + std::to_string(fields.size()));
    std::vector<double> pt;
    for (std::size_t i = 0; i < fields.size(); ++i) pt.push_back(parse_value(where, *d.params[i], fields[i]));
    d.points.push_back(std::move(pt));
  }
  if (!header) throw ConfigError("--points-file: " + file.string() + ": no header of parameter names");
  if (d.points.empty()) throw ConfigError("--points-file: " + file.string() + ": no points");
  return d;
}

struct Bounds {
  std::vector<const ParamSpec*> params;
  std::vector<double> lo, hi;
};

Bounds parse_bounds(const std::string& text) {
  Bounds b;
  for (const auto& [p, v] : parse_assignments("--bounds", text)) {
    const auto colon = v.find(':');
    if (colon == std::string::npos || v.find(':', colon + 1) != std::string::npos)
      throw ConfigError("--bounds: expected 'name=lo:hi' for " + p->name + ", got " + squote(v));
    const double lo = parse_value("--bounds", *p, std::string_view(v).substr(0, colon));
    const double hi = parse_value("--bounds", *p, std::string_view(v).substr(colon + 1));
    if (lo > hi)
      throw ConfigError("--bounds: lower bound " + format_number(lo) + " above upper bound " +
                        format_number(hi) + " for " + p->name);
    b.params.push_back(p);
    b.lo.push_back(lo);
    b.hi.push_back(hi);
  }
  return b;
}

Design grid(const Bounds& b, const std::string& partitions) {
  std::vector<int> n(b.params.size());
  if (trim(partitions).find('=') == std::string_view::npos) {
    std::fill(n.begin(), n.end(), parse_count("--partitions", partitions, 1));
  } else {
    const auto a = parse_assignments("--partitions", partitions);
    std::vector<std::pair<const ParamSpec*, double>> counts;
    for (const auto& [p, v] : a) counts.emplace_back(p, parse_count("--partitions: " + p->name, v, 1));
    const auto c = align("--bounds", b.params, "--partitions", counts);
    for (std::size_t i = 0; i < n.size(); ++i) n[i] = static_cast<int>(c[i]);
  }
  Design d;
  d.params = b.params;
  std::size_t total = 1;
  for (const int k : n) {
    total *= static_cast<std::size_t>(k + 1);
    if (total > 100000000) throw ConfigError("--partitions: the grid has more than 10^8 points");
  }
  std::vector<int> k(n.size(), 0);
  for (std::size_t m = 0; m < total; ++m) {
    std::vector<double> pt;
    for (std::size_t i = 0; i < n.size(); ++i)
      pt.push_back(lerp(b.lo[i], b.hi[i], static_cast<double>(k[i]) / n[i]));
    d.points.push_back(std::move(pt));
    for (std::size_t i = 0; i < n.size(); ++i) {  // first parameter fastest
      if (++k[i] <= n[i]) break;
      k[i] = 0;
    }
  }
  return d;
}

Design lhs(const Bounds& b, std::size_t samples, std::uint64_t seed) {
  Design d;
  d.params = b.params;
  d.points.assign(samples, std::vector<double>(b.params.size()));
  Rng rng(derive_seed(seed, 0));
  const double ns = static_cast<double>(samples);
  for (std::size_t dim = 0; dim < b.params.size(); ++dim) {
    std::vector<std::size_t> perm(samples);
    for (std::size_t i = 0; i < samples; ++i) perm[i] = i;
    for (std::size_t k = samples - 1; k > 0; --k) {
      const auto j = std::min(k, static_cast<std::size_t>(rng.uniform() * static_cast<double>(k + 1)));
      std::swap(perm[k], perm[j]);
    }
    const double lo = b.lo[dim], hi = b.hi[dim];
    for (std::size_t i = 0; i < samples; ++i) {
      const double s = (static_cast<double>(perm[i]) + rng.uniform()) / ns;
      d.points[i][dim] = std::clamp(lo + (hi - lo) * s, lo, hi);
    }
  }
  return d;
}

/// Refuse early (before any flight) an --out that OutputDir would refuse at the end.
void check_out(fs::path out) {
  if (!out.empty() && !out.has_filename()) out = out.parent_path();
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(out, ec))) return;
  if (!fs::is_directory(out, ec))
    throw ConfigError("--out: '" + out.string() + "' exists and is not a directory");
  if (!fs::is_empty(out, ec) && !fs::exists(out / "manifest.json", ec))
    throw ConfigError("--out: '" + out.string() +
                      "' exists and is not a varp output directory (no manifest.json); refusing to "
                      "replace it");
}

const std::vector<std::string>& method_names() {
  static const std::vector<std::string> m{"list", "vector", "centered", "grid", "lhs"};
  return m;
}

/// The method-specific options and which methods use them.
const std::map<std::string, std::vector<std::string>>& method_options() {
  static const std::map<std::string, std::vector<std::string>> m{
      {"points", {"list"}},        {"points-file", {"list"}},   {"from", {"vector"}},
      {"to", {"vector"}},          {"steps", {"vector"}},       {"center", {"centered"}},
      {"step-sizes", {"centered"}}, {"steps-per-axis", {"centered"}},
      {"bounds", {"grid", "lhs"}}, {"partitions", {"grid"}},    {"samples", {"lhs"}}};
  return m;
}

bool given(const po::variables_map& vm, const std::string& name) {
  return vm.count(name) && !vm[name].defaulted();
}

std::string str(const po::variables_map& vm, const std::string& name, const std::string& method) {
  if (!given(vm, name)) throw cli::UsageError("--method " + method + " needs --" + name);
  return vm[name].as<std::string>();
}

Design make_design(const po::variables_map& vm, const std::string& method, std::uint64_t seed) {
  for (const auto& [opt, users] : method_options())
    if (given(vm, opt) && std::find(users.begin(), users.end(), method) == users.end())
      throw cli::UsageError("--" + opt + " is not used by --method " + method + " (it is for --method " +
                            joined(users) + ")");
  if (method == "list") {
    if (given(vm, "points") == given(vm, "points-file"))
      throw cli::UsageError("--method list needs exactly one of --points and --points-file");
    return given(vm, "points") ? list_from_points(vm["points"].as<std::string>())
                               : list_from_file(vm["points-file"].as<std::string>());
  }
  if (method == "vector") {
    const auto from = parse_values("--from", str(vm, "from", method));
    const auto to = parse_values("--to", str(vm, "to", method));
    const int steps = parse_count("--steps", str(vm, "steps", method), 1);
    Design d;
    for (const auto& f : from) d.params.push_back(f.first);
    const std::vector<double> a = align("--from", d.params, "--from", from);
    const std::vector<double> b = align("--from", d.params, "--to", to);
    for (int k = 0; k <= steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      std::vector<double> pt;
      for (std::size_t i = 0; i < a.size(); ++i) pt.push_back(lerp(a[i], b[i], s));
      d.points.push_back(std::move(pt));
    }
    return d;
  }
  if (method == "centered") {
    const auto center = parse_values("--center", str(vm, "center", method));
    const auto sizes = parse_values("--step-sizes", str(vm, "step-sizes", method));
    const int k = parse_count("--steps-per-axis", str(vm, "steps-per-axis", method), 1);
    Design d;
    for (const auto& c : center) d.params.push_back(c.first);
    const std::vector<double> c = align("--center", d.params, "--center", center);
    const std::vector<double> h = align("--center", d.params, "--step-sizes", sizes);
    for (std::size_t i = 0; i < h.size(); ++i)
      if (!(h[i] > 0.0))
        throw ConfigError("--step-sizes: must be positive, got " + format_number(h[i]) + " for " +
                          d.params[i]->name);
    d.points.push_back(c);
    for (std::size_t i = 0; i < c.size(); ++i)
      for (int j = -k; j <= k; ++j) {
        if (j == 0) continue;
        std::vector<double> pt = c;
        pt[i] = c[i] + j * h[i];
        d.points.push_back(std::move(pt));
      }
    return d;
  }
  if (method == "grid") return grid(parse_bounds(str(vm, "bounds", method)), str(vm, "partitions", method));
  if (method == "lhs") {
    const Bounds b = parse_bounds(str(vm, "bounds", method));
    return lhs(b, study::read_samples(vm), seed);
  }
  throw ConfigError("--method: unknown method " + squote(method) + " (valid: " + joined(method_names()) + ")");
}

std::vector<std::string> parse_responses(const po::variables_map& vm) {
  const auto& valid = metric_names();
  if (!vm.count("responses")) return valid;
  std::vector<std::string> out;
  const std::string text = vm["responses"].as<std::string>();
  for (const std::string& r : split(text, ',')) {
    if (std::find(valid.begin(), valid.end(), r) == valid.end())
      throw ConfigError("--responses: unknown response " + squote(r) + " (valid: " + joined(valid) + ")");
    if (std::find(out.begin(), out.end(), r) != out.end())
      throw ConfigError("--responses: " + squote(r) + " given twice");
    out.push_back(r);
  }
  return out;
}

std::string point_text(const Design& d, std::size_t k) {
  std::string s;
  for (std::size_t i = 0; i < d.params.size(); ++i)
    s += (i ? "," : "") + d.params[i]->name + "=" + format_number(d.points[k][i]);
  return s;
}

}  // namespace

int run_sweep(const std::vector<std::string>& args) {
  return cli::guarded("sweep", [&]() -> int {
    cli::RunCommand cmd(
        "sweep", "--method M --out DIR [method options] [--responses R,...] [options]",
        "Parameter study over numeric section.key parameters (a unique bare key works too: C1):\n"
        "  list      --points \"C1=2,C2=0.01; C1=4,C2=0.02\" | --points-file F (CSV, header of names)\n"
        "  vector    --from \"a=v,...\" --to \"a=v,...\" --steps N           (N+1 points)\n"
        "  centered  --center \"a=v,...\" --step-sizes \"a=d,...\" --steps-per-axis K (2K per axis + 1)\n"
        "  grid      --bounds \"a=lo:hi,...\" --partitions \"a=n,...\"|n     ((n+1) per axis, tensor)\n"
        "  lhs       --bounds \"a=lo:hi,...\" --samples N --seed S          (Latin hypercube)\n"
        "One flight per point from the base configuration (its sim.seed kept). Writes DIR/sweep.csv\n"
        "(index, parameters, status, responses), DIR/summary.json, DIR/config.ini, DIR/manifest.json.\n"
        "Parallel on --jobs threads and MPI ranks; an interrupted run resumes when rerun.");
    cmd.own_options().add_options()
        ("method", po::value<std::string>()->value_name("M"), "list | vector | centered | grid | lhs")
        ("points", po::value<std::string>()->value_name("P;P;..."), "list: points 'a=v,b=w; a=v,b=w'")
        ("points-file", po::value<std::string>()->value_name("FILE"), "list: CSV of points, header of names")
        ("from", po::value<std::string>()->value_name("a=v,..."), "vector: first point")
        ("to", po::value<std::string>()->value_name("a=v,..."), "vector: last point")
        ("steps", po::value<std::string>()->value_name("N"), "vector: N steps (N+1 points)")
        ("center", po::value<std::string>()->value_name("a=v,..."), "centered: the center")
        ("step-sizes", po::value<std::string>()->value_name("a=d,..."), "centered: step per parameter")
        ("steps-per-axis", po::value<std::string>()->value_name("K"), "centered: K steps each way")
        ("bounds", po::value<std::string>()->value_name("a=lo:hi,..."), "grid, lhs: bounds")
        ("partitions", po::value<std::string>()->value_name("a=n,...|n"), "grid: intervals per axis")
        ("responses", po::value<std::string>()->value_name("R,..."),
         ("metrics to record (default: all): " + joined(metric_names())).c_str());
    study::add_common_options(cmd.own_options(), 10);
    if (!cmd.parse(args)) return cli::exit_ok;
    const po::variables_map& vm = cmd.vm();
    const study::CommonStudyOptions common = study::read_common_options(vm);
    if (!vm.count("method"))
      throw cli::UsageError("--method is required (" + joined(method_names()) + ")");
    const std::string method(trim(vm["method"].as<std::string>()));
    if (std::find(method_names().begin(), method_names().end(), method) == method_names().end())
      throw ConfigError("--method: unknown method " + squote(method) + " (valid: " + joined(method_names()) + ")");
    const fs::path out = cmd.require_out();
    const Config& base = cmd.config();
    validate(base);
    const std::vector<std::string> responses = parse_responses(vm);
    const Design d = make_design(vm, method, common.seed);

    // Every point must be a valid configuration: refused now rather than failing mid-study.
    const auto point_config = [&](std::size_t k) {
      Config c = base;
      for (std::size_t i = 0; i < d.params.size(); ++i) *d.params[i]->number(c) = d.points[k][i];
      return c;
    };
    bool all_trivial = true;
    for (std::size_t k = 0; k < d.points.size(); ++k) {
      try {
        validate(point_config(k));
      } catch (const ConfigError& e) {
        throw ConfigError("sweep point " + std::to_string(k) + " (" + point_text(d, k) + "): " + e.what());
      }
      all_trivial = all_trivial && !trivial_flight_reason(point_config(k)).empty();
    }
    if (all_trivial)
      throw ConfigError("every sweep point measures nothing: " + trivial_flight_reason(point_config(0)));
    check_out(out);

    std::string fingerprint = "varp sweep 1\nmethod = " + method + "\nresponses = " + joined(responses) +
                              "\nparameters = " + names_of(d.params) + "\npoints:\n";
    for (std::size_t k = 0; k < d.points.size(); ++k) fingerprint += point_text(d, k) + "\n";
    fingerprint += to_ini(base);
    study::Evaluator ev("sweep", out, fingerprint, common.jobs, !cmd.quiet());
    const std::vector<std::string> rows = ev.run("points", d.points.size(), [&](std::size_t k) {
      const Summary s = run_flight(point_config(k));
      std::string r = std::to_string(k);
      for (const double x : d.points[k]) {
        r += ',';
        r += format_number(x);
      }
      r += ',';
      r += to_string(s.status);
      for (const auto& name : responses) {
        r += ',';
        if (const auto v = summary_metric(s, name)) r += format_number(*v);
      }
      return r;
    });

    if (study::is_root()) {
      std::string csv = "index";
      for (const auto* p : d.params) csv += "," + p->name;
      csv += ",status";
      for (const auto& r : responses) csv += "," + r;
      csv += "\n";
      std::map<std::string, std::size_t> by_status;
      for (const char* s : {"ok", "diverged", "undefined_state", "integrator_failure"}) by_status[s] = 0;
      std::vector<std::size_t> missing(responses.size(), 0);
      const std::size_t status_col = 1 + d.params.size();
      for (const auto& row : rows) {
        csv += row + "\n";
        const auto f = split(row, ',');
        ++by_status[f[status_col]];
        for (std::size_t i = 0; i < responses.size(); ++i) missing[i] += f[status_col + 1 + i].empty();
      }
      JsonWriter j;
      j.begin_object();
      j.key("study").value("sweep");
      j.key("version").value(VARP_VERSION);
      j.key("scenario");
      if (base.scenario.empty()) j.null(); else j.value(base.scenario);
      j.key("method").value(method);
      if (method == "lhs") j.key("seed").value(common.seed);
      j.key("evaluations").value(rows.size());
      j.key("parameters").begin_array(true);
      for (const auto* p : d.params) j.value(p->name);
      j.end_array();
      j.key("responses").begin_array(true);
      for (const auto& r : responses) j.value(r);
      j.end_array();
      j.key("status").begin_object();
      for (const auto& [s, k] : by_status) j.key(s).value(k);
      j.end_object();
      j.key("missing").begin_object();
      for (std::size_t i = 0; i < responses.size(); ++i) j.key(responses[i]).value(missing[i]);
      j.end_object();
      j.key("files").begin_array(true);
      for (const char* f : {"sweep.csv", "summary.json", "config.ini", "manifest.json"}) j.value(f);
      j.end_array();
      j.end_object();

      OutputDir dir(out);
      write_file_atomic(dir.path() / "sweep.csv", csv);
      write_file_atomic(dir.path() / "summary.json", j.str());
      write_file_atomic(dir.path() / "config.ini", to_ini(base));
      const auto cf = cmd.config_file();
      write_file_atomic(dir.path() / "manifest.json",
                        manifest_json("sweep", base, {"sweep.csv", "summary.json", "config.ini", "manifest.json"},
                                      cf ? cf->string() : std::string()));
      dir.commit();
      if (!cmd.quiet())
        std::cout << "sweep: " << rows.size() << " evaluations (" << method << " over " << names_of(d.params)
                  << "), " << by_status["ok"] << " ok; " << ev.evaluated() << " flown, " << ev.resumed()
                  << " resumed; wrote " << dir.final_path().string() << "\n";
    }
    ev.finish();
    return cli::exit_ok;
  });
}

}  // namespace varp
