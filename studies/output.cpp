#include "output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <stdexcept>

#include "config.hpp"
#include "params.hpp"
#include "study.hpp"

namespace fs = std::filesystem;

namespace varp {

namespace {

std::string pid_suffix() { return std::to_string(static_cast<long>(::getpid())); }

std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

/// Why `dir` must not be replaced ("" if it may): it is not a directory, or it is a non-empty
/// directory that is not a varp output (no manifest.json).
std::string refuse_reason(const fs::path& dir) {
  std::error_code ec;
  if (!present(dir)) return {};
  if (!fs::is_directory(dir, ec)) return q(dir) + " exists and is not a directory";
  if (!fs::is_empty(dir, ec) && !fs::exists(dir / "manifest.json", ec))
    return q(dir) + " exists and is not a varp output directory (no manifest.json); refusing to replace it";
  return {};
}

/// "dir/" -> "dir"; ConfigError for a path without a usable last component ("", ".", "..").
fs::path checked_out(fs::path out) {
  if (!out.empty() && !out.has_filename()) out = out.parent_path();
  const std::string name = out.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw ConfigError("--out: " + q(out) + " is not a usable directory name");
  return out;
}

[[noreturn]] void cannot_create(const fs::path& out, const std::error_code& ec) {
  throw ConfigError("--out: cannot create output directory " + q(out) + ": " + ec.message());
}

/// Create the parent directories of out and the temporary directory tmp beside it (a leftover of
/// this pid is removed first); ConfigError naming out if that fails.
void create_temporary(const fs::path& out, const fs::path& tmp) {
  std::error_code ec;
  if (!out.parent_path().empty()) {
    fs::create_directories(out.parent_path(), ec);
    if (ec) cannot_create(out, ec);
  }
  fs::remove_all(tmp, ec);
  ec.clear();
  if (!fs::create_directory(tmp, ec))
    cannot_create(out, ec ? ec : std::make_error_code(std::errc::file_exists));
}

void rename_or_throw(const fs::path& from, const fs::path& to, const std::string& what) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw std::runtime_error(what + ": cannot rename " + q(from) + " to " + q(to) + ": " + ec.message());
}

/// The pid P of a sibling named `<name><tag>P` whose process is gone or is this one; 0 otherwise.
pid_t stale_pid(const std::string& entry, const std::string& name, const std::string& tag) {
  const std::string prefix = name + tag;
  if (entry.size() <= prefix.size() || entry.size() > prefix.size() + 9 || entry.rfind(prefix, 0) != 0)
    return 0;
  long pid = 0;
  const char* first = entry.data() + prefix.size();
  const char* last = entry.data() + entry.size();
  const auto r = std::from_chars(first, last, pid);
  if (*first == '0' || r.ec != std::errc() || r.ptr != last || pid <= 0) return 0;
  const bool alive = ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
  return pid == ::getpid() || !alive ? static_cast<pid_t>(pid) : 0;
}

/// The names of the entries of tree that are not symlinks (the links are views of other entries).
std::vector<std::string> tree_entries(const fs::path& tree) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(tree, ec), end; !ec && it != end; it.increment(ec))
    if (!it->is_symlink(ec)) names.push_back(it->path().filename().string());
  if (ec) throw std::runtime_error("cannot read " + q(tree) + ": " + ec.message());
  return names;
}

/// Why the tree's entry `fresh` must not replace `old` ("" if it may): refuse_reason for a
/// directory, and a directory in the way of a file.
std::string replace_refusal(const fs::path& fresh, const fs::path& old) {
  std::error_code ec;
  if (fs::is_directory(fresh, ec)) return refuse_reason(old);
  if (fs::is_directory(old, ec)) return q(old) + " is a directory; refusing to replace it by a file";
  return {};
}

/// Move the entries of tree (not its links) into out, displacing the entries of those names into
/// old; every step is a rename that a later call repeats from where a kill stopped it.
void move_entries(const fs::path& tree, const fs::path& out, const fs::path& old, const std::string& what) {
  for (const auto& name : tree_entries(tree)) {
    if (present(out / name)) rename_or_throw(out / name, old / name, what);
    rename_or_throw(tree / name, out / name, what);
  }
}

/// Finish or remove the temporaries of one dead process (tmp = `<out>.tmp-P`, old = `<out>.old-P`).
void recover_one(const fs::path& out, const fs::path& tmp, const fs::path& old) {
  const std::string what = "--out: finishing the update of " + q(out) + " that an interrupted run began";
  if (present(old)) {
    if (present(tmp) && !present(out))
      rename_or_throw(tmp, out, what);  // OutputDir::commit, between its two renames
    else if (present(tmp))
      move_entries(tmp, out, old, what);  // OutputTree::commit, during its moves
    else if (!present(out))
      rename_or_throw(old, out, what);  // OutputDir::commit, restoring the old directory
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::remove_all(old, ec);
}

}  // namespace

void recover_stale_siblings(const fs::path& out) {
  if (!study::is_root()) return;
  const std::string name = out.filename().string();
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::vector<pid_t> pids;
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    for (const char* tag : {".tmp-", ".old-"})
      if (const pid_t pid = stale_pid(entry, name, tag);
          pid && std::find(pids.begin(), pids.end(), pid) == pids.end())
        pids.push_back(pid);
  }
  const auto sibling = [&](const char* tag, pid_t pid) {
    return out.parent_path() / (name + tag + std::to_string(static_cast<long>(pid)));
  };
  for (const pid_t pid : pids) recover_one(out, sibling(".tmp-", pid), sibling(".old-", pid));
}

void OutputDir::check(fs::path out) {
  out = checked_out(std::move(out));
  if (const std::string why = refuse_reason(out); !why.empty()) throw ConfigError("--out: " + why);
}

OutputDir::OutputDir(fs::path out) : out_(checked_out(std::move(out))) {
  recover_stale_siblings(out_);
  if (const std::string why = refuse_reason(out_); !why.empty()) throw ConfigError("--out: " + why);
  fs::path tmp = out_.parent_path() / (out_.filename().string() + ".tmp-" + pid_suffix());
  create_temporary(out_, tmp);
  tmp_ = std::move(tmp);
}

OutputDir::~OutputDir() {
  if (!committed_ && !tmp_.empty()) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void OutputDir::commit() {
  if (committed_) return;
  if (const std::string why = refuse_reason(out_); !why.empty()) throw std::runtime_error("--out: " + why);
  std::error_code ec;
  fs::path old;
  if (present(out_)) {
    old = out_.parent_path() / (out_.filename().string() + ".old-" + pid_suffix());
    fs::remove_all(old, ec);
    fs::rename(out_, old, ec);
    if (ec) throw std::runtime_error("--out: cannot replace " + q(out_) + ": " + ec.message());
  }
  fs::rename(tmp_, out_, ec);
  if (ec) {
    std::error_code ignored;
    if (!old.empty()) fs::rename(old, out_, ignored);
    throw std::runtime_error("--out: cannot rename " + q(tmp_) + " to " + q(out_) + ": " + ec.message());
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

// ---------------------------------------------------------------------------------------------
// OutputTree
// ---------------------------------------------------------------------------------------------

OutputTree::OutputTree(fs::path out) : out_(checked_out(std::move(out))) {
  std::error_code ec;
  if (present(out_) && !fs::is_directory(out_, ec))
    throw ConfigError("--out: " + q(out_) + " exists and is not a directory");
  recover_stale_siblings(out_);
  const std::string name = out_.filename().string();
  old_ = out_.parent_path() / (name + ".old-" + pid_suffix());
  fs::path tmp = out_.parent_path() / (name + ".tmp-" + pid_suffix());
  create_temporary(out_, tmp);
  tmp_ = std::move(tmp);
}

OutputTree::~OutputTree() {
  if (committed_ || keep_ || tmp_.empty()) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void OutputTree::link_other_entries() {
  if (!present(out_)) return;
  std::error_code ec;
  for (const auto& name : tree_entries(out_)) {
    if (present(tmp_ / name)) continue;
    fs::create_symlink(fs::path("..") / out_.filename() / name, tmp_ / name, ec);
    if (ec) throw std::runtime_error("cannot link " + q(tmp_ / name) + ": " + ec.message());
  }
}

/// Move tree entry `entry` into out (the entry of that name into old_ first). On failure returns
/// the error, with `restored` telling whether out's entry is back in place.
std::error_code OutputTree::install(const std::string& entry, bool& restored) {
  std::error_code ec, back;
  const bool had = present(out_ / entry);
  restored = true;
  if (had) fs::rename(out_ / entry, old_ / entry, ec);
  if (ec) return ec;
  fs::rename(tmp_ / entry, out_ / entry, ec);
  if (ec && had) fs::rename(old_ / entry, out_ / entry, back);
  restored = !back;
  return ec;
}

/// Put the installed entries back (the new ones into the tree, the old ones into out); false if a
/// rename fails (the tree and old_ are then kept for the next run to finish the update).
bool OutputTree::put_back(const std::vector<std::string>& installed) {
  std::error_code ec;
  for (auto it = installed.rbegin(); it != installed.rend() && !ec; ++it) {
    fs::rename(out_ / *it, tmp_ / *it, ec);
    if (!ec && present(old_ / *it)) fs::rename(old_ / *it, out_ / *it, ec);
  }
  return !ec;
}

void OutputTree::commit() {
  if (committed_) return;
  if (!present(out_)) {
    rename_or_throw(tmp_, out_, "--out");
    committed_ = true;
    return;
  }
  const std::vector<std::string> entries = tree_entries(tmp_);
  for (const auto& entry : entries)
    if (const std::string why = replace_refusal(tmp_ / entry, out_ / entry); !why.empty())
      throw std::runtime_error("--out: " + why);
  std::error_code ec;
  fs::remove_all(old_, ec);
  // From here on the tree is complete: a run killed during the moves is finished by the next one.
  if (!fs::create_directory(old_, ec))
    throw std::runtime_error("--out: cannot create " + q(old_) + ": " + (ec ? ec.message() : "it exists"));
  for (std::size_t i = 0; i < entries.size(); ++i) {
    bool restored = true;
    if (const std::error_code err = install(entries[i], restored)) {
      const auto moved = entries.begin() + static_cast<std::ptrdiff_t>(i);
      const bool undone = put_back({entries.begin(), moved}) && restored;
      if (undone) fs::remove_all(old_, ec);
      keep_ = !undone;
      throw std::runtime_error("--out: cannot move " + q(tmp_ / entries[i]) + " to " + q(out_ / entries[i]) +
                               ": " + err.message());
    }
  }
  committed_ = true;
  fs::remove_all(tmp_, ec);  // only the links are left
  fs::remove_all(old_, ec);
}

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

namespace {

/// Write all of data to fd; 0 or the errno of the failed write.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

void write_file_atomic(const fs::path& file, std::string_view content) {
  fs::path tmp = file;
  tmp += ".tmp-" + pid_suffix();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  int err = fd < 0 ? errno : write_all(fd, content.data(), content.size());
  if (fd >= 0 && ::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmp.c_str(), file.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write " + q(file) + ": " + std::strerror(err));
  }
}

FileWriter::FileWriter(fs::path file) : file_(std::move(file)) {
  fd_ = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) throw std::runtime_error("cannot create " + q(file_) + ": " + std::strerror(errno));
  buf_.reserve(kBuffer);
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FileWriter::write(std::string_view s) {
  buf_.append(s);
  if (buf_.size() >= kBuffer) flush();
}

void FileWriter::flush() {
  if (error_ == 0) error_ = write_all(fd_, buf_.data(), buf_.size());
  buf_.clear();
}

void FileWriter::close() {
  if (fd_ < 0) return;
  flush();
  if (::close(fd_) != 0 && error_ == 0) error_ = errno;
  fd_ = -1;
  if (error_ != 0) throw std::runtime_error("cannot write " + q(file_) + ": " + std::strerror(error_));
}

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
