// Atomic file output (internal).
//
// Every file libisc and the `isc` tool write goes through here, so an output
// path never holds a partial file: data goes to PATH.tmp-XXXXXX in the same
// folder (mkstemp), and only a successful commit() renames it to PATH. Any
// failure (unwritable folder, full disk, a failed fwrite/fflush/fclose/rename)
// throws isc::Error(ErrorCode::Io) naming the path and strerror(errno), and
// removes the temporary file. Without `overwrite`, an existing PATH throws
// isc::Error(ErrorCode::OutputExists) and is left untouched; the check is made
// when the writer is created (to fail before any work) and again at commit,
// where it is atomic (link(2) instead of rename(2)).
#ifndef ISC_UTIL_ATOMIC_FILE_H
#define ISC_UTIL_ATOMIC_FILE_H

#include <cstddef>
#include <cstdio>
#include <string>

namespace isc::detail {

// Writes `size` bytes to `path` atomically. `durable` adds fsync(2) of the
// file and of its folder before returning (slower; off by default).
void write_file_atomic(const std::string& path, const void* data, size_t size, bool overwrite,
                       bool durable = false);

// Throws ErrorCode::OutputExists with the message "<path>: output exists; use
// --force to overwrite" when `path` exists (as anything, even a dangling
// symlink). Lets a caller fail before doing expensive work.
void check_output_absent(const std::string& path);

// Streaming variant. Not copyable; movable is not needed.
class AtomicWriter {
 public:
  AtomicWriter(const std::string& path, bool overwrite, bool durable = false);
  ~AtomicWriter();  // removes the temporary file unless commit() succeeded
  AtomicWriter(const AtomicWriter&) = delete;
  AtomicWriter& operator=(const AtomicWriter&) = delete;

  // Appends bytes; throws ErrorCode::Io on failure (the writer is then
  // finished: the temporary file is removed and further calls throw).
  void write(const void* data, size_t size);
  // Flushes, closes and renames to the final path. Throws on failure, after
  // removing the temporary file.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }
  bool committed() const { return committed_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);
  void discard() noexcept;

  std::string path_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool overwrite_ = false;
  bool durable_ = false;
  bool committed_ = false;
};

}  // namespace isc::detail

#endif  // ISC_UTIL_ATOMIC_FILE_H
