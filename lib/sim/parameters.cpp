#include "varp/sim/parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>
#include <utility>

#include "varp/control/hover_push.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/suggest.hpp"
#include "varp/sim/text.hpp"
#include "varp/integrators/scheme_info.hpp"
#include "varp/version.hpp"

namespace varp {

// ---------------------------------------------------------------------------------------------
// Text helpers
// ---------------------------------------------------------------------------------------------


namespace {

std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = s.find(sep, start);
    parts.push_back(s.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start));
    if (k == std::string_view::npos) break;
    start = k + 1;
  }
  return parts;
}

enum class NumParse { ok, malformed, non_finite };

/// Strict: the whole (trimmed) text is one decimal floating-point number, optionally signed.
NumParse parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return NumParse::malformed;
  }
  if (s.empty()) return NumParse::malformed;
  const char* first = s.data();
  const char* last = first + s.size();
  const auto [p, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::invalid_argument || p != last) return NumParse::malformed;
  if (ec == std::errc::result_out_of_range) {
    // Overflow (not finite) or underflow to a subnormal or zero (a valid, tiny number).
    const std::string tmp(s);
    const double v = std::strtod(tmp.c_str(), nullptr);
    if (!std::isfinite(v) || std::fabs(v) >= 1.0) return NumParse::non_finite;
    out = v;
    return NumParse::ok;
  }
  return std::isfinite(out) ? NumParse::ok : NumParse::non_finite;
}

std::string opt(const char* name) { return std::string("--") + name; }

[[noreturn]] void bad_value(const char* name, const std::string& msg) {
  throw ConfigError(opt(name) + ": " + msg);
}

std::string squote(std::string_view s) { return text::quoted(s); }

double parse_number(const char* name, const std::string& s) { return parse_number_text(name, s); }

enum class IntParse { ok, malformed, out_of_range };

/// Strict: the whole (trimmed) text is one decimal integer, optionally signed (a '-' only where Int
/// is signed).
template <class Int>
IntParse parse_integer(std::string_view s, Int& out) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return IntParse::malformed;
  }
  if (s.empty()) return IntParse::malformed;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::invalid_argument || p != s.data() + s.size()) return IntParse::malformed;
  return ec == std::errc::result_out_of_range ? IntParse::out_of_range : IntParse::ok;
}

int parse_int(const char* name, const std::string& s) {
  return static_cast<int>(
      parse_integer_text(name, s, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

std::uint64_t parse_u64(const char* name, const std::string& s) { return parse_unsigned_text(name, s); }

bool parse_bool(const char* name, const std::string& s) {
  const std::string_view t = trim(s);
  if (t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  bad_value(name, "expected true, false, 1 or 0, got " + squote(s));
}

/// "" on success, else the reason (without the option name).
std::string vec3_from(std::string_view s, Vec3& out) {
  const auto parts = split(s, ',');
  if (parts.size() == 3) {
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      double x = 0.0;
      const NumParse r = parse_double(parts[static_cast<std::size_t>(i)], x);
      if (r == NumParse::non_finite)
        return squote(trim(parts[static_cast<std::size_t>(i)])) + " is not a finite number (in " +
               squote(trim(s)) + ")";
      if (r == NumParse::malformed) ok = false;
      out[i] = x;
    }
    if (ok) return {};
  }
  return "expected 3 comma-separated numbers, got " + squote(s);
}

Vec3 parse_vec3(const char* name, const std::string& s) {
  Vec3 v;
  if (const std::string err = vec3_from(s, v); !err.empty()) bad_value(name, err);
  return v;
}

/// Items of a ';'- or ','-separated list; an all-blank text is the empty list.
std::vector<std::string_view> list_items(const char* name, const std::string& s, char sep) {
  if (trim(s).empty()) return {};
  auto items = split(s, sep);
  for (std::size_t k = 0; k < items.size(); ++k)
    if (trim(items[k]).empty())
      bad_value(name, "item " + std::to_string(k + 1) + " is empty in " + squote(s));
  return items;
}

std::vector<Vec3> parse_vec3_list(const char* name, const std::string& s) {
  std::vector<Vec3> out;
  const auto items = list_items(name, s, ';');
  for (std::size_t k = 0; k < items.size(); ++k) {
    Vec3 v;
    if (const std::string err = vec3_from(items[k], v); !err.empty())
      bad_value(name, "item " + std::to_string(k + 1) + ": " + err);
    out.push_back(v);
  }
  return out;
}

std::vector<double> parse_number_list(const char* name, const std::string& s) {
  std::vector<double> out;
  const auto items = list_items(name, s, ',');
  for (std::size_t k = 0; k < items.size(); ++k) {
    double x = 0.0;
    switch (parse_double(items[k], x)) {
      case NumParse::ok: out.push_back(x); continue;
      case NumParse::non_finite:
        bad_value(name, "item " + std::to_string(k + 1) + ": " + squote(trim(items[k])) +
                            " is not a finite number");
      case NumParse::malformed:
        bad_value(name, "expected comma-separated numbers, got " + squote(s));
    }
  }
  return out;
}

std::vector<Impulse> parse_impulses(const char* name, const std::string& s) {
  std::vector<Impulse> out;
  const auto items = list_items(name, s, ';');
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string where = "item " + std::to_string(k + 1) + ": ";
    const auto parts = split(items[k], ':');
    if (parts.size() != 2 && parts.size() != 3)
      bad_value(name, where + "expected 't:fx,fy,fz' or 't:fx,fy,fz:duration', got " +
                          squote(trim(items[k])));
    Impulse imp;
    const auto number = [&](std::string_view text, const char* what) {
      double x = 0.0;
      const NumParse r = parse_double(text, x);
      if (r == NumParse::non_finite)
        bad_value(name, where + squote(trim(text)) + " is not a finite number");
      if (r == NumParse::malformed)
        bad_value(name, where + "expected " + what + ", got " + squote(trim(text)) + " in " +
                            squote(trim(items[k])));
      return x;
    };
    imp.t_hit = number(parts[0], "a time (s)");
    if (const std::string err = vec3_from(parts[1], imp.F); !err.empty())
      bad_value(name, where + "force: " + err);
    if (parts.size() == 3) imp.duration = number(parts[2], "a duration (s)");
    out.push_back(imp);
  }
  return out;
}

/// "x,y,z,radius" or "x,y,z,radius,Cr,lr" per item (m, m, rad/s^2, m); ranges are the row's check.
std::vector<SphereSpec> parse_spheres(const char* name, const std::string& s) {
  std::vector<SphereSpec> out;
  const auto items = list_items(name, s, ';');
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string where = "item " + std::to_string(k + 1);
    const auto parts = split(items[k], ',');
    if (parts.size() != 4 && parts.size() != 6)
      bad_value(name, where + " " + squote(trim(items[k])) +
                          " needs 4 or 6 numbers (x,y,z,radius or x,y,z,radius,Cr,lr), got " +
                          std::to_string(parts.size()));
    double x[6] = {};
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const NumParse r = parse_double(parts[i], x[i]);
      if (r == NumParse::non_finite)
        bad_value(name, where + ": " + squote(trim(parts[i])) + " is not a finite number (in " +
                            squote(trim(items[k])) + ")");
      if (r == NumParse::malformed)
        bad_value(name, where + ": expected a number, got " + squote(trim(parts[i])) + " in " +
                            squote(trim(items[k])));
    }
    SphereSpec o;
    o.c_W = Vec3(x[0], x[1], x[2]);
    o.radius_m = x[3];
    if (parts.size() == 6) {
      o.Cr = x[4];
      o.lr = x[5];
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace

double parse_number_text(const std::string& name, const std::string& s) {
  double x = 0.0;
  switch (parse_double(s, x)) {
    case NumParse::ok: return x;
    case NumParse::non_finite: bad_value(name.c_str(), squote(trim(s)) + " is not a finite number");
    case NumParse::malformed: break;
  }
  bad_value(name.c_str(), "expected a number, got " + squote(s));
}

long long parse_integer_text(const std::string& name, const std::string& s, long long lo, long long hi) {
  long long n = 0;
  const IntParse r = parse_integer(s, n);
  if (r == IntParse::malformed) bad_value(name.c_str(), "expected an integer, got " + squote(s));
  if (r == IntParse::out_of_range || n < lo || n > hi)
    bad_value(name.c_str(), "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) +
                                ", got " + squote(trim(s)));
  return n;
}

std::uint64_t parse_unsigned_text(const std::string& name, const std::string& s) {
  std::uint64_t n = 0;
  const IntParse r = parse_integer(s, n);
  if (r == IntParse::malformed) bad_value(name.c_str(), "expected a non-negative integer, got " + squote(s));
  if (r == IntParse::out_of_range)
    bad_value(name.c_str(), "expected a non-negative integer up to " +
                                std::to_string(std::numeric_limits<std::uint64_t>::max()) + ", got " +
                                squote(trim(s)));
  return n;
}

namespace {

std::string vec3_text(const Vec3& v) {
  return format_number(v.x()) + "," + format_number(v.y()) + "," + format_number(v.z());
}

std::string vec3_list_text(const std::vector<Vec3>& l) {
  std::string s;
  for (const auto& v : l) s += (s.empty() ? "" : "; ") + vec3_text(v);
  return s;
}

std::string number_list_text(const std::vector<double>& l) {
  std::string s;
  for (const double x : l) s += (s.empty() ? "" : ", ") + format_number(x);
  return s;
}

std::string impulses_text(const std::vector<Impulse>& l) {
  std::string s;
  for (const auto& i : l) {
    s += (s.empty() ? "" : "; ") + format_number(i.t_hit) + ":" + vec3_text(i.F);
    if (i.duration != 0.0) s += ":" + format_number(i.duration);
  }
  return s;
}

/// A sphere with one of Cr, lr of its own (set from code) is written with both, the other the default's.
std::string spheres_text(const ObstacleOptions& obs) {
  std::string s;
  for (const auto& o : obs.spheres) {
    s += (s.empty() ? "" : "; ") + vec3_text(o.c_W) + "," + format_number(o.radius_m);
    if (o.Cr || o.lr) s += "," + format_number(o.Cr.value_or(obs.Cr)) + "," + format_number(o.lr.value_or(obs.lr));
  }
  return s;
}

const char* tau2_frame_name(Tau2Frame f) { return f == Tau2Frame::world ? "world" : "body"; }

Tau2Frame parse_tau2_frame(const char* name, const std::string& s) {
  const std::string_view t = trim(s);
  if (t == "world") return Tau2Frame::world;
  if (t == "body") return Tau2Frame::body;
  bad_value(name, "expected world or body, got " + squote(s));
}

const char* rotor_spin_name(RotorSpin r) { return r == RotorSpin::paper ? "paper" : "physical"; }

RotorSpin parse_rotor_spin(const char* name, const std::string& s) {
  const std::string_view t = trim(s);
  if (t == "paper") return RotorSpin::paper;
  if (t == "physical") return RotorSpin::physical;
  bad_value(name, "expected paper or physical, got " + squote(s));
}

const char* target_mode_name(TargetMode m) {
  switch (m) {
    case TargetMode::fixed: return "fixed";
    case TargetMode::on_approach: return "on_approach";
    case TargetMode::timed: return "timed";
  }
  return "?";
}

TargetMode parse_target_mode(const char* name, const std::string& s) {
  const std::string_view t = trim(s);
  if (t == "fixed") return TargetMode::fixed;
  if (t == "on_approach") return TargetMode::on_approach;
  if (t == "timed") return TargetMode::timed;
  bad_value(name, "expected fixed, on_approach or timed, got " + squote(s));
}

const std::vector<std::string>& turbulence_names() {
  static const std::vector<std::string> names{"none", "light", "moderate", "severe"};
  return names;
}

const char* turbulence_name(Turbulence t) {
  return turbulence_names()[static_cast<std::size_t>(t)].c_str();
}

Turbulence parse_turbulence(const char* name, const std::string& s) {
  const std::string_view t = trim(s);
  const auto& names = turbulence_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (t == names[k]) return static_cast<Turbulence>(k);
  bad_value(name, "unknown turbulence level " + squote(t) + " (valid: none, light, moderate, severe)" +
                      text::did_you_mean(t, names));
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string opt_text(const std::optional<double>& x) { return x ? format_number(*x) : std::string(); }

// ---------------------------------------------------------------------------------------------
// Row checks: each a callable check(name, value) for the value of one row, throwing
// ConfigError("--name: ...") for a value out of its range.
// ---------------------------------------------------------------------------------------------

[[noreturn]] void invalid(const char* name, const std::string& msg) { bad_value(name, msg); }

/// A row without a check of its own: its parser accepts only valid values, or a cross check
/// (cross_checks()) relates it to another parameter.
struct Unchecked {};
constexpr Unchecked any;

struct Positive {
  void operator()(const char* name, double x) const {
    if (!(x > 0.0) || !std::isfinite(x))
      invalid(name, "must be positive and finite, got " + format_number(x));
  }
};
constexpr Positive positive;

struct NonNegative {
  void operator()(const char* name, double x) const {
    if (!(x >= 0.0) || !std::isfinite(x))
      invalid(name, "must be non-negative and finite, got " + format_number(x));
  }
  void operator()(const char* name, int n) const {
    if (n < 0) invalid(name, "must be non-negative, got " + std::to_string(n));
  }
};
constexpr NonNegative non_negative;

/// An integer count from 0 to a bound (a count that sizes an allocation).
struct CountAtMost {
  int most;
  void operator()(const char* name, int n) const {
    if (n < 0 || n > most)
      invalid(name, "must be an integer from 0 to " + std::to_string(most) + ", got " + std::to_string(n));
  }
};
/// obstacles.random_count: at most 1000 random spheres (each is a term of the field at every step).
constexpr CountAtMost random_sphere_count{1000};

/// Every component finite (a vector, or every vector of a list). The parsers accept only finite
/// numbers: this guards values set from code.
struct Finite {
  void operator()(const char* name, const Vec3& v) const {
    if (!v.allFinite()) invalid(name, "must be finite, got " + vec3_text(v));
  }
  void operator()(const char* name, const std::vector<Vec3>& list) const {
    for (std::size_t k = 0; k < list.size(); ++k)
      if (!list[k].allFinite())
        invalid(name, "item " + std::to_string(k + 1) + " must be finite, got " + vec3_text(list[k]));
  }
};
constexpr Finite finite;

struct NonNegativeComponents {
  void operator()(const char* name, const Vec3& v) const {
    if (!v.allFinite() || !(v.minCoeff() >= 0.0))
      invalid(name, "components must be non-negative and finite, got " + vec3_text(v));
  }
};
constexpr NonNegativeComponents non_negative_components;

struct AtLeast {
  int min;
  void operator()(const char* name, int n) const {
    if (n < min) invalid(name, "must be at least " + std::to_string(min) + ", got " + std::to_string(n));
  }
};
constexpr AtLeast at_least(int min) { return AtLeast{min}; }

/// x in the interval as the message shows it ("[0, 90)", "(0, pi)"): its brackets say which end
/// points belong to it. NaN is outside every interval.
struct Within {
  double lo, hi;
  const char* shown;
  void operator()(const char* name, double x) const {
    const std::string_view iv(shown);
    const bool above = iv.front() == '[' ? x >= lo : x > lo;
    const bool below = iv.back() == ']' ? x <= hi : x < hi;
    if (!(above && below)) invalid(name, "must be in " + std::string(iv) + ", got " + format_number(x));
  }
};
constexpr Within within(double lo, double hi, const char* shown) { return Within{lo, hi, shown}; }

/// The lowest wind.speed_floor (m/s): below it the time scales L / V of calm air run to hours
/// (L_u = 67 m at 1 cm/s is 1.9 h), a realisation that hardly changes within a flight.
constexpr double kMinSpeedFloor = 0.01;

/// A name of a registry (laws, plants, integrators), read when the check runs (laws may be
/// registered at run time).
struct OneOf {
  const std::vector<std::string>& (*names)();
  const char* what;  // "control law": "unknown control law 'x' (valid: ...)"
  void operator()(const char* name, const std::string& value) const {
    const auto& valid = names();
    if (std::find(valid.begin(), valid.end(), value) == valid.end())
      invalid(name, std::string("unknown ") + what + " " + squote(value) + " (valid: " + joined(valid) + ")");
  }
};
constexpr OneOf one_of(const std::vector<std::string>& (*names)(), const char* what) {
  return OneOf{names, what};
}

struct ShiftTimes {
  void operator()(const char* name, const std::vector<double>& times) const {
    for (std::size_t k = 0; k < times.size(); ++k) {
      const double t = times[k];
      if (!(t > 0.0) || !std::isfinite(t) || (k > 0 && !(t >= times[k - 1])))
        invalid(name, "must be positive, finite and non-decreasing, got " + squote(number_list_text(times)));
    }
  }
};
constexpr ShiftTimes positive_non_decreasing;

struct ImpulseFields {
  void operator()(const char* name, const std::vector<Impulse>& impulses) const {
    for (std::size_t k = 0; k < impulses.size(); ++k) {
      const Impulse& i = impulses[k];
      const std::string item = "impulse " + std::to_string(k + 1) + ": ";
      if (!(i.t_hit >= 0.0) || !std::isfinite(i.t_hit))
        invalid(name, item + "time must be non-negative and finite, got " + format_number(i.t_hit));
      if (!i.F.allFinite()) invalid(name, item + "force must be finite, got " + vec3_text(i.F));
      if (!(i.duration >= 0.0) || !std::isfinite(i.duration))
        invalid(name, item + "duration must be non-negative and finite, got " + format_number(i.duration));
    }
  }
};
constexpr ImpulseFields valid_impulses;

/// Every sphere: a finite centre, radius > 0, its own Cr >= 0 and lr > 0 (when given).
struct SphereFields {
  void operator()(const char* name, const std::vector<SphereSpec>& spheres) const {
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const SphereSpec& o = spheres[k];
      const std::string item = "item " + std::to_string(k + 1) + ": ";
      if (!o.c_W.allFinite()) invalid(name, item + "centre must be finite, got " + vec3_text(o.c_W));
      if (!(o.radius_m > 0.0) || !std::isfinite(o.radius_m))
        invalid(name, item + "radius must be positive and finite, got " + format_number(o.radius_m));
      if (o.Cr && (!(*o.Cr >= 0.0) || !std::isfinite(*o.Cr)))
        invalid(name, item + "Cr must be non-negative and finite, got " + format_number(*o.Cr));
      if (o.lr && (!(*o.lr > 0.0) || !std::isfinite(*o.lr)))
        invalid(name, item + "lr must be positive and finite, got " + format_number(*o.lr));
    }
  }
};
constexpr SphereFields valid_spheres;

/// Rotation vectors with finite components and an angle |r| <= pi (the principal range of Log).
struct RotationVectors {
  void operator()(const char* name, const std::vector<Vec3>& list) const {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string item = "item " + std::to_string(k + 1) + ": ";
      if (!list[k].allFinite()) invalid(name, item + "must be finite, got " + vec3_text(list[k]));
      if (list[k].norm() > so3::kPi)
        invalid(name, item + "the rotation angle |" + vec3_text(list[k]) + "| = " + format_number(list[k].norm()) +
                          " rad exceeds pi");
    }
  }
};
constexpr RotationVectors rotation_vectors;

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

/// The row check of `name`: check(name, field(cfg)); an unset optional (a model.* entry that is
/// the vehicle's) is not checked.
template <class Check, class Field>
std::function<void(const Config&)> row_check(const char* name, Check check, Field field) {
  return [=](const Config& c) {
    const auto& v = field(c);
    if constexpr (is_optional<std::decay_t<decltype(v)>>::value) {
      if (v) check(name, *v);
    } else {
      check(name, v);
    }
  };
}

template <class Field>
std::function<void(const Config&)> row_check(const char*, Unchecked, Field) {
  return {};
}

std::optional<std::pair<double, double>> search(double lo, double hi) { return std::make_pair(lo, hi); }

// One table entry per parameter. NAME is a string literal "section.key", FIELD the Config member,
// CHECK the row's check (above: positive, non_negative, finite, within(lo, hi, "[lo, hi)"), ...,
// or any).
#define VARP_FIELD(FIELD) [](const Config& c) -> const auto& { return c.FIELD; }
#define VARP_NUM_ROW(NAME, FIELD, DOC, CHECK, BOUNDS)                                         \
  ParamSpec{NAME, DOC, ParamType::number,                                                      \
            [](const Config& c) { return format_number(c.FIELD); },                            \
            [](Config& c, const std::string& s) { c.FIELD = parse_number(NAME, s); },          \
            [](Config& c) -> double* { return &c.FIELD; },                                     \
            row_check(NAME, CHECK, VARP_FIELD(FIELD)), BOUNDS}
#define VARP_NUM(NAME, FIELD, DOC, CHECK) VARP_NUM_ROW(NAME, FIELD, DOC, CHECK, std::nullopt)
// A gain an optimiser varies by default, with its default search interval [LO, HI].
#define VARP_GAIN(NAME, FIELD, DOC, CHECK, LO, HI) VARP_NUM_ROW(NAME, FIELD, DOC, CHECK, search(LO, HI))
#define VARP_PARAM(NAME, TYPE, DOC, FIELD, CHECK, GET, PARSE)                                  \
  ParamSpec{NAME, DOC, ParamType::TYPE, [](const Config& c) -> std::string { return GET; },    \
            [](Config& c, const std::string& s) { PARSE; }, nullptr,                           \
            row_check(NAME, CHECK, VARP_FIELD(FIELD)), std::nullopt}
#define VARP_VEC3(NAME, FIELD, DOC, CHECK) \
  VARP_PARAM(NAME, vec3, DOC, FIELD, CHECK, vec3_text(c.FIELD), c.FIELD = parse_vec3(NAME, s))
// model.FIELD: unset (empty text) = the vehicle's value. The number accessor (sweeps) sets it to
// the vehicle's value first, so that varying it starts from the vehicle.
#define VARP_MODEL(FIELD, DOC, CHECK)                                                          \
  ParamSpec{"model." #FIELD, DOC, ParamType::number,                                          \
            [](const Config& c) { return opt_text(c.model.FIELD); },                          \
            [](Config& c, const std::string& s) {                                             \
              if (trim(s).empty())                                                            \
                c.model.FIELD.reset();                                                        \
              else                                                                            \
                c.model.FIELD = parse_number("model." #FIELD, s);                             \
            },                                                                                \
            [](Config& c) -> double* {                                                        \
              if (!c.model.FIELD) c.model.FIELD = c.vehicle.FIELD;                            \
              return &*c.model.FIELD;                                                         \
            },                                                                                \
            row_check("model." #FIELD, CHECK, VARP_FIELD(model.FIELD)), std::nullopt}

// The parameter table: one row per parameter, in the order of config.ini. It is longer than a
// screen because it is a table (about 90 rows of one or two lines), not because it branches.
std::vector<ParamSpec> build_table() {
  const std::string integrators = joined(integrator_names());
  std::vector<ParamSpec> t{
      // [vehicle]: Table 1 of the paper and the assumptions of lib/include/varp/vehicle.hpp.
      VARP_NUM("vehicle.mass", vehicle.mass, "vehicle mass M_q (kg)", positive),
      VARP_NUM("vehicle.Jx", vehicle.Jx, "moment of inertia about body x (kg m^2)", positive),
      VARP_NUM("vehicle.Jy", vehicle.Jy, "moment of inertia about body y (kg m^2)", positive),
      VARP_NUM("vehicle.Jz", vehicle.Jz, "moment of inertia about body z (kg m^2)", positive),
      VARP_NUM("vehicle.b", vehicle.b, "rotor thrust coefficient b (N s^2)", positive),
      VARP_NUM("vehicle.gamma", vehicle.gamma, "rotor drag (yaw torque) coefficient gamma (N m s^2)",
               positive),
      VARP_NUM("vehicle.JR", vehicle.JR, "rotor inertia J_R (kg m^2)", non_negative),
      VARP_NUM("vehicle.r", vehicle.r, "arm length r (m)", positive),
      VARP_NUM("vehicle.g", vehicle.g, "gravitational acceleration g (m/s^2)", positive),
      VARP_VEC3("vehicle.drag", vehicle.drag, "translational drag diag(Gamma) x,y,z (kg/s)",
                non_negative_components),
      VARP_NUM("vehicle.w_min", vehicle.w_min, "lowest realizable rotor speed (rad/s; rpm = 9.549 x rad/s)",
               non_negative),
      VARP_NUM("vehicle.w_max", vehicle.w_max, "highest realizable rotor speed (rad/s; rpm = 9.549 x rad/s)",
               any),  // > w_min
      VARP_NUM("vehicle.body_radius", vehicle.body_radius,
               "radius of the sphere enclosing the vehicle, for the clearance to obstacles (m)",
               non_negative),
      VARP_NUM("vehicle.motor_tau", vehicle.motor_tau,
               "first-order motor time constant of the rotors plant (s); 0 = instantaneous",
               non_negative),
      VARP_PARAM("vehicle.rotor_spin", choice,
                 "rotor momentum signs: paper (eq. 26 as written) | physical (consistent with the "
                 "yaw torque; matters with motor dynamics)",
                 vehicle.rotor_spin, any, rotor_spin_name(c.vehicle.rotor_spin),
                 c.vehicle.rotor_spin = parse_rotor_spin("vehicle.rotor_spin", s)),
      // [model]: the controller's copy of the vehicle parameters (config.hpp ModelOverrides).
      VARP_MODEL(mass, "controller's vehicle mass (kg); empty = vehicle.mass", positive),
      VARP_MODEL(Jx, "controller's inertia about body x (kg m^2); empty = vehicle.Jx", positive),
      VARP_MODEL(Jy, "controller's inertia about body y (kg m^2); empty = vehicle.Jy", positive),
      VARP_MODEL(Jz, "controller's inertia about body z (kg m^2); empty = vehicle.Jz", positive),
      VARP_MODEL(b, "controller's thrust coefficient (N s^2); empty = vehicle.b", positive),
      VARP_MODEL(gamma, "controller's rotor drag coefficient (N m s^2); empty = vehicle.gamma", positive),
      VARP_MODEL(JR, "controller's rotor inertia (kg m^2); empty = vehicle.JR", non_negative),
      VARP_MODEL(r, "controller's arm length (m); empty = vehicle.r", positive),
      VARP_MODEL(g, "controller's gravitational acceleration (m/s^2); empty = vehicle.g", positive),
      VARP_PARAM("model.drag", vec3, "controller's drag diag(Gamma) x,y,z (kg/s); empty = vehicle.drag",
                 model.drag, non_negative_components, c.model.drag ? vec3_text(*c.model.drag) : std::string(),
                 if (trim(s).empty()) c.model.drag.reset(); else c.model.drag = parse_vec3("model.drag", s)),
      // [gains]: eqs. (61), (63), (65), (67). The attractions, the throttle sensitivity, the friction
      // and the geometric controller's four gains must be positive: at 0 the law loses the channel
      // (C1: attitude, C2: horizontal position, Ceta: altitude, mu: angular damping) and a flight
      // never settles. The velocity term kv and the attitude feedback kappa may be 0 (off).
      VARP_GAIN("gains.C1", gains.C1, "attitude attraction C1, eq. (65) (1/s^2)", positive, 0.2, 40.0),
      VARP_GAIN("gains.l1", gains.l1, "attitude Gaussian width l1, eq. (65) (rad^2)", positive, 0.05,
                20.0),
      VARP_GAIN("gains.C2", gains.C2, "positional steering C2, eq. (67) (1/(m s^2))", positive, 1e-3,
                0.5),
      VARP_GAIN("gains.l2", gains.l2, "positional Gaussian width l2, eq. (67) (m^2)", positive, 2.0,
                2000.0),
      VARP_GAIN("gains.Ceta", gains.Ceta, "throttle sensitivity C_eta, eq. (63) (1/m)", positive, 0.01,
                2.0),
      VARP_GAIN("gains.mu", gains.mu, "angular friction mu, eq. (61) (1/s)", positive, 0.05, 10.0),
      VARP_GAIN("gains.kv", gains.kv,
                "double-varp-damped: velocity term, steering vector eps - kv v (s)", non_negative, 0.2, 20.0),
      VARP_GAIN("gains.kappa", gains.kappa,
                "so3-varp-full: attitude error feedback kappa, eq. (35) (1/s^2)", non_negative, 0.05, 20.0),
      VARP_NUM("gains.se3_kx", se3.kx, "geometric-se3: position gain kx (N/m)", positive),
      VARP_NUM("gains.se3_kv", se3.kv, "geometric-se3: velocity gain kv (N s/m)", positive),
      VARP_NUM("gains.se3_kR", se3.kR, "geometric-se3: attitude gain kR (N m/rad)", positive),
      VARP_NUM("gains.se3_kW", se3.kW, "geometric-se3: angular-velocity gain kW (N m s/rad)",
               positive),
      // [controller]
      VARP_PARAM("controller.law", text, "control law: " + joined(law_names()), controller.law,
                 one_of(law_names, "control law"), c.controller.law, c.controller.law = std::string(trim(s))),
      VARP_PARAM("controller.plant", choice,
                 "plant: ideal (command acts exactly, eq. 68) | rotors (allocation, band, motors, eq. 26)",
                 controller.plant, one_of(plant_names, "plant"), c.controller.plant,
                 c.controller.plant = std::string(trim(s))),
      VARP_PARAM("controller.tau2_frame", choice,
                 "frame of tau_2: world (eq. 67 as printed) | body (frame-consistent)",
                 controller.tau2_frame, any, tau2_frame_name(c.controller.tau2_frame),
                 c.controller.tau2_frame = parse_tau2_frame("controller.tau2_frame", s)),
      VARP_NUM("controller.rate", controller.rate,
               "sampled controller: command computed at k / rate and held (Hz); 0 = continuous",
               non_negative),
      VARP_NUM("controller.delay", controller.delay,
               "sampled controller: the command of each sample acts this much later (s)", non_negative),
      // [sensor]: noise on the state a sampled controller sees (varp/loops/sensor_noise.hpp).
      VARP_NUM("sensor.position_sigma", sensor.position_sigma,
               "sampled controller: position noise, std. dev. per axis (m)", non_negative),
      VARP_NUM("sensor.velocity_sigma", sensor.velocity_sigma,
               "sampled controller: velocity noise, std. dev. per axis (m/s)", non_negative),
      VARP_NUM("sensor.attitude_sigma", sensor.attitude_sigma,
               "sampled controller: attitude noise, a rotation vector, std. dev. per axis (rad)",
               non_negative),
      VARP_NUM("sensor.rate_sigma", sensor.rate_sigma,
               "sampled controller: angular-velocity noise, std. dev. per axis (rad/s)", non_negative),
      // [init]
      VARP_VEC3("init.q", init.q, "initial position x,y,z (m), world frame", finite),
      VARP_VEC3("init.v", init.v, "initial velocity x,y,z (m/s), world frame (replaced if init.random)",
                finite),
      VARP_VEC3("init.rotvec", init.rotvec,
                "initial attitude R0 = Exp(rotvec), rotation vector (rad) (replaced if init.random)", finite),
      VARP_VEC3("init.omega", init.omega,
                "initial body angular velocity (rad/s) (replaced if init.random)", finite),
      VARP_PARAM("init.random", boolean,
                 "draw R0, omega and v from sim.seed (true|false)", init.random, any,
                 c.init.random ? "true" : "false", c.init.random = parse_bool("init.random", s)),
      VARP_NUM("init.tilt_max_deg", init.tilt_max_deg, "random initial tilt bound, in [0, 90) (deg)",
               within(0.0, 90.0, "[0, 90)")),
      VARP_NUM("init.yaw_max_deg", init.yaw_max_deg, "random initial yaw bound, in [0, 180] (deg)",
               within(0.0, 180.0, "[0, 180]")),
      VARP_NUM("init.omega_max", init.omega_max, "random initial angular speed bound (rad/s)",
               non_negative),
      VARP_NUM("init.v_max", init.v_max, "random initial speed bound (m/s)", non_negative),
      // [target]
      VARP_VEC3("target.q", target.q, "first (or only) target x,y,z (m), world frame", finite),
      VARP_PARAM("target.list", vec3_list, "further targets in order, 'x,y,z; x,y,z; ...' (m); empty = none",
                 target.list, finite, vec3_list_text(c.target.list),
                 c.target.list = parse_vec3_list("target.list", s)),
      VARP_PARAM("target.mode", choice,
                 "fixed | on_approach (shift within target.radius) | timed (shift at target.times)",
                 target.mode, any, target_mode_name(c.target.mode),
                 c.target.mode = parse_target_mode("target.mode", s)),
      VARP_NUM("target.radius", target.radius, "on_approach shift radius (m)", positive),
      VARP_PARAM("target.times", number_list,
                 "timed shift times 't1, t2, ...' (s); empty = random gaps from sim.seed",
                 target.times, positive_non_decreasing, number_list_text(c.target.times),
                 c.target.times = parse_number_list("target.times", s)),
      VARP_NUM("target.gap_min", target.gap_min, "shortest random gap between timed shifts (s)",
               positive),
      VARP_NUM("target.gap_max", target.gap_max, "longest random gap between timed shifts (s)",
               any),  // >= gap_min
      // [disturbance]
      VARP_PARAM("disturbance.impulses", impulse_list,
                 "impulsive forces 't:fx,fy,fz; ...' (s:N, world frame; optional ':duration' (s)); "
                 "empty = none",
                 disturbance.impulses, valid_impulses, impulses_text(c.disturbance.impulses),
                 c.disturbance.impulses = parse_impulses("disturbance.impulses", s)),
      VARP_NUM("disturbance.duration", disturbance.duration,
               "impulse duration dT_hit (s); 0 = one step sim.dt, eq. (72)", non_negative),
      VARP_PARAM("disturbance.random_count", integer,
                 "random impulses drawn from sim.seed, added to disturbance.impulses",
                 disturbance.random_count, non_negative, std::to_string(c.disturbance.random_count),
                 c.disturbance.random_count = parse_int("disturbance.random_count", s)),
      VARP_NUM("disturbance.random_t_min", disturbance.random_t_min,
               "random impulses: earliest onset time (s)", non_negative),
      VARP_NUM("disturbance.random_t_max", disturbance.random_t_max,
               "random impulses: latest onset time (s)", any),  // >= random_t_min
      VARP_NUM("disturbance.random_force", disturbance.random_force,
               "random impulses: each force component uniform in [-f, f], eq. (72) (N)", non_negative),
      // [wind]: docs/wind.md.
      VARP_VEC3("wind.mean", wind.mean, "mean wind velocity x,y,z (m/s), world frame; the drag acts on v - v_wind",
                finite),
      VARP_PARAM("wind.turbulence", choice,
                 "Dryden turbulence (MIL-F-8785C, low altitude): none | light | moderate | severe "
                 "(W20 = 15, 30, 45 kn), drawn from sim.seed",
                 wind.turbulence, any, turbulence_name(c.wind.turbulence),
                 c.wind.turbulence = parse_turbulence("wind.turbulence", s)),
      VARP_NUM("wind.altitude", wind.altitude,
               "height of the Dryden scales, in [3.048, 304.8] (10 to 1000 ft) (m)",
               within(10.0 * kFoot, 1000.0 * kFoot, "[3.048, 304.8]")),
      VARP_NUM("wind.speed_floor", wind.speed_floor,
               "turbulence passes at V = max(|wind.mean|, this): time scales L / V, at least 0.01 (m/s)",
               within(kMinSpeedFloor, std::numeric_limits<double>::infinity(), "[0.01, inf)")),
      VARP_NUM("wind.grid_dt", wind.grid_dt, "time step of the precomputed turbulence realisation (s)",
               positive),
      // [obstacles]: docs/obstacles.md.
      VARP_PARAM("obstacles.spheres", sphere_list,
                 "spherical obstacles 'x,y,z,radius; ...' or with their own strength and range "
                 "'x,y,z,radius,Cr,lr' (m, m, rad/s^2, m); empty = none",
                 obstacles.spheres, valid_spheres, spheres_text(c.obstacles),
                 c.obstacles.spheres = parse_spheres("obstacles.spheres", s)),
      VARP_NUM("obstacles.Cr", obstacles.Cr,
               "repulsion strength of a sphere without its own, Cr exp(-s/lr) (rad/s^2)", non_negative),
      VARP_NUM("obstacles.lr", obstacles.lr, "repulsion range of a sphere without its own (m)", positive),
      VARP_PARAM("obstacles.random_count", integer,
                 "random spheres drawn per flight from sim.seed along the segment init.q -> target.q, "
                 "added to obstacles.spheres",
                 obstacles.random_count, random_sphere_count, std::to_string(c.obstacles.random_count),
                 c.obstacles.random_count = parse_int("obstacles.random_count", s)),
      VARP_NUM("obstacles.random_radius_min", obstacles.random_radius_min,
               "random spheres: smallest radius (m)", positive),
      VARP_NUM("obstacles.random_radius_max", obstacles.random_radius_max,
               "random spheres: largest radius (m)", any),  // >= random_radius_min (cross check)
      VARP_NUM("obstacles.random_spread", obstacles.random_spread,
               "random spheres: largest distance of a centre from the segment init.q -> target.q (m)",
               non_negative),
      ParamSpec{"obstacles.random_keep_out",
                "random spheres: smallest clearance from every target (m); empty = lr ln(2 N Cr / (C2 "
                "arrive_tol)) (0 if negative), where the N spheres move the equilibrium by at most arrive_tol / 2",
                ParamType::number, [](const Config& c) { return opt_text(c.obstacles.random_keep_out); },
                [](Config& c, const std::string& s) {
                  if (trim(s).empty())
                    c.obstacles.random_keep_out.reset();
                  else
                    c.obstacles.random_keep_out = parse_number("obstacles.random_keep_out", s);
                },
                [](Config& c) -> double* {
                  if (!c.obstacles.random_keep_out) c.obstacles.random_keep_out = random_keep_out_m(c);
                  return &*c.obstacles.random_keep_out;
                },
                row_check("obstacles.random_keep_out", non_negative, VARP_FIELD(obstacles.random_keep_out)),
                std::nullopt},
      VARP_NUM("obstacles.random_start_keep_out", obstacles.random_start_keep_out,
               "random spheres: smallest clearance from the start (m); 0 = outside it", non_negative),
      VARP_NUM("obstacles.random_separation", obstacles.random_separation,
               "random spheres: smallest gap between two of their surfaces (m); 0 = they may overlap",
               non_negative),
      // [attitude]: forbidden attitudes in VARP_1 (docs/obstacles.md).
      VARP_PARAM("attitude.forbidden", vec3_list,
                 "forbidden attitudes as rotation vectors 'rx,ry,rz; ...' (rad, angle <= pi); empty = none",
                 attitude.forbidden, rotation_vectors, vec3_list_text(c.attitude.forbidden),
                 c.attitude.forbidden = parse_vec3_list("attitude.forbidden", s)),
      VARP_NUM("attitude.Cr", attitude.Cr,
               "repulsion strength of a forbidden attitude, Cr exp(-d/lr), eq. (19) (rad^2/s^2)", non_negative),
      VARP_NUM("attitude.lr", attitude.lr, "repulsion range of a forbidden attitude, eq. (19) (rad)", positive),
      // [sim]
      VARP_PARAM("sim.integrator", choice, "integration scheme: " + integrators, sim.integrator,
                 one_of(integrator_names, "integrator"), c.sim.integrator,
                 c.sim.integrator = std::string(trim(s))),
      VARP_NUM("sim.dt", sim.dt, "time step (s) (initial step for adaptive schemes)", positive),
      VARP_NUM("sim.tf", sim.tf, "final time (s)", positive),
      VARP_PARAM("sim.seed", integer, "seed of random target times and initial conditions", sim.seed, any,
                 std::to_string(c.sim.seed), c.sim.seed = parse_u64("sim.seed", s)),
      VARP_PARAM("sim.record_every", integer, "a trajectory row every N steps (and the last)",
                 sim.record_every, at_least(1), std::to_string(c.sim.record_every),
                 c.sim.record_every = parse_int("sim.record_every", s)),
      VARP_NUM("sim.arrive_tol", sim.arrive_tol, "settled when the distance stays below this (m)",
               positive),
      VARP_NUM("sim.max_dist", sim.max_dist, "diverged beyond this distance from the target (m)",
               positive),
      VARP_NUM("sim.trap_speed", sim.trap_speed,
               "trapped (with obstacles): speed below this for sim.trap_time, where the repulsion balances the attraction (m/s)",
               positive),
      VARP_NUM("sim.trap_time", sim.trap_time,
               "trapped: slow and away from the target for this long (s)", positive),
      VARP_NUM("sim.rtol", sim.rtol, "adaptive schemes: relative tolerance", positive),
      VARP_NUM("sim.atol", sim.atol, "adaptive schemes: absolute tolerance", positive),
      VARP_NUM("sim.dt_max", sim.dt_max, "adaptive schemes: largest step (s)", positive),
      VARP_NUM("sim.dt_min", sim.dt_min, "adaptive schemes: smallest step before failing (s)",
               positive),
      VARP_NUM("sim.psi_max", sim.psi_max,
               "exponential-coordinate charts: re-centre at |psi| = psi_max, in (0, pi) (rad)",
               within(0.0, so3::kPi, "(0, pi)")),
  };
  return t;
}

#undef VARP_FIELD
#undef VARP_NUM_ROW
#undef VARP_NUM
#undef VARP_GAIN
#undef VARP_PARAM
#undef VARP_VEC3
#undef VARP_MODEL

[[noreturn]] void unknown_parameter(std::string_view name) {
  throw ConfigError("unknown parameter " + squote(name) + text::did_you_mean(name, param_names()));
}

}  // namespace

const char* value_hint(ParamType t) {
  switch (t) {
    case ParamType::number: return "NUM";
    case ParamType::integer: return "INT";
    case ParamType::boolean: return "BOOL";
    case ParamType::vec3: return "X,Y,Z";
    case ParamType::vec3_list: return "X,Y,Z;...";
    case ParamType::number_list: return "T1,T2,...";
    case ParamType::impulse_list: return "T:FX,FY,FZ;...";
    case ParamType::sphere_list: return "X,Y,Z,R[,CR,LR];...";
    case ParamType::choice: return "NAME";
    case ParamType::text: return "NAME";
  }
  return "VALUE";
}

const std::vector<ParamSpec>& param_table() {
  static const std::vector<ParamSpec> table = build_table();
  return table;
}

const std::vector<std::string>& param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : param_table()) v.push_back(p.name);
    return v;
  }();
  return names;
}

const ParamSpec* find_param(std::string_view name) {
  for (const auto& p : param_table())
    if (p.name == name) return &p;
  return nullptr;
}

void set_param(Config& cfg, const std::string& name, const std::string& value) {
  const ParamSpec* p = find_param(name);
  if (!p) unknown_parameter(name);
  p->set(cfg, value);
}

std::string get_param(const Config& cfg, const std::string& name) {
  const ParamSpec* p = find_param(name);
  if (!p) unknown_parameter(name);
  return p->get(cfg);
}

// ---------------------------------------------------------------------------------------------
// Cross checks: the relations between parameters (each row's own range is its check)
// ---------------------------------------------------------------------------------------------

namespace {

void rotor_speeds_ordered(const Config& c) {
  const VehicleParams& p = c.vehicle;
  if (!(p.w_max > p.w_min) || !std::isfinite(p.w_max))
    invalid("vehicle.w_max", "must be finite and exceed vehicle.w_min = " + format_number(p.w_min) +
                                 ", got " + format_number(p.w_max));
}

/// The hover speed sqrt(M g / (2 b)) of the vehicle must be realizable.
void band_holds_hover(const Config& c) {
  const VehicleParams& p = c.vehicle;
  const double hover = p.hover_speed();
  if (hover >= p.w_min && hover <= p.w_max) return;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", hover);
  invalid(hover > p.w_max ? "vehicle.w_max" : "vehicle.w_min",
          "the band [w_min, w_max] = [" + format_number(p.w_min) + ", " + format_number(p.w_max) +
              "] rad/s excludes the hover speed " + buf + " rad/s");
}

void gaps_ordered(const Config& c) {
  const TargetOptions& t = c.target;
  if (!(t.gap_max >= t.gap_min) || !std::isfinite(t.gap_max))
    invalid("target.gap_max", "must be finite and at least target.gap_min = " + format_number(t.gap_min) +
                                  ", got " + format_number(t.gap_max));
}

void random_times_ordered(const Config& c) {
  const DisturbanceOptions& d = c.disturbance;
  if (!(d.random_t_max >= d.random_t_min) || !std::isfinite(d.random_t_max))
    invalid("disturbance.random_t_max", "must be finite and at least disturbance.random_t_min = " +
                                            format_number(d.random_t_min) + ", got " +
                                            format_number(d.random_t_max));
}

void step_within_flight(const Config& c) {
  if (!(c.sim.dt <= c.sim.tf))
    invalid("sim.dt",
            "must not exceed sim.tf = " + format_number(c.sim.tf) + ", got " + format_number(c.sim.dt));
}

void step_limits_ordered(const Config& c) {
  if (!(c.sim.dt_min <= c.sim.dt_max))
    invalid("sim.dt_min", "must not exceed sim.dt_max = " + format_number(c.sim.dt_max) + ", got " +
                              format_number(c.sim.dt_min));
}

/// The largest number of steps a flight may ask for. A step count that does not fit (tf/dt of 1e20
/// or 1e300) would overflow the drivers' step counters and end a flight after zero steps.
constexpr double kMaxSteps = 1e12;

/// A flight must have a step count that fits: sim.tf / sim.dt steps of a fixed-step scheme, at
/// least sim.tf / sim.dt_max steps of an adaptive one (its step never exceeds dt_max).
void step_count_fits(const Config& c) {
  const SimOptions& sim = c.sim;
  const bool adaptive = scheme_info(sim.integrator).adaptive;
  const double h = adaptive ? sim.dt_max : sim.dt;
  const double n = sim.tf / h;
  if (n <= kMaxSteps) return;
  const std::string step = adaptive ? "sim.dt_max" : "sim.dt";
  throw ConfigError("--sim.tf, --" + step + ": the flight would take sim.tf / " + step + " = " +
                    format_number(sim.tf) + " / " + format_number(h) + " = " + text_number(n, 3) +
                    " steps, more than " + text_number(kMaxSteps, 3) + "; shorten --sim.tf or lengthen --" +
                    step);
}

/// The most commands a delay may keep in flight (delay * rate): the hold's queue is sized by it.
constexpr double kMaxDelaySamples = 1e4;

/// A delay needs a sampled controller, and its queue must stay small.
void delay_needs_rate(const Config& c) {
  const ControllerOptions& k = c.controller;
  if (k.delay > 0.0 && !(k.rate > 0.0))
    invalid("controller.delay", "needs a sampled controller: set --controller.rate (Hz) > 0 (the continuous "
                                "law has no delay), got delay " + format_number(k.delay) + " s");
  if (k.delay * k.rate > kMaxDelaySamples)
    invalid("controller.delay", format_number(k.delay) + " s is " + text_number(k.delay * k.rate, 3) +
                                    " sampling periods at --controller.rate = " + format_number(k.rate) +
                                    " Hz, more than " + text_number(kMaxDelaySamples, 3) + " commands in flight");
}

/// Sensor noise acts on the samples: it needs a sampled controller.
void noise_needs_rate(const Config& c) {
  if (c.controller.rate > 0.0 || !c.sensor.any()) return;
  const SensorOptions& n = c.sensor;
  const char* name = n.position_sigma > 0.0   ? "sensor.position_sigma"
                     : n.velocity_sigma > 0.0 ? "sensor.velocity_sigma"
                     : n.attitude_sigma > 0.0 ? "sensor.attitude_sigma"
                                              : "sensor.rate_sigma";
  invalid(name, "sensor noise acts on the samples of a sampled controller: set --controller.rate (Hz) > 0 "
                "(the continuous law sees the true state)");
}

/// A fixed-step scheme takes at most one sample per step: a faster rate would cut every step at
/// the samples, and sim.dt would no longer be the step asked for. Adaptive schemes take any rate
/// (sim.dt is only their first step); there the samples count as steps (step_count_fits).
void rate_fits_step(const Config& c) {
  const double rate = c.controller.rate;
  if (!(rate > 0.0)) return;
  const SimOptions& sim = c.sim;
  if (!scheme_info(sim.integrator).adaptive && rate * sim.dt > 1.0 + 1e-12)
    invalid("controller.rate", format_number(rate) + " Hz is above 1 / sim.dt = " + format_number(1.0 / sim.dt) +
                                   " Hz for the fixed-step scheme " + sim.integrator +
                                   ": lower --sim.dt to at most 1 / rate = " + format_number(1.0 / rate) +
                                   " s (or lower the rate)");
  if (rate * sim.tf > kMaxSteps)
    invalid("controller.rate", format_number(rate) + " Hz over sim.tf = " + format_number(sim.tf) + " s is " +
                                   text_number(rate * sim.tf, 3) + " samples, more than " +
                                   text_number(kMaxSteps, 3) + "; lower the rate or shorten --sim.tf");
}

/// The most samples a turbulence realisation may hold (three doubles each: 240 MB).
constexpr double kMaxWindSamples = 1e7;

/// The realisation of the turbulence over [0, sim.tf + margin] must fit in memory.
void wind_grid_fits(const Config& c) {
  if (c.wind.turbulence == Turbulence::none) return;
  const double n = (c.sim.tf + kWindMargin) / c.wind.grid_dt;
  if (n <= kMaxWindSamples) return;
  throw ConfigError("--wind.grid_dt, --sim.tf: the turbulence realisation would hold (sim.tf + " +
                    format_number(kWindMargin) + " s) / wind.grid_dt = " + text_number(n, 3) +
                    " samples, more than " + text_number(kMaxWindSamples, 3) +
                    "; lengthen --wind.grid_dt or shorten --sim.tf");
}

/// The grid of the realisation resolves the shortest time scale of the turbulence it samples:
/// wind.grid_dt <= T_min / 10, T_min = min(L_u, L_v, L_w) / V (docs/wind.md).
void wind_grid_resolves(const Config& c) {
  const WindOptions& w = c.wind;
  if (w.turbulence == Turbulence::none) return;
  const double L = dryden_low_altitude(w.turbulence, w.altitude).length.minCoeff(), V = w.advection_speed();
  const double T_min = L / V;
  if (w.grid_dt <= T_min / 10.0) return;
  throw ConfigError("--wind.grid_dt: " + format_number(w.grid_dt) +
                    " s does not resolve the shortest turbulence time scale T_min = min(L_u, L_v, L_w) / V = " +
                    text_number(L, 4) + " m / " + text_number(V, 4) + " m/s = " + text_number(T_min, 4) +
                    " s (V = max(|wind.mean|, wind.speed_floor), L at wind.altitude = " + format_number(w.altitude) +
                    " m); use at most T_min / 10 = " + text_number(T_min / 10.0, 4) + " s");
}

/// No forbidden attitude pushes the level hover off the target by more than
/// kHoverPushFraction * sim.arrive_tol (hover_push.hpp): at its distance d_l to the nearest level
/// attitude, forbidden_push / C2 must stay within it.
void forbidden_attitudes_clear_of_level(const Config& c) {
  const AttitudeOptions& a = c.attitude;
  const double tol = kHoverPushFraction * c.sim.arrive_tol;
  for (std::size_t k = 0; k < a.forbidden.size(); ++k) {
    const double d = level_distance_rad(a.forbidden[k]);
    const double push_m = forbidden_push(a.Cr, a.lr, d) / c.gains.C2;
    if (!(push_m > tol)) continue;
    invalid("attitude.forbidden",
            "item " + std::to_string(k + 1) + " (" + vec3_text(a.forbidden[k]) +
                ") is too near level: its distance to the nearest level attitude is d = " + text_number(d, 4) +
                " rad (eq. 3), below the threshold " +
                text_number(forbidden_level_threshold_rad(a.Cr, a.lr, c.gains.C2, c.sim.arrive_tol), 4) +
                " rad: there its push Cr / (sqrt2 lr) exp(-d / lr) over gains.C2 is " + text_number(push_m, 4) +
                " m, more than sim.arrive_tol / 2 = " + format_number(tol) +
                " m, so the flight could not settle level at its target; move it further from level, or lower "
                "attitude.Cr or attitude.lr");
  }
}

/// No start or target inside an obstacle (clearance <= 0 with the vehicle's radius): such a flight
/// would collide at t = 0 or could never settle.
void points_outside_obstacles(const Config& c) {
  const auto& spheres = c.obstacles.spheres;
  const double br = c.vehicle.body_radius;
  const auto check = [&](const Vec3& p, const std::string& what) {
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const double s = (p - spheres[k].c_W).norm() - spheres[k].radius_m - br;
      if (s <= 0.0)
        invalid("obstacles.spheres",
                "item " + std::to_string(k + 1) + " (centre " + vec3_text(spheres[k].c_W) + ", radius " +
                    format_number(spheres[k].radius_m) + " m) contains " + what + " = " + vec3_text(p) +
                    ": clearance " + text_number(s, 4) + " m <= 0 with vehicle.body_radius = " +
                    format_number(br) + " m");
    }
  };
  check(c.init.q, "the start init.q");
  check(c.target.q, "the target target.q");
  for (std::size_t i = 0; i < c.target.list.size(); ++i)
    check(c.target.list[i], "target.list point " + std::to_string(i + 1));
}

/// The random spheres' radius interval is ordered, and every random sphere of cfg's flight
/// (sim.seed) finds a place that leaves the start and the targets outside it.
void random_obstacles_placeable(const Config& c) {
  const ObstacleOptions& o = c.obstacles;
  if (!(o.random_radius_max >= o.random_radius_min) || !std::isfinite(o.random_radius_max))
    invalid("obstacles.random_radius_max", "must be finite and at least obstacles.random_radius_min = " +
                                               format_number(o.random_radius_min) + ", got " +
                                               format_number(o.random_radius_max));
  if (o.random_count <= 0) return;
  (void)flight_obstacles(c);  // throws ConfigError naming --obstacles.random_count
}

}  // namespace

const std::vector<CrossCheck>& cross_checks() {
  static const std::vector<CrossCheck> checks{
      {"vehicle.w_max > vehicle.w_min", {"vehicle.w_max", "vehicle.w_min"}, rotor_speeds_ordered},
      {"the hover speed within [vehicle.w_min, vehicle.w_max]",
       {"vehicle.w_min", "vehicle.w_max", "vehicle.mass", "vehicle.g", "vehicle.b"}, band_holds_hover},
      {"target.gap_max >= target.gap_min", {"target.gap_max", "target.gap_min"}, gaps_ordered},
      {"disturbance.random_t_max >= disturbance.random_t_min",
       {"disturbance.random_t_max", "disturbance.random_t_min"}, random_times_ordered},
      {"sim.dt <= sim.tf", {"sim.dt", "sim.tf"}, step_within_flight},
      {"sim.dt_min <= sim.dt_max", {"sim.dt_min", "sim.dt_max"}, step_limits_ordered},
      {"at most 1e12 steps of sim.dt (sim.dt_max for adaptive schemes) in sim.tf",
       {"sim.tf", "sim.dt", "sim.dt_max", "sim.integrator"}, step_count_fits},
      {"controller.delay needs controller.rate > 0, at most 1e4 periods",
       {"controller.delay", "controller.rate"}, delay_needs_rate},
      {"sensor noise needs controller.rate > 0",
       {"sensor.position_sigma", "sensor.velocity_sigma", "sensor.attitude_sigma", "sensor.rate_sigma",
        "controller.rate"},
       noise_needs_rate},
      {"controller.rate <= 1 / sim.dt for fixed-step schemes; at most 1e12 samples in sim.tf",
       {"controller.rate", "sim.dt", "sim.integrator", "sim.tf"}, rate_fits_step},
      {"at most 1e7 turbulence samples of wind.grid_dt in sim.tf + 1 s",
       {"wind.grid_dt", "sim.tf", "wind.turbulence"}, wind_grid_fits},
      {"wind.grid_dt <= min(L_u, L_v, L_w) / V / 10 with turbulence",
       {"wind.grid_dt", "wind.turbulence", "wind.altitude", "wind.mean", "wind.speed_floor"}, wind_grid_resolves},
      {"every forbidden attitude's push at level within sim.arrive_tol / 2 (equivalent metres)",
       {"attitude.forbidden", "attitude.Cr", "attitude.lr", "gains.C2", "sim.arrive_tol"},
       forbidden_attitudes_clear_of_level},
      {"init.q, target.q and every target.list point outside every obstacle (clearance > 0)",
       {"obstacles.spheres", "init.q", "target.q", "target.list", "vehicle.body_radius"},
       points_outside_obstacles},
      {"obstacles.random_radius_max >= obstacles.random_radius_min; every random sphere leaves init.q at "
       "least obstacles.random_start_keep_out, the targets at least obstacles.random_keep_out and each other at "
       "least obstacles.random_separation",
       {"obstacles.random_count", "obstacles.random_radius_min", "obstacles.random_radius_max",
        "obstacles.random_spread", "obstacles.random_keep_out", "obstacles.random_start_keep_out",
        "obstacles.random_separation", "obstacles.Cr", "obstacles.lr", "gains.C2", "sim.arrive_tol", "init.q", "target.q", "target.list", "vehicle.body_radius", "sim.seed"},
       random_obstacles_placeable},
  };
  return checks;
}

void validate(const Config& c) {
  for (const auto& p : param_table())
    if (p.check) p.check(c);
  for (const auto& x : cross_checks()) x.check(c);
}

}  // namespace varp
