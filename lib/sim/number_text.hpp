// Numbers and fields as text in varp's files: CSV numbers that round-trip, numbers for messages,
// CSV quoting, timestamps.
#pragma once

#include <optional>
#include <string>

namespace varp {

/// Shortest text that parses back to exactly x ("0.01", "3.13e-05", "-0"); "nan", "inf", "-inf"
/// for non-finite values.
std::string format_number(double x);
/// format_number of the value, or the empty field where there is none.
std::string format_number(const std::optional<double>& x);

/// A CSV field: quoted (with doubled quotes) when it holds a comma, quote or line break; line
/// breaks become spaces.
std::string csv_quote(const std::string& s);

/// CSV number format (trajectory.csv, summary.csv, every study table): the shortest text that
/// parses back to exactly x (std::to_chars), with "nan", "inf", "-inf" for non-finite values, so
/// that a file carries every digit of the computation.
std::string csv_number(double x);
/// A number for a message or a summary line: `significant` digits (%g style), "nan", "inf".
std::string text_number(double x, int significant = 10);
/// A number for a report table: text_number(x, significant), "n/a" where x is not finite.
std::string report_number(double x, int significant = 4);
/// A time t = n * dt of a fixed step dt = 1/k (k an integer: 0.01, 0.005, 0.001, ...) as the double
/// nearest the decimal it stands for, n / k (a correctly rounded division), instead of the
/// product's rounding: 5262 * 0.01 is 52.620000000000005, 5262 / 100 is 52.62. The two differ by
/// an ulp or two; any other t (a step that is not 1/k, an adaptive scheme's instant) is returned
/// unchanged. For the times a person reads (summaries, trajectory rows), not for the integration.
double on_step_grid(double t, double dt);
/// Append csv_number(x) to out (no allocation beyond out's growth).
void append_csv_number(std::string& out, double x);

/// Current UTC time, ISO 8601 ("2024-05-01T12:34:56Z").
std::string utc_timestamp();

}  // namespace varp
