// Gaussian cube reader (.cube, .cub, each also gzip-compressed): the volumetric
// output of quantum chemistry codes (Gaussian cubegen, ORCA, Psi4, CP2K,
// Quantum ESPRESSO's pp.x, ASE): electron densities, orbitals, potentials.
//
// Layout: two comment lines; "NATOMS X0 Y0 Z0 [NVAL]"; three lines "N_i
// Xi Yi Zi" (points along axis i and the step between them); |NATOMS| atom
// lines "Z charge x y z"; when NATOMS < 0 a line "M mo_1 ... mo_M" (M values
// per point, one per orbital); then the values, axis 1 slowest and axis 3
// fastest, NVAL (or M) per point, white-space separated however the lines
// break. A positive N_i gives that axis in bohr, a negative one in angstroms;
// the origin is in the units of axis 1.
//
// The grid is the file's own order: index i runs along axis 3, j along axis
// 2, k along axis 1, so nothing is reordered and the affine's columns are the
// three step vectors. World units are angstroms (1 bohr = 0.529177210903 Å,
// CODATA 2018). With several values per point the first is read, and the
// description says so.
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include "volume/volume_internal.h"

namespace isc {
namespace volume_detail {

namespace {

constexpr double kBohr = 0.529177210903;  // angstroms (CODATA 2018)

class Text {
 public:
  Text(const std::string& file, std::vector<uint8_t> bytes) : file_(file), b_(std::move(bytes)) {}

  // The next line (without its end), or false at the end of the text.
  bool line(std::string_view* out) {
    if (pos_ >= b_.size()) return false;
    const char* s = reinterpret_cast<const char*>(b_.data());
    size_t e = pos_;
    while (e < b_.size() && s[e] != '\n') ++e;
    *out = std::string_view(s + pos_, e - pos_);
    if (!out->empty() && out->back() == '\r') out->remove_suffix(1);
    pos_ = e + 1;
    ++line_;
    return true;
  }
  // The next white-space separated token from here on, across lines.
  bool token(std::string_view* out) {
    const char* s = reinterpret_cast<const char*>(b_.data());
    while (pos_ < b_.size() && (s[pos_] == ' ' || s[pos_] == '\t' || s[pos_] == '\r' || s[pos_] == '\n' ||
                                s[pos_] == '\f' || s[pos_] == '\v')) {
      if (s[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= b_.size()) return false;
    const size_t b = pos_;
    while (pos_ < b_.size() && !(s[pos_] == ' ' || s[pos_] == '\t' || s[pos_] == '\r' || s[pos_] == '\n' ||
                                 s[pos_] == '\f' || s[pos_] == '\v'))
      ++pos_;
    *out = std::string_view(s + b, pos_ - b);
    return true;
  }
  uint32_t line_number() const { return line_ + 1; }  // of the text at the cursor
  uint32_t last_line() const { return line_; }         // of the last line read by line()
  size_t size() const { return b_.size(); }
  [[noreturn]] void fail_header(uint32_t line, const std::string& what) const {
    fail(ErrorCode::VolumeHeader, file_, "line " + std::to_string(line) + ": " + what);
  }

 private:
  const std::string& file_;
  std::vector<uint8_t> b_;
  size_t pos_ = 0;
  uint32_t line_ = 0;  // lines consumed
};

std::vector<uint8_t> read_text(const std::string& path) {
  InputFile f(path);
  uint8_t magic[2] = {0, 0};
  if (f.size() >= 2) f.read_at(0, magic, 2);
  if (!(magic[0] == 0x1f && magic[1] == 0x8b)) return f.read_prefix(0, size_t(f.size()));
  FileInflater inf(f, 0, f.size());
  const uint64_t cap = max_inflated_size(f.size());
  std::vector<uint8_t> out;
  for (;;) {
    const size_t at = out.size();
    const size_t step = size_t(1) << 20;
    if (at >= cap) break;
    out.resize(at + size_t(std::min<uint64_t>(step, cap - at)));
    const uint64_t got = inf.read(out.data() + at, out.size() - at);
    out.resize(at + size_t(got));
    if (got == 0) break;
  }
  return out;
}

std::string shown(std::string_view w) { return quote(w); }

}  // namespace

Volume read_cube(const std::string& path, const std::string& array) {
  Text t(path, read_text(path));
  std::string_view l1, l2, l;
  if (!t.line(&l1) || !t.line(&l2)) {
    fail(ErrorCode::VolumeFormat, path, "file ends within the two comment lines of a Gaussian cube file");
  }
  // NATOMS X0 Y0 Z0 [NVAL]
  if (!t.line(&l)) t.fail_header(3, "the file ends before the 'NATOMS X0 Y0 Z0' line");
  std::vector<std::string> w = split_ws(l);
  int64_t natoms = 0, nval = 1;
  double origin[3];
  if ((w.size() != 4 && w.size() != 5) || !parse_int(w[0], &natoms)) {
    fail(ErrorCode::VolumeFormat, path,
         "line 3 = " + shown(l) + " is not 'NATOMS X0 Y0 Z0 [NVAL]': not a Gaussian cube file");
  }
  for (int a = 0; a < 3; ++a) {
    if (!parse_double(w[1 + size_t(a)], &origin[a]) || !std::isfinite(origin[a])) {
      t.fail_header(3, "origin " + std::string(1, char('X' + a)) + "0 = " + shown(w[1 + size_t(a)]) +
                           " is not a finite number");
    }
  }
  if (w.size() == 5 && (!parse_int(w[4], &nval) || nval < 1 || nval > 1000000)) {
    t.fail_header(3, "NVAL = " + shown(w[4]) + " is not a count of values per point in 1..1000000");
  }
  if (natoms < -1000000 || natoms > 1000000) {
    t.fail_header(3, "NATOMS = " + std::to_string(natoms) + " is outside -1000000..1000000");
  }
  // Three axes: N_i and the step vector.
  int64_t n[3];
  double step[3][3];
  bool bohr[3];
  for (int i = 0; i < 3; ++i) {
    if (!t.line(&l)) t.fail_header(4 + uint32_t(i), "the file ends before axis " + std::to_string(i + 1));
    w = split_ws(l);
    if (w.size() != 4 || !parse_int(w[0], &n[i])) {
      t.fail_header(t.last_line(), "axis " + std::to_string(i + 1) + " = " + shown(l) + " is not 'N X Y Z'");
    }
    for (int a = 0; a < 3; ++a) {
      if (!parse_double(w[1 + size_t(a)], &step[i][a]) || !std::isfinite(step[i][a])) {
        t.fail_header(t.last_line(), "axis " + std::to_string(i + 1) + " step " + std::string(1, char('X' + a)) +
                                         " = " + shown(w[1 + size_t(a)]) + " is not a finite number");
      }
    }
    if (n[i] == 0) t.fail_header(t.last_line(), "axis " + std::to_string(i + 1) + " has N = 0 points");
    bohr[i] = n[i] > 0;
    n[i] = n[i] < 0 ? -n[i] : n[i];
  }
  // The grid in file order: i along axis 3 (fastest), j along 2, k along 1.
  const int64_t dims[3] = {n[2], n[1], n[0]};
  check_dims(path, "N3, N2, N1", dims);
  // Atoms (skipped), then for NATOMS < 0 the orbital line.
  const int64_t atoms = natoms < 0 ? -natoms : natoms;
  for (int64_t a = 0; a < atoms; ++a) {
    if (!t.line(&l)) {
      t.fail_header(t.last_line() + 1, "the file ends after " + std::to_string(a) + " of the " +
                                           std::to_string(atoms) + " atom lines NATOMS declares");
    }
    if (split_ws(l).size() != 5) {
      t.fail_header(t.last_line(), "atom " + std::to_string(a + 1) + " = " + shown(l) + " is not 'Z charge x y z'");
    }
  }
  std::string mos;               // the orbital read, by its number in the file
  std::vector<std::string> orbitals;
  if (natoms < 0) {
    std::string_view m;
    int64_t count = 0;
    const uint32_t at = t.line_number();
    if (!t.token(&m) || !parse_int(m, &count) || count < 1 || count > 1000000) {
      t.fail_header(at, "NATOMS < 0 asks for an orbital count, found " + shown(m));
    }
    for (int64_t i = 0; i < count; ++i) {
      std::string_view id;
      int64_t v;
      if (!t.token(&id) || !parse_int(id, &v)) {
        t.fail_header(t.line_number(), "orbital number " + std::to_string(i + 1) + " of " + std::to_string(count) +
                                           " = " + shown(id) + " is not an integer");
      }
      orbitals.emplace_back(id);
    }
    nval = count;
  }
  // Which of the values per point is read: the first, or `array` (an orbital
  // number from the orbital line, or with NVAL a position 1..NVAL).
  int64_t pick = 0;
  if (!orbitals.empty()) {
    std::string list;
    pick = -1;
    for (size_t i = 0; i < orbitals.size(); ++i) {
      if (array.empty() ? i == 0 : orbitals[i] == array) pick = int64_t(i);
      if (i < 20) list += (list.empty() ? "" : " ") + orbitals[i];
    }
    if (pick < 0) {
      fail(ErrorCode::InvalidArgument, path,
           "no orbital " + quote(array) + " on the orbital line (it lists " + list +
               (orbitals.size() > 20 ? " ..." : "") + ")");
    }
    mos = orbitals[size_t(pick)];
  } else if (!array.empty()) {
    int64_t k = 0;
    if (!parse_int(array, &k) || k < 1 || k > nval) {
      fail(ErrorCode::InvalidArgument, path,
           "value " + quote(array) + " per point: the file has " + std::to_string(nval) +
               " values per point and no orbital numbers, so the value is chosen by its position 1.." +
               std::to_string(nval));
    }
    pick = k - 1;
  }

  Volume vol;
  vol.type = VoxelType::F64;
  vol.dims = {uint32_t(dims[0]), uint32_t(dims[1]), uint32_t(dims[2])};
  const uint64_t points = vol.voxel_count(), values = points * uint64_t(nval);
  // Every value takes at least two bytes of text ("0" and a separator).
  if (values > t.size() / 2 + 1) {
    fail(ErrorCode::VolumeData, path,
         "the header declares " + std::to_string(values) + " values (" + std::to_string(n[0]) + " x " +
             std::to_string(n[1]) + " x " + std::to_string(n[2]) + " points x " + std::to_string(nval) +
             "), more than the file's " + std::to_string(t.size()) + " bytes of text can hold");
  }
  allocate_data(vol, path);
  double* out = reinterpret_cast<double*>(vol.data.data());
  std::string_view tok;
  for (uint64_t v = 0; v < values; ++v) {
    if (!t.token(&tok)) {
      fail(ErrorCode::VolumeData, path,
           "the file ends after " + std::to_string(v) + " of the " + std::to_string(values) +
               " values the header declares");
    }
    double x;
    if (!parse_double(tok, &x)) {
      fail(ErrorCode::VolumeData, path,
           "line " + std::to_string(t.line_number()) + ": value " + std::to_string(v + 1) + " = " + shown(tok) +
               " is not a number");
    }
    if (v % uint64_t(nval) == uint64_t(pick)) {
      // File point p = (i1 * N2 + i2) * N3 + i3 is grid voxel i3 + N3 (i2 + N2 i1): the same index.
      std::memcpy(out + v / uint64_t(nval), &x, 8);
    }
  }
  if (t.token(&tok)) {
    fail(ErrorCode::VolumeData, path,
         "line " + std::to_string(t.line_number()) + ": " + shown(tok) + " follows the " + std::to_string(values) +
             " values the header declares");
  }

  // Affine: columns = steps of axes 3, 2, 1 in angstroms; the origin in axis 1's units.
  for (int c = 0; c < 3; ++c) {
    const int i = 2 - c;
    for (int r = 0; r < 3; ++r) vol.affine.m[r][c] = step[i][r] * (bohr[i] ? kBohr : 1.0);
  }
  for (int r = 0; r < 3; ++r) vol.affine.m[r][3] = origin[r] * (bohr[0] ? kBohr : 1.0);
  if (vol.affine.determinant() == 0) {
    fail(ErrorCode::VolumeHeader, path, "lines 4-6: the three axis step vectors are linearly dependent");
  }
  vol.units = "angstrom";
  std::string d = trim(std::string(l1));
  const std::string d2 = trim(std::string(l2));
  if (!d2.empty()) d += (d.empty() ? "" : "; ") + d2;
  if (nval > 1) {
    d += (d.empty() ? "" : "; ") + (pick == 0 ? std::string("first") : "value " + std::to_string(pick + 1)) + " of " +
         std::to_string(nval) + " values per point" + (mos.empty() ? "" : " (orbital " + mos + ")");
  }
  std::string clean;
  for (char c : d) clean += (c >= 0x20 && c < 0x7f) ? c : '?';
  vol.description = clean;
  vol.source = path;
  vol.format = "cube";
  return vol;
}

}  // namespace volume_detail
}  // namespace isc
