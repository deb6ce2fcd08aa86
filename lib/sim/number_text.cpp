#include "varp/sim/number_text.hpp"

#include <charconv>
#include <cmath>
#include <ctime>
#include <limits>

namespace varp {

double on_step_grid(double t, double dt) {
  if (!(dt > 0.0) || !std::isfinite(t)) return t;
  const double k = std::round(1.0 / dt);
  if (k < 1.0 || k > 1e12 || 1.0 / k != dt) return t;  // dt is not 1/k
  const double snapped = std::round(t * k) / k;
  return std::fabs(snapped - t) <= 4.0 * std::numeric_limits<double>::epsilon() * std::fabs(t) ? snapped : t;
}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

// ---------------------------------------------------------------------------------------------
// CSV, time
// ---------------------------------------------------------------------------------------------

void append_csv_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
    return;
  }
  if (std::isinf(x)) {
    out += x > 0 ? "inf" : "-inf";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest text that parses back to x
  out.append(buf, r.ptr);
}

std::string csv_number(double x) {
  std::string s;
  append_csv_number(s, x);
  return s;
}

std::string text_number(double x, int significant) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, significant);
  return std::string(buf, r.ptr);
}

std::string format_number(const std::optional<double>& x) { return x ? format_number(*x) : std::string(); }

std::string report_number(double x, int significant) {
  return std::isfinite(x) ? text_number(x, significant) : "n/a";
}

std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"') q += '"';
    q += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return q + "\"";
}

}  // namespace varp
