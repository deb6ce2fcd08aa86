// A minimal streaming JSON writer for summaries and manifests (numbers in shortest round-trip form).
#pragma once

#include <concepts>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace varp {

/// JSON string literal of s (with quotes), escaping '"', '\\' and control characters.
std::string json_string(std::string_view s);

/// A minimal streaming JSON writer, indented by two spaces. Numbers keep full precision
/// (shortest round-trip form); non-finite numbers and empty optionals are written as null.
///
///   JsonWriter j;
///   j.begin_object().key("t").value(1.5).key("ok").value(true).end_object();
///   write_file_atomic(dir / "x.json", j.str());
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  /// `inline_items`: the array is written on one line ([1, 2, 3]).
  JsonWriter& begin_array(bool inline_items = false);
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);

  JsonWriter& value(double x);
  JsonWriter& value(std::optional<double> x);
  JsonWriter& value(bool b);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }
  template <std::integral T>
    requires(!std::same_as<T, bool>)
  JsonWriter& value(T n) {
    return raw(std::to_string(n));
  }
  JsonWriter& null() { return raw("null"); }
  /// An inline array of numbers.
  JsonWriter& numbers(const double* x, std::size_t n);

  /// The document, ending in a newline once the outermost container is closed.
  const std::string& str() const { return out_; }

 private:
  JsonWriter& raw(std::string_view token);
  void before_item();
  void newline();
  struct Level {
    bool object, inline_items, empty;
  };
  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;
};

}  // namespace varp
