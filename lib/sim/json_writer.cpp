#include "varp/sim/json_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "varp/sim/number_text.hpp"

namespace varp {

// ---------------------------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------------------------

std::string json_string(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (u < 0x20) {
          static const char* hex = "0123456789abcdef";
          out += "\\u00";
          out += hex[u >> 4];
          out += hex[u & 0xf];
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

void JsonWriter::newline() {
  out_ += '\n';
  out_.append(2 * stack_.size(), ' ');
}

void JsonWriter::before_item() {
  if (stack_.empty()) {
    if (!out_.empty()) throw std::logic_error("JsonWriter: a second top-level value");
    return;
  }
  if (after_key_) {
    after_key_ = false;
    return;
  }
  Level& top = stack_.back();
  if (top.object) throw std::logic_error("JsonWriter: a value in an object needs a key");
  if (!top.empty) out_ += top.inline_items ? ", " : ",";
  if (!top.inline_items) newline();
  top.empty = false;
}

JsonWriter& JsonWriter::key(std::string_view k) {
  if (stack_.empty() || !stack_.back().object || after_key_)
    throw std::logic_error("JsonWriter: key outside an object");
  Level& top = stack_.back();
  if (!top.empty) out_ += top.inline_items ? ", " : ",";
  if (!top.inline_items) newline();
  top.empty = false;
  out_ += json_string(k);
  out_ += ": ";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  const bool in_inline = !stack_.empty() && stack_.back().inline_items;
  before_item();
  out_ += '{';
  stack_.push_back({true, in_inline, true});
  return *this;
}

JsonWriter& JsonWriter::begin_array(bool inline_items) {
  const bool in_inline = !stack_.empty() && stack_.back().inline_items;
  before_item();
  out_ += '[';
  stack_.push_back({false, inline_items || in_inline, true});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back().object || after_key_)
    throw std::logic_error("JsonWriter: end_object without a matching begin_object");
  const Level l = stack_.back();
  stack_.pop_back();
  if (!l.empty && !l.inline_items) newline();
  out_ += '}';
  if (stack_.empty()) out_ += '\n';
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || stack_.back().object)
    throw std::logic_error("JsonWriter: end_array without a matching begin_array");
  const Level l = stack_.back();
  stack_.pop_back();
  if (!l.empty && !l.inline_items) newline();
  out_ += ']';
  if (stack_.empty()) out_ += '\n';
  return *this;
}

JsonWriter& JsonWriter::raw(std::string_view token) {
  before_item();
  out_ += token;
  if (stack_.empty()) out_ += '\n';
  return *this;
}

JsonWriter& JsonWriter::value(double x) { return std::isfinite(x) ? raw(format_number(x)) : null(); }

JsonWriter& JsonWriter::value(std::optional<double> x) { return x ? value(*x) : null(); }

JsonWriter& JsonWriter::value(bool b) { return raw(b ? "true" : "false"); }

JsonWriter& JsonWriter::value(std::string_view s) { return raw(json_string(s)); }

JsonWriter& JsonWriter::numbers(const double* x, std::size_t n) {
  begin_array(true);
  for (std::size_t i = 0; i < n; ++i) value(x[i]);
  return end_array();
}

}  // namespace varp
