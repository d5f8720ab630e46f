// Atomic file output: temp file in the same folder, rename at commit.
#include "util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <vector>

#include "isc/error.h"

namespace isc::detail {
namespace {

// strerror_r comes in two flavours (XSI returns int, GNU returns char*).
[[maybe_unused]] std::string strerror_result(int, const char* buf) { return buf; }
[[maybe_unused]] std::string strerror_result(const char* s, const char*) { return s; }

std::string error_string(int err) {
  char buf[256];
  buf[0] = '\0';
  std::string s = strerror_result(strerror_r(err, buf, sizeof buf), buf);
  return s.empty() ? "error " + std::to_string(err) : s;
}

[[noreturn]] void throw_io(const std::string& path, const std::string& what, int err) {
  throw Error(ErrorCode::Io, path + ": " + what + ": " + error_string(err));
}

// The process umask, read without changing it where possible: umask(2) can
// only be read by setting it, which races with other threads creating files.
mode_t process_umask() {
  static const mode_t mask = [] {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.compare(0, 6, "Umask:") == 0) {
        return static_cast<mode_t>(std::strtoul(line.c_str() + 6, nullptr, 8) & 0777);
      }
    }
    const mode_t m = ::umask(022);
    ::umask(m);
    return m;
  }();
  return mask;
}

std::string parent_folder(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

void sync_folder(const std::string& path) {
  const std::string dir = parent_folder(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_io(path, "cannot open folder '" + dir + "' to sync it", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot sync a folder; that is not a write failure.
  if (rc != 0 && err != EINVAL && err != EROFS && err != EBADF) {
    throw_io(path, "cannot sync folder '" + dir + "'", err);
  }
}

[[noreturn]] void throw_exists(const std::string& path) {
  throw Error(ErrorCode::OutputExists, path + ": output exists; use --force to overwrite");
}

}  // namespace

void check_output_absent(const std::string& path) {
  struct stat st;
  if (::lstat(path.c_str(), &st) == 0) throw_exists(path);
}

AtomicWriter::AtomicWriter(const std::string& path, bool overwrite, bool durable)
    : path_(path), overwrite_(overwrite), durable_(durable) {
  if (path.empty()) throw Error(ErrorCode::InvalidArgument, "output path is empty");
  if (!overwrite) check_output_absent(path);
  std::vector<char> name(path.begin(), path.end());
  static const char kSuffix[] = ".tmp-XXXXXX";
  name.insert(name.end(), kSuffix, kSuffix + sizeof kSuffix);  // with the NUL
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw_io(path, "cannot create a temporary file in '" + parent_folder(path) + "'", errno);
  temp_ = name.data();
  // mkstemp creates mode 0600; give the output the usual 0666 & ~umask.
  (void)::fchmod(fd, 0666 & ~process_umask());
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp_.c_str());
    throw_io(path, "cannot open temporary file '" + temp_ + "'", err);
  }
}

AtomicWriter::~AtomicWriter() { discard(); }

void AtomicWriter::discard() noexcept {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!committed_ && !temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
}

void AtomicWriter::fail(const std::string& what, int err) {
  discard();
  throw_io(path_, what, err);
}

void AtomicWriter::write(const void* data, size_t size) {
  if (file_ == nullptr) throw Error(ErrorCode::Io, path_ + ": write after the output was closed");
  if (size == 0) return;
  errno = 0;
  if (std::fwrite(data, 1, size, file_) != size) fail("write failed", errno ? errno : EIO);
}

void AtomicWriter::commit() {
  if (file_ == nullptr) throw Error(ErrorCode::Io, path_ + ": commit after the output was closed");
  errno = 0;
  if (std::fflush(file_) != 0 || std::ferror(file_)) fail("write failed", errno ? errno : EIO);
  if (durable_ && ::fsync(::fileno(file_)) != 0) fail("fsync failed", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  errno = 0;
  if (std::fclose(f) != 0) fail("write failed", errno ? errno : EIO);

  if (overwrite_) {
    if (std::rename(temp_.c_str(), path_.c_str()) != 0) fail("cannot rename '" + temp_ + "' to the output", errno);
  } else if (::link(temp_.c_str(), path_.c_str()) == 0) {
    ::unlink(temp_.c_str());  // link(2) refuses atomically to replace an existing path
  } else {
    const int err = errno;
    if (err == EEXIST) {
      discard();
      throw_exists(path_);
    }
    if (err != EPERM && err != ENOTSUP && err != EOPNOTSUPP && err != EMLINK && err != ENOSYS && err != EXDEV) {
      fail("cannot create the output", err);
    }
    // No hard links on this file system: check, then rename (not atomic).
    struct stat st;
    if (::lstat(path_.c_str(), &st) == 0) {
      discard();
      throw_exists(path_);
    }
    if (std::rename(temp_.c_str(), path_.c_str()) != 0) fail("cannot rename '" + temp_ + "' to the output", errno);
  }
  committed_ = true;
  temp_.clear();
  if (durable_) sync_folder(path_);
}

void write_file_atomic(const std::string& path, const void* data, size_t size, bool overwrite, bool durable) {
  AtomicWriter writer(path, overwrite, durable);
  writer.write(data, size);
  writer.commit();
}

}  // namespace isc::detail
