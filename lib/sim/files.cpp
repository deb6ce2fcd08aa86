#include "varp/sim/files.hpp"

#include <unistd.h>
#include <fcntl.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace fs = std::filesystem;

namespace varp {

namespace {
std::string pid_suffix() { return std::to_string(static_cast<long>(::getpid())); }
// Appended rather than `"'" + p.string()`: GCC 12 reports a false -Wstringop-overflow on that
// operator+ once it is inlined here.
std::string q(const fs::path& p) {
  std::string s = "'";
  s += p.string();
  s += '\'';
  return s;
}
}  // namespace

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

}  // namespace varp
