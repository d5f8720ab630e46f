// Helpers shared by the fuzz targets of tests/fuzz (libFuzzer entry points,
// also linked into the corpus replay drivers of the normal build).
//
// The targets call the public readers. The volume readers and the glTF reader
// take a path (they open detached data files and external buffers relative to
// it), so those targets write the input to a scratch file first; the scratch
// folder is private to the process (mkdtemp under /dev/shm when it exists,
// else $TMPDIR or /tmp) and removed at exit.
#ifndef ISC_TESTS_FUZZ_FUZZ_UTIL_H
#define ISC_TESTS_FUZZ_FUZZ_UTIL_H

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace isc_fuzz {

// Writes data[0..size) to the scratch file `name` (a bare file name, e.g.
// "input.nii.gz"), replacing it, and returns its path. Aborts on I/O errors
// (a broken harness must not look like a clean run).
std::string write_scratch(const std::string& name, const uint8_t* data, size_t size);

// Removes every entry of the scratch folder, so that an input that writes
// several files (a header and its data file) sees only the files it wrote,
// whatever earlier inputs left there (runs stay reproducible).
void clear_scratch();

// Companion files that are not regular files, made only inside the scratch
// folder (a bare `name`), for readers that open a second file a header
// names: a FIFO without a writer, an empty folder. Return the path; abort on
// errors like write_scratch.
std::string make_scratch_fifo(const std::string& name);
std::string make_scratch_dir(const std::string& name);

// The second file of a two-file input (a .hdr's .img, a detached header's
// data file), by kind: a regular file holding data[0..size), no file at all,
// a FIFO or a folder (the last two: the reader must reject them without
// blocking). Selected by bits of the input: kind_bits % 8, where 1 = missing,
// 2 = FIFO, 3 = folder and every other value a regular file (so that most
// mutations keep the data).
enum class Companion { Regular, Missing, Fifo, Folder };
Companion companion_kind(unsigned kind_bits);
void write_companion(Companion kind, const std::string& name, const uint8_t* data, size_t size);

// The input layout of the two-file targets (nifti_pair, detached): byte 0
// flags (bits 2.. the companion kind), bytes 1-2 the header length (little
// endian, cut to what is there), the header, then the companion's bytes.
struct TwoFiles {
  unsigned flags = 0;
  Companion kind = Companion::Regular;
  const uint8_t* head = nullptr;
  size_t head_size = 0;
  const uint8_t* rest = nullptr;
  size_t rest_size = 0;
};
// False when the input is shorter than its 3 fixed bytes.
bool split_two_files(const uint8_t* data, size_t size, TwoFiles* out);

// Aborts with a message: a property of the code under test is violated.
[[noreturn]] void fail(const char* target, const std::string& what);

}  // namespace isc_fuzz

#endif
