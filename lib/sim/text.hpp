// Small text helpers of the command-line studies: comma-separated option values, lists in messages
// ("valid: a, b, c") and user text quoted in messages.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace varp::text {

/// Whether `list` holds `item` (option values against their valid names).
inline bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

/// s without leading and trailing blanks (spaces, tabs, CR, LF).
inline std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

/// The trimmed, non-empty items of `list` separated by `sep` ("a, b,,c" -> a, b, c); with
/// `unique`, repeated items are kept once (first occurrence).
inline std::vector<std::string> split_list(std::string_view list, char sep = ',', bool unique = false) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = list.find(sep, start);
    const std::string item(trim(list.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start)));
    if (!item.empty() && (!unique || std::find(out.begin(), out.end(), item) == out.end())) out.push_back(item);
    if (k == std::string_view::npos) break;
    start = k + 1;
  }
  return out;
}

/// Every trimmed item of `list` separated by `sep`, empty ones included ("a,,b" -> a, "", b; "" ->
/// one empty item): for parsers that report an empty entry instead of skipping it.
inline std::vector<std::string> split_fields(std::string_view list, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = list.find(sep, start);
    parts.emplace_back(trim(list.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start)));
    if (k == std::string_view::npos) break;
    start = k + 1;
  }
  return parts;
}

/// s in single quotes for a message, control characters (NUL, ESC, CR, tab, ...) shown as \xNN:
/// a message stays one readable line that a NUL does not cut short.
inline std::string quoted(std::string_view s) {
  std::string out = "'";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "'";
}

/// "1 flight", "2 flights", "0 flights": a count with its noun in the right number (`plural` for
/// nouns that do not just add an s: count(n, "success", "successes")).
inline std::string count(std::size_t n, std::string_view singular, std::string_view plural = {}) {
  std::string s = std::to_string(n) + ' ';
  if (n == 1) return s += singular;
  if (plural.empty()) return (s += singular) += 's';
  return s += plural;
}

/// The items joined by `sep`.
inline std::string join(const std::vector<std::string>& v, std::string_view sep = ", ") {
  std::string s;
  for (const auto& x : v) {
    if (!s.empty()) s += sep;
    s += x;
  }
  return s;
}

/// argv as one line a POSIX shell splits back into argv (arguments quoted where needed).
inline std::string shell_join(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    if (!out.empty()) out += ' ';
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                         "0123456789_./=:,+-@%") == std::string::npos;
    if (plain) {
      out += a;
      continue;
    }
    out += '\'';
    for (const char c : a) {
      if (c == '\'')
        out += "'\\''";
      else
        out += c;
    }
    out += '\'';
  }
  return out;
}

}  // namespace varp::text
