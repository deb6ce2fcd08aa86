// A seeded fuzz test of the parameter parser, in process and through the code `varp` runs: INI text
// through load_ini_text (what --config FILE reads), argument vectors through cli::RunCommand::parse,
// then what a subcommand checks before it flies (cli::read_common_options and read_samples for a
// study, require_out, validate). Inputs are valid seeds (to_ini of the default configuration and of
// every catalog scenario, typical command lines) with structured mutations: lines and arguments
// dropped, duplicated, swapped, split or joined, keys and option names misspelt, values cut or
// replaced by huge, tiny, non-finite, hexadecimal, signed, blank, control, NUL or UTF-8 text, lists
// with empty items, vectors with 2 or 4 components, impulses with bad fields.
//
// Every case must finish (a watchdog aborts with the input after kHangLimit, a hang) and end in
// one of:
//   - accepted: load_ini_text(to_ini(cfg)) reproduces every parameter's canonical text, and a value
//     given to a number, vector or list parameter has the documented form and canonical text, found
//     without the parser (each number as strtod reads it, every item and field kept);
//   - rejected with ConfigError, cli::UsageError or boost::program_options::error whose message
//     names the option, which means, precisely:
//       INI:  "fuzz.ini:L: " with L a line of the input at or after the first line that differs
//             from the valid seed (exactly the mutated line when only one `key = value` line's value
//             changed), followed by "--section.key: " for a value error (the key on line L) or by a
//             structural message quoting what line L holds, control characters as \xNN (unknown
//             key/section, duplicate key with the line of the first one, not `key = value`,
//             unbalanced '[section'); the configuration it was loaded on is left unchanged.
//       argv: "--name: " with --name an option of the command line (its long name or its short
//             alias), "--name: " with a registry parameter for validate()'s cross-checks, "FILE:"
//             with FILE the --config argument, "unexpected argument 'X'" with X an argument, or a
//             boost syntax error (unknown option, missing argument, repeated option) quoting an
//             argument; never boost's "the argument ('abc') for option '--x' is invalid".
// Command-line arguments hold no NUL (argv is C strings); INI text may. A failure prints the seed,
// the case index and the input. VARP_FUZZ_SEED and VARP_FUZZ_CASES (cases per test, 10,000 by
// default) override the defaults for a longer search; the sanitizer test preset (CMakePresets.json,
// `debug`) runs 2,000 per test, 4,000 cases in all, to fit CI's time.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <typeinfo>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/studies/cli/command.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/cli/study_options.hpp"
#include "varp/studies/engine/parallel.hpp"
#include "varp/sim/text.hpp"
#include "varp/model/random.hpp"
#include "varp/sim/ini.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kDefaultSeed = 20250611;
constexpr std::size_t kDefaultCases = 10000;
constexpr auto kHangLimit = std::chrono::seconds(60);  // no case comes near: a hang
constexpr std::size_t kMaxReported = 10;  // failures printed per test

std::uint64_t env_number(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

std::uint64_t fuzz_seed() { return env_number("VARP_FUZZ_SEED", kDefaultSeed); }
std::size_t fuzz_cases() { return env_number("VARP_FUZZ_CASES", kDefaultCases); }

// ------------------------------------------------------------------------------ text helpers

/// s with control and non-ASCII bytes as \xNN, long texts shortened around the middle.
std::string escaped(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n\n";
    } else if (u < 0x20 || u >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  if (out.size() > 4000)
    out = out.substr(0, 2000) + "\n[... " + std::to_string(out.size()) + " chars ...]\n" +
          out.substr(out.size() - 1500);
  return out;
}

/// s as the parser quotes it in messages (text::quoted without the quotes): control characters as
/// \xNN.
std::string shown(const std::string& s) {
  const std::string q = text::quoted(s);
  return q.substr(1, q.size() - 2);
}

std::string argv_text(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += "[" + a + "] ";
  return s;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = text.find('\n', start);
    lines.push_back(text.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) return lines;
    start = k + 1;
  }
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (std::size_t i = 0; i < lines.size(); ++i) s += (i ? "\n" : "") + lines[i];
  return s;
}

std::string trimmed(const std::string& s) { return std::string(text::trim(s)); }

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// The text between the first "'" after `from` and the last "'" of msg (quoted names may hold quotes).
std::string quoted_after(const std::string& msg, std::size_t from) {
  const std::size_t a = msg.find('\'', from), b = msg.rfind('\'');
  return a == std::string::npos || b <= a ? std::string() : msg.substr(a + 1, b - a - 1);
}

// ------------------------------------------------------------------------------ random choices

std::size_t pick(Rng& r, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(r.uniform() * static_cast<double>(n)));
}
bool chance(Rng& r, double p) { return r.uniform() < p; }
template <class T>
const T& one_of(Rng& r, const std::vector<T>& v) {
  return v[pick(r, v.size())];
}

/// Number texts a parser may get wrong: signs, exponents out of range, subnormals, non-finite
/// spellings, other bases, separators, blanks, integers at the edges of int and uint64.
const std::vector<std::string>& odd_numbers() {
  static const std::vector<std::string> v{
      "", " ", "0", "-0", "+0", "1", "-1", "+1", "++1", "+-1", "-+1", "--1", "1.5", ".5", "5.", ".",
      "-", "+", "1e999", "-1e999", "1e-999", "1e-320", "4.9e-324", "2.2250738585072014e-308",
      "1.7976931348623157e308", "1.7976931348623159e308", "nan", "NaN", "-nan", "nan(0x1)", "inf",
      "-inf", "+inf", "Infinity", "INF", "0x10", "0X1p3", "0b101", "1e", "e5", "1e+", "1e-", "1_000",
      "1,5", "1 5", " 2 ", "\t3", "1\r", "\v1", "1\f", "1\xC2\xA0", "2147483647", "2147483648",
      "-2147483648", "-2147483649", "9223372036854775807", "9223372036854775808",
      "18446744073709551615", "18446744073709551616", "-18446744073709551615",
      "99999999999999999999999999", "007", "0.1e1", "1E3", "1d3", "1.0", "1.", "3f", "1e3.5",
      std::string("1\0", 2), std::string("\0", 1), "\x01" "1", "1#2", "1 # comment", "=", "1;2", "1:2"};
  return v;
}

/// Texts of some length: long digit strings, long exponents, runs of separators.
std::string long_text(Rng& r) {
  switch (pick(r, 8)) {
    case 0: return std::string(100000, '9');
    case 1: return "1" + std::string(5000, '0');
    case 2: return "0." + std::string(5000, '0') + "1";
    case 3: return "1e" + std::string(400, '9');
    case 4: return std::string(10000, ',');
    case 5: return std::string(10000, ';');
    case 6: return std::string(5000, ':');
    default: {
      std::string s;
      for (int k = 0; k < 2000; ++k) s += (k ? "; " : "") + std::to_string(k % 7) + ",1,2";
      return s;
    }
  }
}

/// A single odd character: controls, NUL, separators of the formats, quotes, UTF-8 (valid and not).
std::string odd_char(Rng& r) {
  static const std::vector<std::string> v{
      std::string("\0", 1), "\x01", "\t", "\r", "\v", "\f", "\x1b", "\x7f", "\x80", "\xFF", " ", "#",
      ";", "=", "[", "]", ",", ":", "\"", "'", "\\", "-", "+", ".", "e", "x", "0", "9", "\xC3\xA9",
      "\xE2\x80\x94", "\xF0\x9F\x9A\x81", "\xC2\xA0", "\xE2\x80\x8B", "\xC3", "\xEF\xBB\xBF"};
  return one_of(r, v);
}

std::string plausible_number(Rng& r) {
  switch (pick(r, 4)) {
    case 0: return format_number(r.uniform(0.001, 3.0));
    case 1: return std::to_string(pick(r, 20));
    case 2: return format_number(r.uniform(-5.0, 5.0));
    default: return one_of(r, odd_numbers());
  }
}

std::string vec3_value(Rng& r) {
  const std::size_t n = chance(r, 0.8) ? 3 : one_of(r, std::vector<std::size_t>{0, 1, 2, 4});
  std::string s;
  for (std::size_t k = 0; k < n; ++k) s += (k ? (chance(r, 0.5) ? "," : ", ") : "") + plausible_number(r);
  return s;
}

/// Items joined by sep, sometimes with an empty item or a trailing or leading separator.
std::string list_value(Rng& r, char sep, const std::function<std::string()>& item) {
  const std::string sp(1, sep);
  const std::size_t n = pick(r, 5);
  std::string s;
  for (std::size_t k = 0; k < n; ++k) {
    if (k) s.append(sp).append(" ");
    s.append(item());
  }
  switch (pick(r, 8)) {
    case 0: return s.append(sp);
    case 1: return sp + s;
    case 2: return s.append(sp).append(sp).append(item());
    default: return s;
  }
}

std::string impulse_item(Rng& r) {
  switch (pick(r, 10)) {
    case 0: return plausible_number(r) + ":" + plausible_number(r) + "," + plausible_number(r);
    case 1: return plausible_number(r) + ":" + vec3_value(r) + ":" + plausible_number(r) + ":1";
    case 2: return ":" + vec3_value(r);
    case 3: return plausible_number(r) + "::";
    case 4: return plausible_number(r) + ":" + vec3_value(r) + ":";
    case 5: return plausible_number(r);
    case 6: return plausible_number(r) + ":" + vec3_value(r) + ":" + plausible_number(r);
    default: return format_number(r.uniform(0.0, 5.0)) + ":" + vec3_value(r);
  }
}

/// "x,y,z,r" or "x,y,z,r,Cr,lr", sometimes of another arity or with a bad radius.
std::string sphere_item(Rng& r) {
  const std::size_t n = chance(r, 0.8) ? one_of(r, std::vector<std::size_t>{4, 6}) : one_of(r, std::vector<std::size_t>{1, 3, 5, 7});
  std::string s;
  for (std::size_t k = 0; k < n; ++k) s += (k ? "," : "") + plausible_number(r);
  return s;
}

std::vector<std::string> choice_words() {
  std::vector<std::string> w{"world", "body", "paper", "physical", "fixed", "on_approach", "timed",
                             "World", "fixed ", "on-approach", "double_varp", "rk"};
  for (const auto& v : {law_names(), plant_names(), integrator_names()})
    w.insert(w.end(), v.begin(), v.end());
  return w;
}

/// A value for parameter p: mostly of its type (valid or nearly), sometimes anything.
std::string value_for(Rng& r, const ParamSpec& p) {
  if (chance(r, 0.1)) return one_of(r, odd_numbers());
  switch (p.type) {
    case ParamType::number: return plausible_number(r);
    case ParamType::integer: return chance(r, 0.5) ? std::to_string(pick(r, 50)) : one_of(r, odd_numbers());
    case ParamType::boolean:
      return one_of(r, std::vector<std::string>{"true", "false", "1", "0", "TRUE", "yes", " true ", "2"});
    case ParamType::vec3: return vec3_value(r);
    case ParamType::vec3_list: return list_value(r, ';', [&] { return vec3_value(r); });
    case ParamType::number_list: return list_value(r, ',', [&] { return plausible_number(r); });
    case ParamType::impulse_list: return list_value(r, ';', [&] { return impulse_item(r); });
    case ParamType::sphere_list: return list_value(r, ';', [&] { return sphere_item(r); });
    case ParamType::choice:
    case ParamType::text: {
      static const std::vector<std::string> words = choice_words();
      return one_of(r, words);
    }
  }
  return "";
}

/// v mutated once, without newlines (which would change the line structure of an INI file).
std::string mutate_value(Rng& r, std::string v, const ParamSpec* p) {
  const std::size_t at = v.empty() ? 0 : pick(r, v.size() + 1);
  switch (pick(r, 12)) {
    case 0:
    case 1: return p ? value_for(r, *p) : one_of(r, odd_numbers());
    case 2: return one_of(r, odd_numbers());
    case 3: return v.substr(0, at);                                  // cut
    case 4: return v.insert(at, odd_char(r));                        // odd character
    case 5: return v.empty() ? v : v.erase(std::min(at, v.size() - 1), 1);
    case 6: return v + one_of(r, std::vector<std::string>{" x", " # c", "#", ",", ";", ":", ",,", " ", "\t"});
    case 7: return one_of(r, std::vector<std::string>{"+", "-", " ", "\t", ",", ";", "+-", "\xEF\xBB\xBF"}) +
                   v;
    case 8: {  // an empty item in a list
      const std::size_t k = v.find_first_of(",;:");
      return k == std::string::npos ? v : v.insert(k, std::string(1, v[k]));
    }
    case 9: return long_text(r);
    case 10: return v + v;
    default: {  // one character replaced
      if (v.empty()) return odd_char(r);
      v[std::min(at, v.size() - 1)] = odd_char(r)[0];
      return v;
    }
  }
}

// ------------------------------------------------------------------------------ case bounds

/// Aborts the process, printing the case, if one case runs longer than kHangLimit: a hang then
/// still names its input instead of ending as a ctest timeout.
class Watchdog {
 public:
  Watchdog() : thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void begin(std::string where, std::string input) {
    std::lock_guard<std::mutex> lock(mutex_);
    where_ = std::move(where);
    input_ = std::move(input);
    since_ = Clock::now();
    active_ = true;
  }
  void end() {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = false;
  }

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done_) {
      wake_.wait_for(lock, std::chrono::milliseconds(200));
      if (active_ && Clock::now() - since_ > kHangLimit) {
        std::fprintf(stderr, "param_fuzz: %s runs longer than %lld s (hang?)\ninput:\n%s\n", where_.c_str(),
                     static_cast<long long>(kHangLimit.count()), escaped(input_).c_str());
        std::abort();
      }
    }
  }
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false, active_ = false;
  std::string where_, input_;
  Clock::time_point since_;
  std::thread thread_;
};

/// Output of --help (a mutated command line may ask for it) goes nowhere while the fuzz runs.
class SilenceStdout {
 public:
  SilenceStdout() : old_(std::cout.rdbuf(sink_.rdbuf())) {}
  ~SilenceStdout() { std::cout.rdbuf(old_); }

 private:
  std::ostringstream sink_;
  std::streambuf* old_;
};

struct Tally {
  std::size_t cases = 0, accepted = 0, rejected = 0, exact_line = 0, value_oracle = 0, failures = 0;
  std::chrono::duration<double> slowest{0};
};

/// Runs check on case make(i) for every i (check returns "" or what is wrong) under the watchdog.
/// The slowest case is reported, not asserted: speed is for the benchmarks, and a busy machine
/// (or the sanitizers) would make a time limit fail a correct parser.
template <class Case>
void run_cases(const std::string& what, std::uint64_t seed, std::size_t n, Tally& tally,
               const std::function<Case(std::size_t)>& make,
               const std::function<std::string(const Case&)>& describe,
               const std::function<std::string(const Case&)>& check) {
  Watchdog dog;
  SilenceStdout quiet;
  for (std::size_t i = 0; i < n && tally.failures < kMaxReported; ++i) {
    const Case c = make(i);
    const std::string where = what + " case " + std::to_string(i) + " (seed " + std::to_string(seed) + ")";
    dog.begin(where, describe(c));
    const auto t0 = Clock::now();
    const std::string problem = check(c);
    tally.slowest = std::max(tally.slowest, std::chrono::duration<double>(Clock::now() - t0));
    dog.end();
    ++tally.cases;
    if (!problem.empty()) {
      ++tally.failures;
      ADD_FAILURE() << where << ": " << problem << "\ninput:\n" << escaped(describe(c));
    }
  }
}

/// "" if load_ini_text(to_ini(cfg)) gives back every parameter's canonical text.
std::string round_trip_problem(const Config& cfg) {
  Config back;
  try {
    load_ini_text(back, to_ini(cfg), "roundtrip.ini");
  } catch (const std::exception& e) {
    return std::string("to_ini of the accepted configuration does not load back: ") + e.what();
  }
  for (const auto& p : param_table())
    if (p.get(back) != p.get(cfg))
      return "round trip changes " + p.name + ": '" + p.get(cfg) + "' -> '" + p.get(back) + "'";
  return "";
}

/// Whether t is a decimal number as params.hpp documents them ("1.5", "-2e-3", "+.5"): no other
/// base, no nan or inf, nothing around it.
bool decimal(const std::string& t) {
  std::size_t k = 0, digits = 0;
  const auto run = [&] {
    const std::size_t start = k;
    while (k < t.size() && t[k] >= '0' && t[k] <= '9') ++k;
    return k - start;
  };
  if (k < t.size() && (t[k] == '+' || t[k] == '-')) ++k;
  digits += run();
  if (k < t.size() && t[k] == '.') ++k, digits += run();
  if (digits == 0) return false;
  if (k < t.size() && (t[k] == 'e' || t[k] == 'E')) {
    ++k;
    if (k < t.size() && (t[k] == '+' || t[k] == '-')) ++k;
    if (run() == 0) return false;
  }
  return k == t.size();
}

/// The canonical text of one accepted number field, as strtod reads it (tiny values read as 0 or
/// subnormals, as the parser reads them), or nullopt if it is not a decimal number.
std::optional<std::string> number_field(const std::string& field) {
  const std::string t = trimmed(field);
  if (!decimal(t)) return std::nullopt;
  return format_number(std::strtod(t.c_str(), nullptr));
}

/// The fields of text separated by sep, each in canonical form and joined by `join`.
using Field = std::function<std::optional<std::string>(const std::string&)>;

std::optional<std::string> canonical_fields(const std::string& text, char sep, const std::string& join,
                                            const Field& field) {
  std::string out;
  std::size_t start = 0;
  for (bool first = true;; first = false) {
    const std::size_t k = text.find(sep, start);
    const auto f = field(text.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (!f) return std::nullopt;
    out += (first ? "" : join) + *f;
    if (k == std::string::npos) return out;
    start = k + 1;
  }
}

std::optional<std::string> vec3_field(const std::string& text) {
  const auto v = canonical_fields(text, ',', ",", number_field);
  return v && std::count(v->begin(), v->end(), ',') == 2 ? v : std::nullopt;
}

/// "t:fx,fy,fz" or "t:fx,fy,fz:d", the duration written only when it is not zero.
std::optional<std::string> impulse_field(const std::string& text) {
  const std::size_t a = text.find(':'), b = text.find(':', a == std::string::npos ? a : a + 1);
  if (a == std::string::npos || (b != std::string::npos && text.find(':', b + 1) != std::string::npos))
    return std::nullopt;
  const auto t = number_field(text.substr(0, a));
  const auto f = vec3_field(text.substr(a + 1, b == std::string::npos ? b : b - a - 1));
  const auto d = b == std::string::npos ? std::optional<std::string>("0") : number_field(text.substr(b + 1));
  if (!t || !f || !d) return std::nullopt;
  return *t + ":" + *f + (*d == "0" || *d == "-0" ? "" : ":" + *d);
}

/// "x,y,z,r" or "x,y,z,r,Cr,lr": four or six numbers.
std::optional<std::string> sphere_field(const std::string& text) {
  const auto v = canonical_fields(text, ',', ",", number_field);
  if (!v) return std::nullopt;
  const auto commas = std::count(v->begin(), v->end(), ',');
  return commas == 3 || commas == 5 ? v : std::nullopt;
}

/// The canonical text params.hpp documents for an accepted value of a number, vector or list
/// parameter, found without the parser: every number as strtod reads it in shortest round-trip
/// form, vectors "x,y,z", lists joined by "; " or ", "; a blank list (or model.* value) is empty.
/// nullopt for the other types, or if the text is not of the documented form.
std::optional<std::string> expected_canonical(const ParamSpec& p, const std::string& text, bool& checked) {
  checked = true;
  if (trimmed(text).empty()) return std::string();
  switch (p.type) {
    case ParamType::number: return number_field(text);
    case ParamType::vec3: return vec3_field(text);
    case ParamType::number_list: return canonical_fields(text, ',', ", ", number_field);
    case ParamType::vec3_list: return canonical_fields(text, ';', "; ", vec3_field);
    case ParamType::impulse_list: return canonical_fields(text, ';', "; ", impulse_field);
    case ParamType::sphere_list: return canonical_fields(text, ';', "; ", sphere_field);
    default: checked = false; return std::nullopt;
  }
}

/// "" if an accepted value of a number, vector or list parameter means what the documented format
/// says: the parser takes no text that means anything else and its canonical text keeps every
/// field (an empty model.* value means "the vehicle's").
std::string value_oracle_problem(const Config& cfg, const ParamSpec& p, const std::string& text,
                                 Tally& tally) {
  bool checked = false;
  const auto expected = expected_canonical(p, text, checked);
  if (!checked) return "";
  ++tally.value_oracle;
  const std::string got = p.get(cfg);
  if (!expected) return p.name + " accepted '" + text + "', not of the documented form, as '" + got + "'";
  if (got != *expected)
    return p.name + " accepted '" + text + "' as '" + got + "', expected '" + *expected + "'";
  return "";
}

// ------------------------------------------------------------------------------ INI cases

std::vector<std::string> ini_seeds() {
  std::vector<std::string> seeds{to_ini(Config{})};
  for (const auto& s : scenario_catalog()) {
    Config c;
    apply_scenario(c, s.name);
    seeds.push_back(to_ini(c));
  }
  // Every list and optional parameter filled in, so that mutations reach their items.
  Config rich;
  set_param(rich, "target.list", "1,2,3; -1,0.5,2");
  set_param(rich, "target.times", "1, 2.5, 4");
  set_param(rich, "disturbance.impulses", "1:0.1,0,0; 2:0,0.2,0:0.05");
  set_param(rich, "model.mass", "0.8");
  set_param(rich, "model.drag", "0.1,0.1,0.2");
  seeds.push_back(to_ini(rich));
  return seeds;
}

bool is_key_line(const std::string& line) {
  const std::string t = trimmed(line);
  return !t.empty() && t[0] != '#' && t[0] != ';' && t[0] != '[' && contains(t, "=");
}
bool is_header(const std::string& line) { return starts_with(trimmed(line), "["); }

/// The section in effect at line i (the last "[name]" above it), or "".
std::string section_at(const std::vector<std::string>& lines, std::size_t i) {
  for (std::size_t k = i + 1; k-- > 0;) {
    const std::string t = trimmed(lines[k]);
    if (is_header(t) && t.back() == ']') return trimmed(t.substr(1, t.size() - 2));
  }
  return "";
}

const ParamSpec* spec_of_line(const std::vector<std::string>& lines, std::size_t i) {
  const std::size_t eq = lines[i].find('=');
  if (eq == std::string::npos) return nullptr;
  return find_param(section_at(lines, i) + "." + trimmed(lines[i].substr(0, eq)));
}

std::size_t pick_line(Rng& r, const std::vector<std::string>& lines, bool (*pred)(const std::string&)) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (pred(lines[i])) idx.push_back(i);
  return idx.empty() ? pick(r, lines.size()) : one_of(r, idx);
}

char flip_case(char c) {
  if (c >= 'a' && c <= 'z') return static_cast<char>(c - 'a' + 'A');
  if (c >= 'A' && c <= 'Z') return static_cast<char>(c - 'A' + 'a');
  return c;
}

/// One letter of the key part (before '=') of line, flipped in case or replaced.
void mutate_key(Rng& r, std::string& line, bool flip) {
  const std::size_t eq = std::min(line.find('='), line.size());
  if (eq == 0) return;
  const std::size_t k = pick(r, eq);
  line[k] = flip ? flip_case(line[k]) : static_cast<char>('a' + pick(r, 26));
}

void mutate_header(Rng& r, std::string& line) {
  switch (pick(r, 7)) {
    case 0: line.erase(std::min(line.find(']'), line.size() - 1), 1); break;
    case 1: line.erase(0, 1); break;
    case 2: line = "[ " + line.substr(1, line.size() - 2) + " ]"; break;  // still valid
    case 3: line += " # comment"; break;
    case 4: line = "[]"; break;
    case 5: {
      const std::size_t k = 1 + pick(r, line.size() - 2);
      line[k] = flip_case(line[k]);
      break;
    }
    default: line.insert(1 + pick(r, line.size() - 2), odd_char(r)); break;
  }
}

void mutate_value_line(Rng& r, std::vector<std::string>& lines) {
  const std::size_t i = pick_line(r, lines, is_key_line);
  std::string& line = lines[i];
  const std::size_t eq = line.find('=');
  if (eq == std::string::npos) return;
  const ParamSpec* p = spec_of_line(lines, i);
  std::string v = mutate_value(r, trimmed(line.substr(eq + 1)), p);
  for (char& c : v)
    if (c == '\n') c = ' ';
  line = line.substr(0, eq + 1) + " " + v;
}

/// A `key = value` line for a random parameter (often a duplicate, often in the wrong section).
std::string random_key_line(Rng& r) {
  const ParamSpec& p = one_of(r, param_table());
  return p.key() + " = " + value_for(r, p);
}

void mutate_ini_once(Rng& r, std::vector<std::string>& lines) {
  if (lines.empty()) lines.push_back("");
  const std::size_t i = pick(r, lines.size()), j = pick(r, lines.size());
  switch (pick(r, 28)) {  // 18-27: a value changes
    case 0: lines.erase(lines.begin() + static_cast<long>(i)); break;
    case 1: {
      const std::string copy = lines[i];
      lines.insert(lines.begin() + static_cast<long>(j), copy);
      break;
    }
    case 2: std::swap(lines[i], lines[j]); break;
    case 3: mutate_key(r, lines[pick_line(r, lines, is_key_line)], true); break;
    case 4: mutate_key(r, lines[pick_line(r, lines, is_key_line)], false); break;
    case 5: {
      const std::size_t h = pick_line(r, lines, is_header);
      if (is_header(lines[h]) && lines[h].size() > 2) mutate_header(r, lines[h]);
      break;
    }
    case 6: {
      std::string& l = lines[pick_line(r, lines, is_key_line)];
      if (const auto eq = l.find('='); eq != std::string::npos)
        l.replace(eq, 1, one_of(r, std::vector<std::string>{"", ":", "==", " ", "= ="}));
      break;
    }
    case 7: lines.insert(lines.begin() + static_cast<long>(i), random_key_line(r)); break;
    case 8:
      lines.insert(lines.begin() + static_cast<long>(i),
                   one_of(r, std::vector<std::string>{"junk", "[sim", "sim]", "= 1", "[nowhere]", "  [sim]  ",
                                                      "key", "\xEF\xBB\xBF[sim]", "#", ";", "[", "]"}));
      break;
    case 9:
      if (i + 1 < lines.size()) {
        lines[i] += lines[i + 1];
        lines.erase(lines.begin() + static_cast<long>(i) + 1);
      }
      break;
    case 10: {
      const std::size_t at = pick(r, lines[i].size() + 1);
      lines.insert(lines.begin() + static_cast<long>(i) + 1, lines[i].substr(at));
      lines[i].resize(at);
      break;
    }
    case 11: lines[i] += "\r"; break;
    case 12: lines[i] = one_of(r, std::vector<std::string>{" ", "\t", "  \t"}) + lines[i] + " "; break;
    case 13: lines[0] = "\xEF\xBB\xBF" + lines[0]; break;
    case 14: {
      std::string& l = lines[i];
      if (starts_with(l, "# "))
        l.erase(0, 2);  // a doc comment becomes a line of text
      else
        l = (chance(r, 0.5) ? "# " : "; ") + l;
      break;
    }
    case 15: lines[i].insert(pick(r, lines[i].size() + 1), odd_char(r)); break;
    case 16: {
      const std::size_t at = pick(r, lines[i].size() + 1);
      lines.resize(i + 1);
      lines[i].resize(at);  // the file ends mid-line
      break;
    }
    case 17: lines.insert(lines.begin() + static_cast<long>(i), long_text(r)); break;
    default: mutate_value_line(r, lines); break;
  }
}

std::string mutate_ini(Rng& r, const std::string& seed) {
  std::vector<std::string> lines = split_lines(seed);
  const double u = r.uniform();
  const int n = u < 0.6 ? 1 : u < 0.85 ? 2 : 3 + static_cast<int>(pick(r, 3));
  for (int k = 0; k < n; ++k) mutate_ini_once(r, lines);
  return join_lines(lines);
}

/// The text of msg between `prefix` (at its start) and the last occurrence of `suffix`, if any.
std::optional<std::string> between(const std::string& msg, const std::string& prefix,
                                   const std::string& suffix) {
  if (!starts_with(msg, prefix)) return std::nullopt;
  const std::size_t end = msg.rfind(suffix);
  if (end == std::string::npos || end < prefix.size()) return std::nullopt;
  return msg.substr(prefix.size(), end - prefix.size());
}

/// "" if the structural message `rest` (after "fuzz.ini:L: ") quotes what line L holds: the key,
/// the section name or the line itself.
std::string structural_problem(const std::string& message, const std::vector<std::string>& lines, int lineno) {
  const std::string rest = message.substr(0, message.find(" (did you mean '"));  // the hint quotes another name
  const std::string& line = lines[static_cast<std::size_t>(lineno - 1)];
  const auto key_of = [](const std::string& full) { return full.substr(full.find('.') + 1); };
  if (const auto full = between(rest, "unknown key '", "'"))
    return contains(shown(line), key_of(*full)) ? "" : "the unknown key is not on its line";
  if (const auto full = between(rest, "duplicate key '", "' (first set on line ")) {
    const int first = std::atoi(rest.c_str() + rest.rfind("line ") + 5);
    if (first < 1 || first >= lineno || !contains(shown(line), key_of(*full)) ||
        !contains(shown(lines[static_cast<std::size_t>(first - 1)]), key_of(*full)))
      return "duplicate key: not on this line or first set on line " + std::to_string(first);
    return "";
  }
  for (const auto& [prefix, suffix] : std::vector<std::pair<std::string, std::string>>{
           {"unknown section '", "' (valid: "},
           {"expected '[section]', got '", "'"},
           {"expected 'key = value', got '", "'"},
           {"missing key before '=' in '", "'"},
           {"key '", "' outside a section"}})
    if (const auto quoted = between(rest, prefix, suffix))
      return contains(shown(line), *quoted) ? ""
                                            : "the message does not quote line " + std::to_string(lineno);
  return "not a documented INI error";
}

/// The seed line that is the only difference from the mutant, if it is one `key = value` line whose
/// text up to '=' is unchanged: then only that value can be wrong.
std::optional<std::size_t> only_value_changed(const std::vector<std::string>& seed,
                                              const std::vector<std::string>& mut) {
  if (seed.size() != mut.size()) return std::nullopt;
  std::optional<std::size_t> diff;
  for (std::size_t i = 0; i < seed.size(); ++i) {
    if (seed[i] == mut[i]) continue;
    if (diff) return std::nullopt;
    diff = i;
  }
  if (!diff || !is_key_line(seed[*diff])) return std::nullopt;
  const std::size_t eq = seed[*diff].find('=');
  if (mut[*diff].compare(0, eq + 1, seed[*diff], 0, eq + 1) != 0) return std::nullopt;
  return diff;
}

/// "" if the ConfigError message `msg` for the mutant names its line as the header describes.
std::string ini_message_problem(const std::string& msg, const std::vector<std::string>& seed,
                                const std::vector<std::string>& mut, Tally& tally) {
  const std::string src = "fuzz.ini:";
  if (!starts_with(msg, src)) return "the message does not start with 'fuzz.ini:LINE: '";
  const int lineno = std::atoi(msg.c_str() + src.size());
  const std::string lead = src + std::to_string(lineno) + ": ";
  if (lineno < 1 || static_cast<std::size_t>(lineno) > mut.size() || !starts_with(msg, lead))
    return "no valid line number after 'fuzz.ini:'";
  std::size_t first_diff = 0;
  while (first_diff < std::min(seed.size(), mut.size()) && seed[first_diff] == mut[first_diff]) ++first_diff;
  if (static_cast<std::size_t>(lineno) <= first_diff)
    return "line " + std::to_string(lineno) + " is before the first changed line " +
           std::to_string(first_diff + 1);
  const std::string rest = msg.substr(lead.size());
  const std::string& line = mut[static_cast<std::size_t>(lineno - 1)];
  if (const auto only = only_value_changed(seed, mut)) {
    ++tally.exact_line;
    const ParamSpec* p = spec_of_line(seed, *only);
    if (static_cast<std::size_t>(lineno) != *only + 1)
      return "the error is on line " + std::to_string(lineno) + ", the changed value on line " +
             std::to_string(*only + 1);
    if (!p || !starts_with(rest, "--" + p->name + ": "))
      return "the message does not name --" + (p ? p->name : "?");
    return "";
  }
  if (starts_with(rest, "--")) {
    const std::string name = rest.substr(2, rest.find(": ") - 2);
    const ParamSpec* p = find_param(name);
    if (!p || !contains(line, p->key()) || !contains(line, "="))
      return "the message names --" + name + ", which is not the key of line " + std::to_string(lineno);
    return "";
  }
  return structural_problem(rest, mut, lineno);
}

struct IniCase {
  std::string seed_text;  // the valid file it was made from
  std::string text;       // the mutated file
  Config before;          // the configuration it is loaded on top of
};

IniCase make_ini_case(const std::vector<std::string>& seeds, std::uint64_t seed, std::size_t i) {
  Rng r(derive_seed(seed, i));
  IniCase c;
  c.seed_text = one_of(r, seeds);
  c.text = mutate_ini(r, c.seed_text);
  if (chance(r, 0.5)) apply_scenario(c.before, one_of(r, scenario_catalog()).name);
  return c;
}

/// One INI case: "" or what is wrong.
std::string check_ini_case(const IniCase& c, Tally& tally) {
  Config cfg = c.before;
  const auto seed_lines = split_lines(c.seed_text), lines = split_lines(c.text);
  try {
    load_ini_text(cfg, c.text, "fuzz.ini");
  } catch (const ConfigError& e) {
    ++tally.rejected;
    for (const auto& p : param_table())
      if (p.get(cfg) != p.get(c.before)) return "a rejected file changed " + p.name;
    const auto problem = ini_message_problem(e.what(), seed_lines, lines, tally);
    return problem.empty() ? "" : problem + "\nmessage: " + escaped(e.what());
  } catch (const std::exception& e) {
    return std::string("not a ConfigError: ") + typeid(e).name() + ": " + e.what();
  }
  ++tally.accepted;
  if (const auto p = round_trip_problem(cfg); !p.empty()) return p;
  if (const auto only = only_value_changed(seed_lines, lines)) {
    const ParamSpec* p = spec_of_line(seed_lines, *only);
    std::string v = lines[*only].substr(lines[*only].find('=') + 1);
    v = v.substr(0, v.find('#'));
    if (p) return value_oracle_problem(cfg, *p, v, tally);
  }
  return "";
}

TEST(param_fuzz, MutatedIniFilesLoadAndRoundTripOrFailOnTheirLine) {
  const std::uint64_t seed = fuzz_seed();
  const std::vector<std::string> seeds = ini_seeds();
  Tally tally;
  run_cases<IniCase>(
      "INI", seed, fuzz_cases(), tally, [&](std::size_t i) { return make_ini_case(seeds, seed, i); },
      [](const IniCase& c) { return c.text; },
      [&](const IniCase& c) { return check_ini_case(c, tally); });
  std::cout << "INI: " << tally.cases << " cases, " << tally.accepted << " accepted, " << tally.rejected
            << " rejected (" << tally.exact_line << " on a known line), " << tally.value_oracle
            << " accepted values checked, slowest "
            << tally.slowest.count() * 1e3 << " ms\n";
  // Not vacuous: both outcomes occur often, and so do the cases with a known line.
  EXPECT_GT(tally.accepted, tally.cases / 20);
  EXPECT_GT(tally.rejected, tally.cases / 4);
  EXPECT_GT(tally.exact_line, tally.cases / 20);
  EXPECT_GT(tally.value_oracle, tally.cases / 20);
}

// ------------------------------------------------------------------------------ argv cases

/// A valid INI file for --config on the fuzzed command lines, removed afterwards.
class ConfigFile {
 public:
  ConfigFile()
      : path_(fs::temp_directory_path() / ("varp_param_fuzz-" + std::to_string(::getpid()) + ".ini")) {
    Config c;
    apply_scenario(c, "above");
    std::ofstream(path_, std::ios::binary) << to_ini(c);
  }
  ~ConfigFile() {
    std::error_code ec;
    fs::remove(path_, ec);
  }
  std::string path() const { return path_.string(); }

 private:
  fs::path path_;
};

struct ArgvCase {
  bool study = false;  // a study's options (--jobs, --seed, --samples) besides simulate's
  std::vector<std::string> args;
};

std::vector<ArgvCase> argv_seeds(const std::string& ini) {
  return {
      {false, {"--scenario", "above", "--gains.C1=2", "--sim.dt", "0.005", "--out", "x"}},
      {false, {"--sim.tf=1", "--out", "run", "--init.q=1,2,3", "--target.list=1,1,1; 2,2,2", "-q"}},
      {false, {"--scenario=horizontal-random", "--disturbance.impulses=1:0.1,0,0; 2:0,0.2,0:0.05",
               "--target.times", "1, 2.5", "--target.mode=timed", "--out=o"}},
      {false, {"--config", ini, "--sim.seed=7", "--out", "x", "--quiet"}},
      {false, {"--model.mass=0.8", "--model.drag", "0.1,0.1,0.2", "--controller.law=geometric-se3",
               "--controller.plant=rotors", "--sim.integrator", "rk4", "--out", "r"}},
      {false, {"--init.random=true", "--init.tilt_max_deg=10", "--vehicle.mass=1.1",
               "--controller.tau2_frame", "body", "--out", "r"}},
      {true, {"--scenario", "above", "--samples", "20", "--seed", "3", "--jobs", "1", "--out", "mc", "-q"}},
      {true, {"--config=" + ini, "--samples=5", "-j", "2", "--seed=18446744073709551615", "--out", "mc"}},
      {true, {"--disturbance.random_count=2", "--disturbance.random_force=0.5", "-j2", "--out", "mc"}},
  };
}

/// The name of an option argument ("--sim.dt=1" -> "--sim.dt", "-j2" -> "-j"), or "".
std::string option_part(const std::string& a) {
  if (starts_with(a, "--")) return a.substr(0, a.find('='));
  if (a.size() >= 2 && a[0] == '-') return a.substr(0, 2);
  return "";
}

std::string long_name(const std::string& opt) {
  if (starts_with(opt, "--")) return opt.substr(2);
  static const std::vector<std::pair<std::string, std::string>> shorts{
      {"-h", "help"}, {"-q", "quiet"}, {"-j", "jobs"}};
  for (const auto& [s, l] : shorts)
    if (opt == s) return l;
  return "";
}

bool takes_value(const std::string& name) { return name != "help" && name != "quiet" && !name.empty(); }

/// (name, value) of every option given a value on the command line, the way boost reads them.
std::vector<std::pair<std::string, std::string>> option_values(const std::vector<std::string>& args) {
  std::vector<std::pair<std::string, std::string>> out;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "--") break;
    const std::string name = long_name(option_part(a));
    if (!takes_value(name)) continue;
    if (starts_with(a, "--") && contains(a, "="))
      out.emplace_back(name, a.substr(a.find('=') + 1));
    else if (!starts_with(a, "--") && a.size() > 2)
      out.emplace_back(name, a.substr(2));
    else if (k + 1 < args.size())
      out.emplace_back(name, args[++k]);
  }
  return out;
}

/// Whether `--name` (or its short alias) is an option argument of the command line.
bool given(const std::vector<std::string>& args, const std::string& name) {
  for (const auto& a : args)
    if (long_name(option_part(a)) == name) return true;
  return false;
}

/// An argument to insert: stray words, odd dashes, empty names.
std::string stray_argument(Rng& r) {
  static const std::vector<std::string> v{
      "extra", "-", "--", "---x", "-x", "--=x", "--=", "=", "", "-qz", "--sim", "--sim.", "--.dt",
      "--sim..dt", "\xE2\x80\x94sim.dt", "-qh", "--help=1", "--quiet=1", "--Out", "-j", "--jobs", "--seed=-1",
      "--samples=-3", "--samples", "0", "-jx", "--config=", "--config", "---sim.dt=", "---sim.dt=1"};
  return chance(r, 0.8) ? one_of(r, v) : odd_char(r);
}

/// A new option argument: a registry parameter or one of the command's options, with a value.
std::vector<std::string> new_option(Rng& r, const std::string& ini) {
  std::string name, value;
  if (chance(r, 0.7)) {
    const ParamSpec& p = one_of(r, param_table());
    name = p.name;
    value = value_for(r, p);
  } else {
    name = one_of(r, std::vector<std::string>{"jobs", "seed", "samples", "scenario", "config", "out"});
    const std::vector<std::string> files{ini, "", "/", ".", "missing.ini", "/dev/null", ini + "x"};
    const std::string scenario = one_of(r, scenario_catalog()).name;
    value = name == "scenario" ? (chance(r, 0.5) ? scenario : one_of(r, odd_numbers()))
          : name == "config"   ? one_of(r, files)
          : name == "out"      ? one_of(r, std::vector<std::string>{"", "o", "a/b", " "})
                               : (chance(r, 0.5) ? std::to_string(pick(r, 10)) : one_of(r, odd_numbers()));
  }
  if (chance(r, 0.5)) return {"--" + name + "=" + value};
  return {"--" + name, value};
}

/// Index of the value of the option argument at k (k itself for --name=value), or none.
std::optional<std::size_t> value_index(const std::vector<std::string>& args, std::size_t k) {
  const std::string name = long_name(option_part(args[k]));
  if (!takes_value(name)) return std::nullopt;
  if (contains(args[k], "=") || (!starts_with(args[k], "--") && args[k].size() > 2)) return k;
  if (k + 1 < args.size()) return k + 1;
  return std::nullopt;
}

void mutate_value_arg(Rng& r, std::vector<std::string>& args, std::size_t k) {
  const auto vi = value_index(args, k);
  if (!vi) return;
  const std::string name = long_name(option_part(args[k]));
  std::string& a = args[*vi];
  const std::size_t cut = *vi == k ? (starts_with(a, "--") ? a.find('=') + 1 : 2) : 0;
  const std::string v = mutate_value(r, a.substr(cut), find_param(name));
  a = a.substr(0, cut) + v;
}

void mutate_argv_once(Rng& r, std::vector<std::string>& args, const std::string& ini) {
  if (args.empty()) args.push_back("--out=x");
  const std::size_t i = pick(r, args.size()), j = pick(r, args.size());
  std::string& a = args[i];
  const std::string opt = option_part(a);
  switch (pick(r, 16)) {
    case 0: args.erase(args.begin() + static_cast<long>(i)); break;
    case 1: {
      const std::string copy = a;
      args.insert(args.begin() + static_cast<long>(j), copy);
      break;
    }
    case 2: std::swap(args[i], args[j]); break;
    case 3:
      if (opt.size() > 2) {
        const std::size_t k = 2 + pick(r, opt.size() - 2);
        a[k] = flip_case(a[k]);
      }
      break;
    case 4:
      if (opt.size() > 2) a[2 + pick(r, opt.size() - 2)] = static_cast<char>('a' + pick(r, 26));
      break;
    case 5: {  // --name=value <-> --name value
      if (starts_with(a, "--") && contains(a, "=")) {
        const std::string v = a.substr(a.find('=') + 1);
        a.resize(a.find('='));
        args.insert(args.begin() + static_cast<long>(i) + 1, v);
      } else if (starts_with(a, "--") && i + 1 < args.size()) {
        a += "=" + args[i + 1];
        args.erase(args.begin() + static_cast<long>(i) + 1);
      }
      break;
    }
    case 6: {  // the value goes missing
      if (starts_with(a, "--") && contains(a, "="))
        a.resize(a.find('=') + (chance(r, 0.5) ? 1 : 0));
      else if (value_index(args, i) == i + 1)
        args.erase(args.begin() + static_cast<long>(i) + 1);
      break;
    }
    case 7:
    case 8: {
      const auto more = new_option(r, ini);
      args.insert(args.begin() + static_cast<long>(j), more.begin(), more.end());
      break;
    }
    case 9: args.insert(args.begin() + static_cast<long>(j), stray_argument(r)); break;
    case 10:
      if (starts_with(a, "--"))
        a = one_of(r, std::vector<std::string>{"-", "---", "\xE2\x80\x94", "+", ""}) + a.substr(2);
      break;
    case 11:
      if (opt.size() > 3) a = a.substr(0, 2 + pick(r, opt.size() - 2)) + a.substr(opt.size());  // abbreviated
      break;
    case 12: a.insert(pick(r, a.size() + 1), odd_char(r)); break;
    default: mutate_value_arg(r, args, i); break;
  }
}

/// "" if the rejection message `msg` names the option as the header describes. stage: "parse",
/// "study", "out", "validate".
std::string argv_message_problem(const std::string& stage, const std::string& msg,
                                 const std::vector<std::string>& args) {
  if (stage == "validate") {
    const std::string name = msg.substr(2, msg.find(": ") - 2);
    return starts_with(msg, "--") && find_param(name) && contains(msg, ": ") ? ""
                                                                             : "validate names no parameter";
  }
  if (stage == "out") return starts_with(msg, "--out ") ? "" : "require_out names no --out";
  for (const auto& [name, value] : option_values(args))
    if (name == "config" && !value.empty() && starts_with(msg, value + ":")) return "";
  if (starts_with(msg, "unexpected argument '")) {
    const std::string q = quoted_after(msg, 0);
    for (const auto& a : args)
      if (shown(a) == q) return "";
    return "the unexpected argument is not one of the arguments";
  }
  if (!starts_with(msg, "--") || !contains(msg, ": ")) return "the message does not start with '--name: '";
  const std::string name = msg.substr(2, msg.find(": ") - 2);
  return given(args, name) ? "" : "--" + name + " is not on the command line";
}

/// "" if a boost error quotes an option argument of the command line and is a syntax error (a
/// value error must be ours, naming the option in our words).
std::string po_error_problem(const po::error& e, const std::vector<std::string>& args) {
  if (dynamic_cast<const po::validation_error*>(&e)) return "boost's wording for a bad value";
  const std::string msg = e.what();
  for (std::size_t at = msg.find('\''); at != std::string::npos; at = msg.find('\'', at + 1)) {
    const std::size_t end = msg.find('\'', at + 1);
    if (end == std::string::npos) break;
    const std::string q = msg.substr(at + 1, end - at - 1);
    for (const auto& a : args)
      if (starts_with(q, "-") && (starts_with(a, q) || long_name(option_part(a)) == long_name(q))) return "";
  }
  return "the message quotes no option argument";
}

/// What a subcommand does with its arguments before it flies; throws what it throws. stage tells
/// where it stopped. Returns false for --help.
bool run_argv(const ArgvCase& c, std::string& stage, Config& cfg, cli::CommonStudyOptions& common) {
  cli::RunCommand cmd(c.study ? "montecarlo" : "simulate", "--out DIR [options]", "fuzzed");
  if (c.study) cli::add_common_options(cmd.own_options(), 100);
  stage = "parse";
  if (!cmd.parse(c.args)) return false;
  stage = "study";
  if (c.study) {
    common = cli::read_common_options(cmd.vm());
    (void)cli::read_samples(cmd.vm());
  }
  stage = "out";
  (void)cmd.require_out();
  stage = "validate";
  validate(cmd.config());
  cfg = cmd.config();
  return true;
}

/// "" if every number given to an accepted command line reads as strtod/strtoull read it.
std::string accepted_values_problem(const std::vector<std::string>& args, const Config& cfg,
                                    const cli::CommonStudyOptions& common, bool study, Tally& tally) {
  for (const auto& [name, value] : option_values(args)) {
    if (const ParamSpec* p = find_param(name))
      if (auto problem = value_oracle_problem(cfg, *p, value, tally); !problem.empty()) return problem;
    if (study && name == "seed") {
      const std::string t = trimmed(value);
      if (contains(t, "-") || std::strtoull(t.c_str(), nullptr, 10) != common.seed)
        return "--seed accepted '" + value + "' as " + std::to_string(common.seed);
    }
  }
  return "";
}

ArgvCase make_argv_case(const std::vector<ArgvCase>& seeds, const std::string& ini, std::uint64_t seed,
                        std::size_t i) {
  Rng r(derive_seed(seed, i));
  ArgvCase c = one_of(r, seeds);
  const double u = r.uniform();
  const int n = u < 0.6 ? 1 : u < 0.85 ? 2 : 3 + static_cast<int>(pick(r, 3));
  for (int k = 0; k < n; ++k) mutate_argv_once(r, c.args, ini);
  for (auto& a : c.args) std::replace(a.begin(), a.end(), '\0', '\x01');  // argv holds C strings
  return c;
}

std::string describe(const ArgvCase& c) {
  return std::string(c.study ? "study" : "simulate") + ": " + argv_text(c.args);
}

/// One command-line case: "" or what is wrong.
std::string check_argv_case(const ArgvCase& c, Tally& tally) {
  std::string stage;
  Config cfg;
  cli::CommonStudyOptions common;
  std::string problem;
  try {
    if (!run_argv(c, stage, cfg, common)) return "";  // --help
    ++tally.accepted;
    problem = round_trip_problem(cfg);
    return problem.empty() ? accepted_values_problem(c.args, cfg, common, c.study, tally) : problem;
  } catch (const ConfigError& e) {
    problem = argv_message_problem(stage, e.what(), c.args);
    if (!problem.empty()) problem += " (ConfigError at " + stage + ")\nmessage: " + escaped(e.what());
  } catch (const cli::UsageError& e) {
    problem = argv_message_problem(stage, e.what(), c.args);
    if (!problem.empty()) problem += " (UsageError at " + stage + ")\nmessage: " + escaped(e.what());
  } catch (const po::error& e) {
    problem = stage == "parse" ? po_error_problem(e, c.args) : "boost error after parsing";
    if (!problem.empty())
      problem += " (" + std::string(typeid(e).name()) + ")\nmessage: " + escaped(e.what());
  } catch (const std::exception& e) {
    return "not a documented error type at " + stage + ": " + typeid(e).name() + ": " + e.what();
  }
  ++tally.rejected;
  return problem;
}

TEST(param_fuzz, MutatedCommandLinesParseAndRoundTripOrNameTheOption) {
  const std::uint64_t seed = fuzz_seed() + 1;
  const ConfigFile ini;
  const std::vector<ArgvCase> seeds = argv_seeds(ini.path());
  Tally tally;
  run_cases<ArgvCase>(
      "argv", seed, fuzz_cases(), tally,
      [&](std::size_t i) { return make_argv_case(seeds, ini.path(), seed, i); },
      [](const ArgvCase& c) { return describe(c); },
      [&](const ArgvCase& c) { return check_argv_case(c, tally); });
  std::cout << "argv: " << tally.cases << " cases, " << tally.accepted << " accepted, " << tally.rejected
            << " rejected, " << tally.value_oracle << " accepted values checked, slowest "
            << tally.slowest.count() * 1e3 << " ms\n";
  EXPECT_GT(tally.accepted, tally.cases / 20);
  EXPECT_GT(tally.rejected, tally.cases / 4);
  EXPECT_GT(tally.value_oracle, tally.cases / 20);
}

}  // namespace
}  // namespace varp
