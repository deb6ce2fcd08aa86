// Output of the studies: a results directory that appears only when complete (temporary sibling,
// then rename), atomic file writes, a small JSON writer and the CSV number format.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>
#include <concepts>

namespace varp {

/// A results directory built under a temporary name and renamed into place by commit().
///
/// The constructor creates `<out>.tmp-<pid>` next to `out` (and missing parent directories); it
/// throws ConfigError("--out: cannot create output directory 'X': <reason>") if that is impossible,
/// and refuses (ConfigError) an `out` that exists and is not a directory, or is a non-empty
/// directory without a manifest.json (not a varp output: never deleted by replacing it).
/// commit() replaces `out` (an older varp output of that name is removed) by renaming; if the
/// object is destroyed uncommitted (a failed run), the temporary directory is removed, so a failed
/// run leaves nothing behind. What a killed run left (`<out>.tmp-<pid>`, `<out>.old-<pid>`) is
/// removed or finished by the next OutputDir for out (recover_stale_siblings).
class OutputDir {
 public:
  explicit OutputDir(std::filesystem::path out);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// Throw the ConfigError the constructor would throw for `out` (an existing file, a foreign
  /// non-empty directory, an unusable name) without creating anything: for studies that check
  /// --out before a long computation.
  static void check(std::filesystem::path out);

  /// The temporary directory to write into (until commit()).
  const std::filesystem::path& path() const { return tmp_; }
  /// The final directory.
  const std::filesystem::path& final_path() const { return out_; }
  /// Move the finished directory into place. Throws std::runtime_error if the rename fails.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path out_, tmp_;
  bool committed_ = false;
};

/// The entries of an existing results directory `out` replaced together (`varp reproduce`): the
/// new entries are built in `<out>.tmp-<pid>` beside out and commit() moves them into out, each by a
/// rename, displacing the entries of those names into `<out>.old-<pid>` (removed at the end).
/// Entries of out that the tree does not hold stay as they are. If out does not exist, commit()
/// renames the whole tree into place.
///
/// A run killed before commit() leaves out untouched. The displaced-entries directory exists only
/// during commit(), once the tree is complete: a run killed during commit()'s renames leaves it
/// behind, and the next OutputTree for out (its constructor) finishes the update (moves the rest of
/// the tree in), so that out holds either every old entry or every new one.
class OutputTree {
 public:
  /// Deals with what killed runs left beside out (recover_stale_siblings), then creates the
  /// temporary tree (and missing parent directories). Throws ConfigError("--out: cannot create
  /// output directory 'X': <reason>") if it cannot, and ConfigError if out exists and is not a
  /// directory.
  explicit OutputTree(std::filesystem::path out);
  ~OutputTree();
  OutputTree(const OutputTree&) = delete;
  OutputTree& operator=(const OutputTree&) = delete;

  /// The temporary tree to build the new entries in (until commit()).
  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return out_; }
  /// Make every entry of out that the tree does not hold visible in it (a relative symlink), for
  /// programs that read the results as a whole (the report); commit() does not move the links.
  void link_other_entries();
  /// Move the tree's entries into out. Throws std::runtime_error (naming the entry) if a move
  /// fails, after moving back what it had moved.
  void commit();

 private:
  std::error_code install(const std::string& entry, bool& restored);
  bool put_back(const std::vector<std::string>& installed);
  std::filesystem::path out_, tmp_, old_;
  bool committed_ = false, keep_ = false;
};

/// Remove or finish what killed runs left beside `out`: the siblings `<out>.tmp-<pid>` and
/// `<out>.old-<pid>` (OutputDir's and OutputTree's temporaries) whose pid is this process's or no
/// longer a running process. An update killed between its renames (a `.old-<pid>` is there) is
/// completed from its `.tmp-<pid>`, which was complete when the renames began; any other temporary
/// is removed. Anything else is left alone, as is any temporary of a running process. Only rank 0
/// of an MPI run looks (the others' pids are not this host's). Throws std::runtime_error if an
/// update cannot be completed.
void recover_stale_siblings(const std::filesystem::path& out);

/// Write `content` to `file` through a temporary name in the same directory and a rename, so that
/// readers see either the old file or the complete new one. Throws std::runtime_error("cannot
/// write 'FILE': <reason>") on failure (the temporary is removed).
void write_file_atomic(const std::filesystem::path& file, std::string_view content);

/// A file written front to back through a buffer (a trajectory): write() never throws, so that it
/// can be called from inside a computation; the first error is kept and close() reports it.
class FileWriter {
 public:
  /// Create (or truncate) file; throws std::runtime_error("cannot create 'FILE': <reason>").
  explicit FileWriter(std::filesystem::path file);
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;
  void write(std::string_view s);
  /// Write what is buffered and close; throws std::runtime_error("cannot write 'FILE': <reason>")
  /// if any write failed.
  void close();

 private:
  static constexpr std::size_t kBuffer = 1 << 16;
  void flush();
  std::filesystem::path file_;
  std::string buf_;
  int fd_ = -1;
  int error_ = 0;
};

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

/// A CSV field: quoted (with doubled quotes) when it holds a comma, quote or line break; line
/// breaks become spaces.
std::string csv_quote(const std::string& s);

/// CSV number format (trajectory.csv, summary.csv, every study table): the shortest text that
/// parses back to exactly x (std::to_chars), with "nan", "inf", "-inf" for non-finite values, so
/// that a file carries every digit of the computation.
std::string csv_number(double x);
/// A number for a message or a summary line: `significant` digits (%g style), "nan", "inf".
std::string text_number(double x, int significant = 10);
/// Append csv_number(x) to out (no allocation beyond out's growth).
void append_csv_number(std::string& out, double x);

/// Current UTC time, ISO 8601 ("2024-05-01T12:34:56Z").
std::string utc_timestamp();

}  // namespace varp
