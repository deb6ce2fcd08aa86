#include "varp/studies/engine/read_output.hpp"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "varp/sim/text.hpp"

namespace varp::engine {

namespace fs = std::filesystem;

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// A JSON array's text on one line: whitespace outside strings collapsed to one space, none just
/// inside the brackets ("[\n  1,\n  2\n]" -> "[1, 2]").
std::string one_line(std::string_view raw) {
  std::string out;
  bool in_string = false, space = false;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const char c = raw[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < raw.size()) out += raw[++i];
      else if (c == '"') in_string = false;
      continue;
    }
    if (is_space(c)) {
      space = true;
      continue;
    }
    if (space && !out.empty() && out.back() != '[' && out.back() != '{' && c != ']' && c != '}') out += ' ';
    space = false;
    out += c;
    in_string = c == '"';
  }
  return out;
}

/// UTF-8 of the code point u.
void append_utf8(std::string& out, std::uint32_t u) {
  if (u < 0x80) {
    out += static_cast<char>(u);
  } else if (u < 0x800) {
    out += static_cast<char>(0xC0 | (u >> 6));
    out += static_cast<char>(0x80 | (u & 0x3F));
  } else if (u < 0x10000) {
    out += static_cast<char>(0xE0 | (u >> 12));
    out += static_cast<char>(0x80 | ((u >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (u & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (u >> 18));
    out += static_cast<char>(0x80 | ((u >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((u >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (u & 0x3F));
  }
}

/// A recursive-descent reader of one JSON object (RFC 8259), recording its leaves as JsonEntry.
class FlatJsonReader {
 public:
  FlatJsonReader(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  std::vector<JsonEntry> read() {
    skip_space();
    if (peek() != '{') fail("expected a JSON object ('{')");
    object("", true);
    skip_space();
    if (pos_ != t_.size()) fail("unexpected text after the object");
    return std::move(out_);
  }

 private:
  using Kind = JsonEntry::Kind;

  [[noreturn]] void fail(const std::string& what) const {
    const auto end = t_.begin() + static_cast<std::ptrdiff_t>(std::min(pos_, t_.size()));
    const auto line = 1 + std::count(t_.begin(), end, '\n');
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ": " + what);
  }
  char peek() const { return pos_ < t_.size() ? t_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < t_.size() && is_space(t_[pos_])) ++pos_;
  }
  void expect(char c, const char* what) {
    skip_space();
    if (peek() != c) fail(std::string("expected ") + what);
    ++pos_;
  }

  /// The object at pos_; its leaves are recorded under prefix + key when record is set.
  void object(const std::string& prefix, bool record) {
    expect('{', "'{'");
    skip_space();
    if (peek() == '}') {
      ++pos_;
      return;
    }
    for (;;) {
      skip_space();
      if (peek() != '"') fail("expected a key in double quotes");
      const std::string key = prefix + string();
      expect(':', ("':' after the key " + text::quoted(key)).c_str());
      value(key, record);
      skip_space();
      const char c = peek();
      if (c != ',' && c != '}') fail("expected ',' or '}' after the value of " + text::quoted(key));
      ++pos_;
      if (c == '}') return;
    }
  }

  void array() {
    expect('[', "'['");
    skip_space();
    if (peek() == ']') {
      ++pos_;
      return;
    }
    for (;;) {
      value("", false);
      skip_space();
      const char c = peek();
      if (c != ',' && c != ']') fail("expected ',' or ']' in an array");
      ++pos_;
      if (c == ']') return;
    }
  }

  void value(const std::string& key, bool record) {
    skip_space();
    const char c = peek();
    const std::size_t begin = pos_;
    Kind kind = Kind::literal;
    std::string text;
    if (c == '{') {
      object(key + ".", record);
      return;
    } else if (c == '[') {
      array();
      kind = Kind::array;
      text = one_line(t_.substr(begin, pos_ - begin));
    } else if (c == '"') {
      kind = Kind::string;
      text = string();
    } else if (c == '-' || is_digit(c)) {
      kind = Kind::number;
      text = number();
    } else {
      for (const std::string_view lit : {"true", "false", "null"})
        if (t_.substr(pos_, lit.size()) == lit) text = lit;
      if (text.empty())
        fail("expected a value" + (key.empty() ? std::string() : " for " + text::quoted(key)));
      pos_ += text.size();
    }
    if (record) out_.push_back({key, std::move(text), kind});
  }

  std::string number() {
    const std::size_t begin = pos_;
    const auto digits = [&] {
      const std::size_t d = pos_;
      while (is_digit(peek())) ++pos_;
      if (pos_ == d) fail("malformed number");
    };
    if (peek() == '-') ++pos_;
    if (peek() == '0') ++pos_;
    else digits();
    if (peek() == '.') {
      ++pos_;
      digits();
    }
    if (peek() == 'e' || peek() == 'E') {
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      digits();
    }
    return std::string(t_.substr(begin, pos_ - begin));
  }

  std::uint32_t hex4() {
    if (pos_ + 4 > t_.size()) fail("truncated \\u escape");
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = t_[pos_++];
      u <<= 4;
      if (is_digit(h)) u |= static_cast<std::uint32_t>(h - '0');
      else if (h >= 'a' && h <= 'f') u |= static_cast<std::uint32_t>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F') u |= static_cast<std::uint32_t>(h - 'A' + 10);
      else fail("malformed \\u escape");
    }
    return u;
  }

  std::string string() {
    ++pos_;  // the opening quote
    std::string s;
    for (;;) {
      if (pos_ >= t_.size()) fail("unterminated string");
      const char c = t_[pos_++];
      if (c == '"') return s;
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
      if (c != '\\') {
        s += c;
        continue;
      }
      const char e = peek();
      ++pos_;
      switch (e) {
        case '"': case '\\': case '/': s += e; break;
        case 'b': s += '\b'; break;
        case 'f': s += '\f'; break;
        case 'n': s += '\n'; break;
        case 'r': s += '\r'; break;
        case 't': s += '\t'; break;
        case 'u': {
          std::uint32_t u = hex4();
          if (u >= 0xD800 && u < 0xDC00 && t_.substr(pos_, 2) == "\\u") {
            pos_ += 2;
            const std::uint32_t low = hex4();
            if (low < 0xDC00 || low >= 0xE000) fail("unpaired surrogate in a \\u escape");
            u = 0x10000 + ((u - 0xD800) << 10) + (low - 0xDC00);
          }
          append_utf8(s, u);
          break;
        }
        default: fail("unknown escape in a string");
      }
    }
  }

  std::string_view t_;
  const std::string& source_;
  std::size_t pos_ = 0;
  std::vector<JsonEntry> out_;
};

/// The words of a command line as text::shell_join writes it (plain words and single-quoted ones,
/// a quote inside written '\'').
std::vector<std::string> shell_words(std::string_view line) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\'') {
      const std::size_t close = line.find('\'', i + 1);
      w.append(line.substr(i + 1, close == std::string_view::npos ? close : close - i - 1));
      i = close == std::string_view::npos ? line.size() : close;
      in_word = true;
    } else if (c == '\\' && i + 1 < line.size()) {
      w += line[++i];
      in_word = true;
    } else if (is_space(c)) {
      if (in_word) words.push_back(std::move(w));
      w.clear();
      in_word = false;
    } else {
      w += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(std::move(w));
  return words;
}

}  // namespace

std::vector<JsonEntry> read_flat_json(std::string_view text, const std::string& source) {
  return FlatJsonReader(text, source).read();
}

std::vector<JsonEntry> read_flat_json_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  if (in) ss << in.rdbuf();
  if (!in || in.bad()) throw std::runtime_error("cannot read " + text::quoted(file.string()));
  return read_flat_json(ss.str(), file.string());
}

std::string read_manifest_owner(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return {};
  std::string study, command;
  for (const auto& e : read_flat_json_file(file)) {
    if (e.kind != JsonEntry::Kind::string) continue;
    if (e.key == "study") study = e.text;
    if (e.key == "command") command = e.text;
  }
  if (!study.empty()) return study;
  if (command.find_first_of(" \t") == std::string::npos) return command;
  const auto words = shell_words(command);
  return words.size() > 1 ? words[1] : std::string();
}

}  // namespace varp::engine
