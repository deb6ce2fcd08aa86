// Files written so that a reader never sees half of one: atomic whole-file writes and a buffered
// writer for long files whose errors are reported once, at the end.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace varp {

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

}  // namespace varp
