// The designs of the sweep methods and the parsers of their option texts (sweep.hpp).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>

#include "varp/model/random.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/sweep/sweep.hpp"

namespace varp::studies {

namespace {

namespace fs = std::filesystem;

using text::trim;

std::vector<std::string> split(std::string_view s, char sep) { return text::split_fields(s, sep); }

std::string squote(std::string_view s) { return "'" + std::string(s) + "'"; }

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

using Assignments = std::vector<std::pair<const ParamSpec*, std::string>>;
using Values = std::vector<std::pair<const ParamSpec*, double>>;

/// "name=text,name=text": the parameters in order, each with its text; duplicates refused.
Assignments parse_assignments(const std::string& opt, std::string_view text) {
  Assignments out;
  if (trim(text).empty()) throw ConfigError(opt + ": expected 'name=value,...', got " + squote(text));
  for (const std::string& item : split(text, ',')) {
    const auto eq = item.find('=');
    if (item.empty() || eq == std::string::npos)
      throw ConfigError(opt + ": expected 'name=value', got " + squote(item) + " in " + squote(trim(text)));
    const ParamSpec& p = sweep_parameter(opt, std::string_view(item).substr(0, eq));
    for (const auto& [q, v] : out)
      if (q == &p) throw ConfigError(opt + ": parameter " + squote(p.name) + " given twice");
    out.emplace_back(&p, item.substr(eq + 1));
  }
  return out;
}

Values parse_values(const std::string& opt, std::string_view text) {
  Values out;
  for (const auto& [p, v] : parse_assignments(opt, text)) out.emplace_back(p, parse_value(opt, *p, v));
  return out;
}

int parse_count(const std::string& opt, std::string_view text, int min) {
  text = trim(text);
  int n = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
    throw ConfigError(opt + ": expected an integer, got " + squote(text));
  if (n < min)
    throw ConfigError(opt + ": must be at least " + std::to_string(min) + ", got " + std::to_string(n));
  return n;
}

std::string names_of(const std::vector<const ParamSpec*>& ps) {
  std::string s;
  for (const auto* p : ps) s += (s.empty() ? "" : ", ") + p->name;
  return s;
}

std::vector<const ParamSpec*> params_of(const Values& v) {
  std::vector<const ParamSpec*> ps;
  for (const auto& x : v) ps.push_back(x.first);
  return ps;
}

/// `b` names the same parameters as `a` (in any order); returns b's values in a's order.
std::vector<double> align(const std::string& opt_a, const std::vector<const ParamSpec*>& a,
                          const std::string& opt_b, const Values& b) {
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
    throw ConfigError(opt_b + ": must name the same parameters as " + opt_a + " (" + names_of(a) + "), got " +
                      names_of(params_of(b)));
  return out;
}

/// a + s (b - a), with the end points exact (s = 0 gives a, s = 1 gives b).
double lerp(double a, double b, double s) { return s == 1.0 ? b : a + s * (b - a); }

SweepDesign list_from_points(const std::string& text) {
  SweepDesign d;
  const auto items = split(text, ';');
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string opt = "--points: point " + std::to_string(k + 1);
    if (items[k].empty()) throw ConfigError(opt + " is empty in " + squote(trim(text)));
    const auto vals = parse_values(opt, items[k]);
    if (k == 0) d.params = params_of(vals);
    d.points.push_back(align("point 1", d.params, opt, vals));
  }
  return d;
}

/// The header line of a points file: its parameters, each once.
std::vector<const ParamSpec*> file_header(const std::string& where, const std::vector<std::string>& fields) {
  std::vector<const ParamSpec*> ps;
  for (const auto& f : fields) {
    const ParamSpec& p = sweep_parameter(where, f);
    if (std::find(ps.begin(), ps.end(), &p) != ps.end())
      throw ConfigError(where + ": parameter " + squote(p.name) + " given twice");
    ps.push_back(&p);
  }
  return ps;
}

SweepDesign list_from_file(const fs::path& file) {
  std::error_code ec;
  std::ifstream in(file, std::ios::binary);
  if (!in || fs::is_directory(file, ec))
    throw ConfigError("--points-file: cannot open " + squote(file.string()));
  SweepDesign d;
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
      d.params = file_header(where, fields);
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

/// --partitions: one count for every axis ("3") or one per parameter of the bounds ("a=n,...").
std::vector<int> parse_partitions(const SweepBounds& b, const std::string& text) {
  if (trim(text).find('=') == std::string_view::npos)
    return std::vector<int>(b.params.size(), parse_count("--partitions", text, 1));
  Values counts;
  for (const auto& [p, v] : parse_assignments("--partitions", text))
    counts.emplace_back(p, parse_count("--partitions: " + p->name, v, 1));
  const auto c = align("--bounds", b.params, "--partitions", counts);
  return std::vector<int>(c.begin(), c.end());
}

/// The same limits and messages as the command line's reader of --samples.
std::size_t checked_samples(std::size_t n) {
  if (n == 0) throw ConfigError("--samples: must be at least 1, got 0");
  constexpr std::size_t kMaxSamples = 1000000000;
  if (n > kMaxSamples)
    throw ConfigError("--samples: must be between 1 and " + std::to_string(kMaxSamples) + ", got " +
                      std::to_string(n));
  return n;
}

/// A method option: its name (without dashes), where SweepOptions holds its text, the methods
/// that use it and whether they need it (list needs one of its two).
struct MethodOption {
  const char* name;
  std::optional<std::string> SweepOptions::*text;
  std::vector<std::string> users;
  bool needed;
};

/// In the order their misuse is reported (by name), then needed in the order of each method.
const std::vector<MethodOption>& method_options() {
  static const std::vector<MethodOption> m{
      {"bounds", &SweepOptions::bounds, {"grid", "lhs"}, true},
      {"center", &SweepOptions::center, {"centered"}, true},
      {"from", &SweepOptions::from, {"vector"}, true},
      {"partitions", &SweepOptions::partitions, {"grid"}, true},
      {"points", &SweepOptions::points, {"list"}, false},
      {"points-file", &SweepOptions::points_file, {"list"}, false},
      {"step-sizes", &SweepOptions::step_sizes, {"centered"}, true},
      {"steps", &SweepOptions::steps, {"vector"}, true},
      {"steps-per-axis", &SweepOptions::steps_per_axis, {"centered"}, true},
      {"to", &SweepOptions::to, {"vector"}, true}};
  return m;
}

/// The options each method needs, in the order it reads them.
std::vector<std::string> needed_options(const std::string& method) {
  if (method == "vector") return {"from", "to", "steps"};
  if (method == "centered") return {"center", "step-sizes", "steps-per-axis"};
  if (method == "grid") return {"bounds", "partitions"};
  if (method == "lhs") return {"bounds"};
  return {};
}

const std::string& text_of(const SweepOptions& o, const std::string& name) {
  for (const auto& m : method_options())
    if (name == m.name) return *(o.*m.text);
  throw std::logic_error("sweep: no option " + name);
}

}  // namespace

const std::vector<std::string>& sweep_methods() {
  static const std::vector<std::string> m{"list", "vector", "centered", "grid", "lhs"};
  return m;
}

void check_sweep_method(const std::string& method) {
  if (!text::contains(sweep_methods(), method))
    throw ConfigError("--method: unknown method " + squote(method) + " (valid: " + text::join(sweep_methods()) +
                      ")");
}

std::string sweep_usage_problem(const SweepOptions& o) {
  for (const auto& m : method_options())
    if ((o.*m.text).has_value() && !text::contains(m.users, o.method))
      return "--" + std::string(m.name) + " is not used by --method " + o.method + " (it is for --method " +
             text::join(m.users) + ")";
  if (o.samples_given && o.method != "lhs")
    return "--samples is not used by --method " + o.method + " (it is for --method lhs)";
  if (o.method == "list" && o.points.has_value() == o.points_file.has_value())
    return "--method list needs exactly one of --points and --points-file";
  for (const auto& name : needed_options(o.method))
    for (const auto& m : method_options())
      if (name == m.name && !(o.*m.text).has_value()) return "--method " + o.method + " needs --" + name;
  return {};
}

const ParamSpec& sweep_parameter(const std::string& opt, std::string_view name) {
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
      throw ConfigError(opt + ": ambiguous parameter " + squote(name) + " (" + text::join(matches) + ")");
  }
  if (!p)
    throw ConfigError(opt + ": unknown parameter " + squote(name) +
                      " (a section.key name, see 'varp sweep --help')");
  if (p->type != ParamType::number || !p->number)
    throw ConfigError(opt + ": " + squote(p->name) + " is not a numeric parameter (" + value_hint(p->type) +
                      "); a sweep varies real-valued parameters only");
  return *p;
}

SweepBounds parse_sweep_bounds(const std::string& text) {
  SweepBounds b;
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

SweepDesign vector_design(const std::vector<const ParamSpec*>& params, const std::vector<double>& from,
                          const std::vector<double>& to, int steps) {
  SweepDesign d;
  d.params = params;
  for (int k = 0; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    std::vector<double> pt;
    for (std::size_t i = 0; i < from.size(); ++i) pt.push_back(lerp(from[i], to[i], s));
    d.points.push_back(std::move(pt));
  }
  return d;
}

SweepDesign centered_design(const std::vector<const ParamSpec*>& params, const std::vector<double>& center,
                            const std::vector<double>& step_sizes, int steps_per_axis) {
  for (std::size_t i = 0; i < step_sizes.size(); ++i)
    if (!(step_sizes[i] > 0.0))
      throw ConfigError("--step-sizes: must be positive, got " + format_number(step_sizes[i]) + " for " +
                        params[i]->name);
  SweepDesign d;
  d.params = params;
  d.points.push_back(center);
  const int k = steps_per_axis;
  for (std::size_t i = 0; i < center.size(); ++i)
    for (int j = -k; j <= k; ++j) {
      if (j == 0) continue;
      std::vector<double> pt = center;
      pt[i] = center[i] + j * step_sizes[i];
      d.points.push_back(std::move(pt));
    }
  return d;
}

SweepDesign grid_design(const SweepBounds& b, const std::vector<int>& n) {
  std::size_t total = 1;
  for (const int k : n) {
    total *= static_cast<std::size_t>(k + 1);
    if (total > 100000000) throw ConfigError("--partitions: the grid has more than 10^8 points");
  }
  SweepDesign d;
  d.params = b.params;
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

SweepDesign lhs_design(const SweepBounds& b, std::size_t samples, std::uint64_t seed) {
  SweepDesign d;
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

SweepDesign make_sweep_design(const SweepOptions& o) {
  check_sweep_method(o.method);
  if (const std::string why = sweep_usage_problem(o); !why.empty()) throw ConfigError(why);
  const auto text = [&](const char* name) -> const std::string& { return text_of(o, name); };
  if (o.method == "list") return o.points ? list_from_points(*o.points) : list_from_file(*o.points_file);
  if (o.method == "vector") {
    const Values from = parse_values("--from", text("from")), to = parse_values("--to", text("to"));
    const int steps = parse_count("--steps", text("steps"), 1);
    const auto params = params_of(from);
    return vector_design(params, align("--from", params, "--from", from), align("--from", params, "--to", to),
                         steps);
  }
  if (o.method == "centered") {
    const Values center = parse_values("--center", text("center"));
    const Values sizes = parse_values("--step-sizes", text("step-sizes"));
    const int k = parse_count("--steps-per-axis", text("steps-per-axis"), 1);
    const auto params = params_of(center);
    return centered_design(params, align("--center", params, "--center", center),
                           align("--center", params, "--step-sizes", sizes), k);
  }
  const SweepBounds b = parse_sweep_bounds(text("bounds"));
  if (o.method == "grid") return grid_design(b, parse_partitions(b, text("partitions")));
  return lhs_design(b, checked_samples(o.samples), o.seed);
}

void check_sweep_responses(const std::vector<std::string>& responses) {
  const auto& valid = metric_names();
  std::vector<std::string> seen;
  for (const std::string& r : responses) {
    if (!text::contains(valid, r))
      throw ConfigError("--responses: unknown response " + squote(r) + " (valid: " + text::join(valid) + ")");
    if (text::contains(seen, r)) throw ConfigError("--responses: " + squote(r) + " given twice");
    seen.push_back(r);
  }
}

std::string sweep_point_text(const SweepDesign& d, std::size_t k) {
  std::string s;
  for (std::size_t i = 0; i < d.params.size(); ++i)
    s += (i ? "," : "") + d.params[i]->name + "=" + format_number(d.points[k][i]);
  return s;
}

}  // namespace varp::studies
