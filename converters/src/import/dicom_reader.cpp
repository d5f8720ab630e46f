// DICOM series -> volume (isc/convert/dicom.h).
//
// The files are parsed here, not by a DICOM library: Debian's GDCM, the
// obvious choice, aborts the process on an assertion for some malformed
// headers (pydicom's DICOMDIR test files, for one), and a reader of untrusted
// input must answer with an error instead. Only what a volume needs is read:
// the PS3.10 file meta information, then the top-level data elements of the
// data set up to the pixel data, in the uncompressed transfer syntaxes
// (implicit VR little endian, explicit VR little and big endian), RLE
// Lossless (PS3.5 Annex G, decoded here), lossless JPEG (T.81 process 14,
// jpeg_lossless.cpp), JPEG 2000 and JPEG-LS (OpenJPEG and CharLS,
// image_codecs.cpp), with the functional-group
// sequences of multi-frame files; other sequences are skipped by their
// lengths or delimiters, nested at most 32 deep. Every length is checked
// against the bytes left before it is used.
#include "isc/convert/dicom.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "format/limits.h"
#include "isc/error.h"
#include "image_codecs.h"
#include "jpeg_lossless.h"
#include "util/path.h"
#include "util/read_file.h"

namespace isc::convert {
namespace {

constexpr uint32_t tag(uint16_t g, uint16_t e) { return uint32_t(g) << 16 | e; }
constexpr uint32_t kTransferSyntax = tag(0x0002, 0x0010), kSeriesUid = tag(0x0020, 0x000E),
                   kSeriesDescription = tag(0x0008, 0x103E), kModality = tag(0x0008, 0x0060),
                   kPosition = tag(0x0020, 0x0032), kOrientation = tag(0x0020, 0x0037),
                   kPixelSpacing = tag(0x0028, 0x0030), kRows = tag(0x0028, 0x0010), kColumns = tag(0x0028, 0x0011),
                   kBitsAllocated = tag(0x0028, 0x0100), kBitsStored = tag(0x0028, 0x0101),
                   kPixelRepresentation = tag(0x0028, 0x0103), kSamplesPerPixel = tag(0x0028, 0x0002),
                   kFrames = tag(0x0028, 0x0008), kIntercept = tag(0x0028, 0x1052), kSlope = tag(0x0028, 0x1053),
                   kPhotometric = tag(0x0028, 0x0004), kPixelData = tag(0x7FE0, 0x0010),
                   kSharedGroups = tag(0x5200, 0x9229), kPerFrameGroups = tag(0x5200, 0x9230),
                   kPixelMeasures = tag(0x0028, 0x9110), kPlaneOrientation = tag(0x0020, 0x9116),
                   kPlanePosition = tag(0x0020, 0x9113), kValueTransformation = tag(0x0028, 0x9145),
                   kLossy = tag(0x0028, 0x2110), kLossyMethod = tag(0x0028, 0x2114);
constexpr uint32_t kItem = tag(0xFFFE, 0xE000), kItemEnd = tag(0xFFFE, 0xE00D), kSequenceEnd = tag(0xFFFE, 0xE0DD);
constexpr uint32_t kUndefined = 0xFFFFFFFFu;

// The attributes the reader uses and their value representations (for the
// implicit VR transfer syntax, whose elements do not carry one).
const char* known_vr(uint32_t t) {
  switch (t) {
    case kRows: case kColumns: case kBitsAllocated: case kBitsStored: case kPixelRepresentation:
    case kSamplesPerPixel:
      return "US";
    case kPosition: case kOrientation: case kPixelSpacing: case kIntercept: case kSlope:
      return "DS";
    case kFrames:
      return "IS";
    case kSeriesUid: case kTransferSyntax:
      return "UI";
    case kSeriesDescription:
      return "LO";
    case kModality: case kPhotometric: case kLossy: case kLossyMethod:
      return "CS";
    default:
      return nullptr;
  }
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw Error(ErrorCode::VolumeHeader, file + ": " + what);
}

std::string hex_tag(uint32_t t) {
  char b[16];
  std::snprintf(b, sizeof b, "(%04X,%04X)", unsigned(t >> 16), unsigned(t & 0xFFFF));
  return b;
}

// A data set or sequence item: the values of the known attributes (text for
// strings and numbers in text, the number for US) and the items of the kept
// sequences (the functional groups of multi-frame files, PS3.3 C.7.6.16).
struct Node {
  std::map<uint32_t, std::string> text;
  std::map<uint32_t, uint32_t> us;
  std::map<uint32_t, std::vector<Node>> seqs;
};

bool kept_sequence(uint32_t t) {
  return t == kSharedGroups || t == kPerFrameGroups || t == kPixelMeasures || t == kPlaneOrientation ||
         t == kPlanePosition || t == kValueTransformation;
}

// PS3.5 A.4: one fragment of encapsulated pixel data (file offset and
// length); for RLE Lossless (PS3.5 G.5) also its header: the number of
// segments and their offsets from the fragment's start.
struct Fragment {
  size_t offset = 0, length = 0;
  uint32_t segments = 0;
  uint32_t segment_offset[15] = {};
};
constexpr const char* kRleLossless = "1.2.840.10008.1.2.5";
// Lossless JPEG, process 14 (any predictor), and process 14 with predictor 1.
constexpr const char* kJpegLossless = "1.2.840.10008.1.2.4.57";
constexpr const char* kJpegLosslessSv1 = "1.2.840.10008.1.2.4.70";
// JPEG-LS lossless and near-lossless; JPEG 2000 lossless only, and lossless or lossy.
constexpr const char* kJpegLsLossless = "1.2.840.10008.1.2.4.80";
constexpr const char* kJpegLsNear = "1.2.840.10008.1.2.4.81";
constexpr const char* kJpeg2000Lossless = "1.2.840.10008.1.2.4.90";
constexpr const char* kJpeg2000 = "1.2.840.10008.1.2.4.91";
constexpr size_t kMaxFragments = 1 << 20;
enum class PixelCodec { Native, Rle, JpegLossless, JpegLs, Jpeg2000 };
const char* codec_name(PixelCodec c) {
  switch (c) {
    case PixelCodec::Rle: return "RLE Lossless";
    case PixelCodec::JpegLossless: return "lossless JPEG";
    case PixelCodec::JpegLs: return "JPEG-LS";
    case PixelCodec::Jpeg2000: return "JPEG 2000";
    default: return "uncompressed";
  }
}
constexpr const char* kReadSyntaxes =
    "only uncompressed, RLE Lossless, lossless JPEG, JPEG-LS and JPEG 2000 files are read";

// One parsed file: its top-level data set and where the pixel data is.
struct DicomFile : Node {
  std::vector<uint8_t> bytes;  // the whole file (released once the header is parsed, in a scan)
  std::string transfer_syntax;
  std::string unsupported_ts;  // a transfer syntax whose header is read but not its pixels
  bool big_endian = false;
  size_t pixel_offset = 0, pixel_length = 0;
  bool has_pixels = false, encapsulated = false;
  PixelCodec codec = PixelCodec::Native;
  std::vector<Fragment> fragments;  // encapsulated: after the Basic Offset Table, in order
};

class Parser {
 public:
  Parser(const std::string& file, const std::vector<uint8_t>& b) : file_(file), b_(b) {}

  // PS3.10 §7.1: 128-byte preamble, "DICM", then group 0002 in explicit VR
  // little endian; the data set in the transfer syntax it names.
  bool parse(DicomFile* out) {
    if (b_.size() < 132 || std::memcmp(b_.data() + 128, "DICM", 4) != 0) return false;
    out_ = out;
    size_t at = 132;
    explicit_ = true;
    big_ = false;
    while (at + 4 <= b_.size() && u16(at) == 0x0002) {
      if (!element(&at, b_.size(), 0, out, true)) break;
    }
    const std::string ts = out->transfer_syntax = trimmed(out->text[kTransferSyntax]);
    if (ts == "1.2.840.10008.1.2") {
      explicit_ = false;
    } else if (ts == "1.2.840.10008.1.2.1") {
    } else if (ts == "1.2.840.10008.1.2.2") {
      big_ = true;
    } else if (ts == kRleLossless) {
      out->codec = PixelCodec::Rle;  // explicit VR little endian, PixelData encapsulated (PS3.5 A.4.2)
    } else if (ts == kJpegLossless || ts == kJpegLosslessSv1) {
      out->codec = PixelCodec::JpegLossless;  // the same, frames in JPEG (PS3.5 A.4.1, 8.2.1)
    } else if (ts == kJpegLsLossless || ts == kJpegLsNear) {
      out->codec = PixelCodec::JpegLs;  // frames in JPEG-LS (PS3.5 A.4.3, 8.2.3)
    } else if (ts == kJpeg2000Lossless || ts == kJpeg2000) {
      out->codec = PixelCodec::Jpeg2000;  // frames in JPEG 2000 codestreams (PS3.5 A.4.4, 8.2.4)
    } else if (ts == "1.2.840.10008.1.2.1.99") {
      fail(file_, "TransferSyntaxUID (0002,0010) is 1.2.840.10008.1.2.1.99, deflated explicit VR little endian; " +
                  std::string(kReadSyntaxes) + " (decompress first, e.g. with gdcmconv --raw IN OUT)");
    } else if (ts.empty()) {
      fail(file_, "the file meta information has no TransferSyntaxUID (0002,0010)");
    } else {
      out->unsupported_ts = ts;  // the header may still be read (explicit VR LE), the pixels not
    }
    out->big_endian = big_;
    while (at < b_.size()) {
      if (!element(&at, b_.size(), 0, out, false)) break;
    }
    return true;
  }


 private:
  uint16_t u16(size_t at) const {
    return big_ ? uint16_t(b_[at] << 8 | b_[at + 1]) : uint16_t(b_[at] | b_[at + 1] << 8);
  }
  uint32_t u32(size_t at) const {
    return big_ ? uint32_t(b_[at]) << 24 | uint32_t(b_[at + 1]) << 16 | uint32_t(b_[at + 2]) << 8 | b_[at + 3]
                : uint32_t(b_[at]) | uint32_t(b_[at + 1]) << 8 | uint32_t(b_[at + 2]) << 16 | uint32_t(b_[at + 3]) << 24;
  }
  uint32_t tag_at(size_t at) const { return uint32_t(u16(at)) << 16 | u16(at + 2); }
  [[noreturn]] void bad(size_t at, const std::string& what) const {
    fail(file_, "byte " + std::to_string(at) + ": " + what);
  }
  static std::string trimmed(const std::string& v) {
    size_t e = v.size();
    while (e > 0 && (v[e - 1] == ' ' || v[e - 1] == '\0')) --e;
    size_t a = 0;
    while (a < e && v[a] == ' ') ++a;
    return v.substr(a, e - a);
  }

  // PS3.5 A.4: encapsulated pixel data is a Basic Offset Table item, one
  // item per fragment and a Sequence Delimitation Item. RLE Lossless holds
  // each frame in one fragment, which starts with the 64-byte header of
  // PS3.5 G.5 (a segment count and 15 segment offsets, little endian).
  void fragments(size_t at, size_t end) {
    bool table = true;  // the first item is the Basic Offset Table
    for (;;) {
      if (at + 8 > end) bad(at, "PixelData (7FE0,0010) ends before its Sequence Delimitation Item (PS3.5 A.4)");
      const uint32_t t = tag_at(at), len = u32(at + 4);
      if (t == kSequenceEnd) {
        if (table) bad(at, "PixelData (7FE0,0010) has no Basic Offset Table item (PS3.5 A.4)");
        return;
      }
      if (t != kItem)
        bad(at, "PixelData (7FE0,0010) holds " + hex_tag(t) + " where an item (FFFE,E000) belongs (PS3.5 A.4)");
      if (len == kUndefined || len > end - at - 8)
        bad(at, "a PixelData (7FE0,0010) item of " + std::to_string(len) + " bytes runs past the end of the file");
      if (!table) {
        if (out_->fragments.size() >= kMaxFragments)
          bad(at, "PixelData (7FE0,0010) holds more than " + std::to_string(kMaxFragments) + " fragments");
        Fragment fr;
        fr.offset = at + 8;
        fr.length = len;
        if (out_->codec == PixelCodec::Rle && len >= 64) {
          fr.segments = u32(at + 8);
          for (int k = 0; k < 15; ++k) fr.segment_offset[k] = u32(at + 12 + 4 * size_t(k));
        }
        out_->fragments.push_back(fr);
      }
      table = false;
      at += 8 + size_t(len);
    }
  }

  // One data element at *at, which must end by `end`; false at the pixel
  // data of the top-level data set (the end of what is read). The known
  // attributes go to `node` (nullptr: skipped), kept sequences to its items.
  bool element(size_t* at, size_t end, int depth, Node* node, bool meta) {
    const size_t start = *at;
    if (start + 8 > end) bad(start, "a data element header runs past the end of what holds it");
    const uint32_t t = tag_at(start);
    uint32_t len;
    std::string vr;
    size_t value;
    if (t == kItem || t == kItemEnd || t == kSequenceEnd) bad(start, "item tag " + hex_tag(t) + " outside a sequence");
    if (explicit_ || meta) {
      vr.assign(reinterpret_cast<const char*>(b_.data() + start + 4), 2);
      const bool long_form = vr == "OB" || vr == "OD" || vr == "OF" || vr == "OL" || vr == "OV" || vr == "OW" ||
                             vr == "SQ" || vr == "UC" || vr == "UN" || vr == "UR" || vr == "UT" || vr == "SV" ||
                             vr == "UV";
      if (!std::isupper(static_cast<unsigned char>(vr[0])) || !std::isupper(static_cast<unsigned char>(vr[1])))
        bad(start, "element " + hex_tag(t) + " has no value representation (explicit VR expected)");
      if (long_form) {
        if (start + 12 > end) bad(start, "a data element header runs past the end of what holds it");
        len = u32(start + 8);
        value = start + 12;
      } else {
        len = u16(start + 6);
        value = start + 8;
      }
    } else {
      len = u32(start + 4);
      value = start + 8;
      const char* k = known_vr(t);
      vr = k ? k : (len == kUndefined || kept_sequence(t) ? "SQ" : "UN");
    }
    if (depth == 0 && t == kPixelData) {
      out_->has_pixels = true;
      out_->encapsulated = len == kUndefined;
      out_->pixel_offset = value;
      out_->pixel_length = len == kUndefined ? end - value : len;
      if (len != kUndefined && len > end - value)
        bad(start, "PixelData (7FE0,0010) is " + std::to_string(len) + " bytes, more than the " +
                       std::to_string(end - value) + " left in the file");
      if (out_->codec != PixelCodec::Native && len == kUndefined) fragments(value, end);
      return false;
    }
    Node* keep = node && kept_sequence(t) && vr == "SQ" ? node : nullptr;
    std::vector<Node>* items = keep ? &keep->seqs[t] : nullptr;
    if (len == kUndefined) {
      if (vr != "SQ" && vr != "UN") bad(start, "element " + hex_tag(t) + " (" + vr + ") has an undefined length");
      *at = sequence(value, end, true, depth + 1, items);
      return true;
    }
    if (len > end - value)
      bad(start, "element " + hex_tag(t) + " is " + std::to_string(len) + " bytes, more than the " +
                     std::to_string(end - value) + " left in what holds it");
    if (vr == "SQ" || items) {
      if (sequence(value, value + len, false, depth + 1, items) != value + len)
        bad(start, "sequence " + hex_tag(t) + " does not end where its length says");
    } else if (node && known_vr(t)) {
      if (std::strcmp(known_vr(t), "US") == 0) {
        if (len < 2) bad(start, "element " + hex_tag(t) + " (US) is " + std::to_string(len) + " bytes, not 2");
        node->us[t] = u16(value);
      } else {
        node->text[t] = trimmed(std::string(reinterpret_cast<const char*>(b_.data() + value), len));
      }
    }
    *at = value + len;
    return true;
  }

  // The items of a sequence from `at`: up to `end` (defined length) or to
  // (FFFE,E0DD) (undefined); each item's elements up to its length or to
  // (FFFE,E00D). Parsed into *items when it is kept, else skipped. Returns
  // the position after the sequence.
  size_t sequence(size_t at, size_t end, bool undefined, int depth, std::vector<Node>* items) {
    if (depth > 32) bad(at, "sequences nested more than 32 deep");
    for (;;) {
      if (!undefined && at == end) return at;
      if (at + 8 > end) bad(at, undefined ? "a sequence of undefined length has no end (FFFE,E0DD)"
                                          : "a sequence item header runs past the end of its sequence");
      const uint32_t t = tag_at(at), len = u32(at + 4);
      if (undefined && t == kSequenceEnd) return at + 8;
      if (t != kItem) bad(at, "expected an item tag (FFFE,E000) in a sequence, found " + hex_tag(t));
      Node* item = nullptr;
      if (items) {
        items->emplace_back();
        item = &items->back();
      }
      size_t p = at + 8;
      if (len == kUndefined) {
        for (;;) {
          if (p + 8 > end) bad(p, "an item of undefined length has no end (FFFE,E00D)");
          if (tag_at(p) == kItemEnd) {
            p += 8;
            break;
          }
          if (!element(&p, end, depth, item, false)) bad(p, "PixelData inside a sequence item");
        }
      } else {
        if (len > end - p) bad(at, "a sequence item is longer than what holds it");
        const size_t item_end = p + len;
        while (p < item_end)
          if (!element(&p, item_end, depth, item, false)) bad(p, "PixelData inside a sequence item");
      }
      at = p;
    }
  }

  const std::string& file_;
  const std::vector<uint8_t>& b_;
  DicomFile* out_ = nullptr;
  bool explicit_ = true, big_ = false;
};

// Reads and parses `file`; false when it is not a PS3.10 file (no "DICM").
// The whole file is read: one slice is small next to the volume.
bool load(const std::string& file, DicomFile* out) {
  struct stat st;
  if (::stat(file.c_str(), &st) == 0 && uint64_t(st.st_size) > (uint64_t(1) << 31))
    fail(file, "is over 2 GiB, larger than any slice of a volume");
  out->bytes = detail::read_whole_file(file);
  return Parser(file, out->bytes).parse(out);
}

bool is_directory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_regular(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Regular files under a directory, recursively (symbolic links to
// directories are not followed), at most kMaxFiles.
constexpr size_t kMaxFiles = 200000;
void list_files(const std::string& dir, int depth, std::vector<std::string>* out) {
  if (depth > 32) return;
  DIR* d = ::opendir(dir.c_str());
  if (!d) throw Error(ErrorCode::Io, dir + ": cannot list: " + std::strerror(errno));
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n != "." && n != "..") names.push_back(n);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) {
    const std::string p = dir + (dir.back() == '/' ? "" : "/") + n;
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0) continue;
    if (S_ISDIR(st.st_mode)) {
      list_files(p, depth + 1, out);
    } else if (S_ISREG(st.st_mode) || (S_ISLNK(st.st_mode) && is_regular(p))) {
      if (out->size() >= kMaxFiles) fail(dir, "holds more than " + std::to_string(kMaxFiles) + " files");
      out->push_back(p);
    }
  }
}

std::string trim(const std::string& v) {
  const size_t a = v.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return {};
  const size_t b = v.find_last_not_of(" \t\r\n");
  return v.substr(a, b - a + 1);
}

// A DS or IS value with `count` numbers separated by backslashes.
std::vector<double> numbers(const std::string& file, const std::string& value, const char* name, size_t count) {
  const std::string text = trim(value);
  std::vector<double> out;
  size_t at = 0;
  while (at <= text.size()) {
    const size_t end = std::min(text.find('\\', at), text.size());
    std::string item = trim(text.substr(at, end - at));
    if (!item.empty() && item[0] == '+') item.erase(0, 1);  // DS and IS may carry a sign
    double v = 0;
    // std::from_chars: the C locale's decimal point whatever the program's locale.
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(v))
      fail(file, std::string(name) + " is \"" + text + "\", not " + std::to_string(count) + " number" +
                     (count == 1 ? "" : "s") + " separated by backslashes");
    out.push_back(v);
    at = end + 1;
  }
  if (out.size() != count)
    fail(file, std::string(name) + " has " + std::to_string(out.size()) + " values, needs " + std::to_string(count));
  return out;
}

// One image file's attributes.
struct SliceInfo {
  std::string file;
  std::array<double, 3> position{}, row{}, col{};
  double row_spacing = 0, col_spacing = 0;  // PixelSpacing: between rows, between columns
  uint32_t rows = 0, columns = 0;
  int bits_allocated = 0, bits_stored = 0, representation = 0;
  double slope = 1, intercept = 0;
  double along = 0;  // position along the normal
  uint32_t frame = 0;  // in a multi-frame file
  std::string label;   // the file, and the frame of a multi-frame file, for messages
};

std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
std::string vec_text(const std::array<double, 3>& v) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}
std::string num_text(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

// Every file under `path` (recursively for a directory; for a file, the
// files of its own directory, and *only = the file).
std::vector<std::string> files_under(const std::string& path, std::string* only) {
  std::vector<std::string> files;
  if (is_directory(path)) {
    list_files(path, 0, &files);
    return files;
  }
  if (!is_regular(path)) throw Error(ErrorCode::Io, path + ": cannot open: no such file or directory");
  *only = path;
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string(".") : path.substr(0, slash + 1);
  DIR* d = ::opendir(dir.c_str());
  if (!d) throw Error(ErrorCode::Io, dir + ": cannot list: " + std::strerror(errno));
  while (const dirent* e = ::readdir(d)) {
    const std::string p = (slash == std::string::npos ? std::string() : dir) + e->d_name;
    if (is_regular(p) && files.size() < kMaxFiles) files.push_back(p);
  }
  ::closedir(d);
  std::sort(files.begin(), files.end());
  return files;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// What a scan found besides the series: the parsed headers of the image
// files, and the files it passed over (for read_dicom_series' messages).
struct ScanNotes {
  std::map<std::string, DicomFile> headers;  // by file; bytes released
  size_t unreadable = 0;
  std::string first_problem;
  std::map<std::string, std::string> broken;  // by SeriesInstanceUID: the first broken file's message
  std::string suffix() const {
    return unreadable == 0 ? std::string()
                           : " (" + std::to_string(unreadable) + " DICOM file" + (unreadable == 1 ? " was" : "s were") +
                                 " passed over as unreadable; the first: " + first_problem + ")";
  }
};

// The image files among `files`, their headers in notes->headers. A file that
// is not PS3.10, or has no Rows or no PixelData, is not an image and is passed
// over. PS3.10 files that break the format are passed over too when they are
// among others (a DICOMDIR, a report), and counted in notes->unreadable with
// the first one's message; a file given alone (`only`) is read or refused. A
// broken file whose SeriesInstanceUID was read before the break (a slice cut
// short in its pixel data) is recorded by series in notes->broken: reading
// that series is then an error, not a volume without the slice.
std::vector<std::string> scan_files(const std::vector<std::string>& files, const std::string& only, ScanNotes* notes) {
  std::vector<std::string> out;
  for (const std::string& f : files) {
    DicomFile d;
    try {
      if (!load(f, &d)) continue;
    } catch (const Error& e) {
      if (!only.empty() && same_file(f, only)) throw;
      if (d.text.count(kSeriesUid)) {
        notes->broken.emplace(d.text[kSeriesUid], e.what());
      } else if (notes->unreadable++ == 0) {
        notes->first_problem = e.what();
      }
      continue;
    }
    if (!d.us.count(kRows) || !d.has_pixels) continue;
    std::vector<uint8_t>().swap(d.bytes);
    notes->headers[f] = std::move(d);
    out.push_back(f);
  }
  return out;
}

std::vector<DicomSeries> find_series(const std::string& path, ScanNotes* notes);

}  // namespace

bool is_dicom_input(const std::string& path) {
  if (is_directory(path)) return true;
  const std::string ext = detail::lower_extension(path);
  if (ext == ".dcm" || ext == ".dicom" || ext == ".ima") return true;
  std::ifstream in(path, std::ios::binary);
  char head[132];
  return in.read(head, sizeof head) && std::memcmp(head + 128, "DICM", 4) == 0;
}

std::vector<DicomSeries> find_dicom_series(const std::string& path) {
  ScanNotes notes;
  return find_series(path, &notes);
}

namespace {
std::vector<DicomSeries> find_series(const std::string& path, ScanNotes* notes) {
  std::string only;
  const std::vector<std::string> files = files_under(path, &only);
  std::map<std::string, DicomSeries> by_uid;
  std::string only_uid;
  bool found_only = false;
  for (const std::string& f : scan_files(files, only, notes)) {
    DicomFile& d = notes->headers.at(f);
    const std::string& uid = d.text[kSeriesUid];
    DicomSeries& s = by_uid[uid];
    if (s.files.empty()) {
      s.uid = uid;
      s.description = d.text[kSeriesDescription];
      s.modality = d.text[kModality];
    }
    s.files.push_back(f);
    if (!only.empty() && !found_only && same_file(f, only)) found_only = true, only_uid = uid;
  }
  std::vector<DicomSeries> out;
  if (!only.empty()) {
    if (!found_only) fail(only, "not a DICOM image file (no \"DICM\" at byte 128, no Rows (0028,0010) or no PixelData)");
    out.push_back(by_uid[only_uid]);
    return out;
  }
  for (auto& kv : by_uid) out.push_back(std::move(kv.second));
  return out;
}

Volume read_series(const std::string& path, const DicomReadOptions& options, ScanNotes* notes);
}  // namespace

Volume read_dicom_series(const std::string& path, const DicomReadOptions& options) {
  ScanNotes notes;
  try {
    return read_series(path, options, &notes);
  } catch (const Error& e) {
    if (notes.unreadable == 0) throw;
    throw Error(e.code(), e.what() + notes.suffix(), e.offset());
  }
}

namespace {
// PS3.5 A.4.2 and G.5 for the RLE frames of file f: one fragment per frame,
// each with one segment per byte of a sample (BitsAllocated / 8, most
// significant first), segment offsets increasing inside the fragment, and
// enough bytes for Rows x Columns of each segment: a PackBits run codes at
// most 128 bytes in 2, so a short fragment cannot stand for a large frame
// (memory follows the input, as for uncompressed data).
void check_rle_frames(const std::string& f, const DicomFile& d, uint32_t rows, uint32_t columns, int bytes,
                      uint32_t frames) {
  if (!d.encapsulated)
    fail(f, "the transfer syntax is RLE Lossless, but PixelData (7FE0,0010) is not encapsulated (PS3.5 A.4)");
  if (d.fragments.size() != frames)
    fail(f, "PixelData (7FE0,0010) holds " + std::to_string(d.fragments.size()) +
                " fragments after its Basic Offset Table; RLE Lossless puts each of the " + std::to_string(frames) +
                (frames == 1 ? " frame" : " frames") + " in one fragment (PS3.5 A.4.2)");
  const uint64_t pixels = uint64_t(rows) * columns, least = 2 * ((pixels + 127) / 128);
  for (size_t k = 0; k < frames; ++k) {
    const Fragment& fr = d.fragments[k];
    const std::string where = "the RLE fragment of frame " + std::to_string(k + 1) + " (byte " +
                              std::to_string(fr.offset) + ")";
    if (fr.length < 64) fail(f, where + " is " + std::to_string(fr.length) + " bytes, shorter than its 64-byte header (PS3.5 G.5)");
    if (fr.segments != uint32_t(bytes))
      fail(f, where + " has " + std::to_string(fr.segments) + " segments; BitsAllocated " + std::to_string(8 * bytes) +
                  " with one sample per pixel needs " + std::to_string(bytes) + " (PS3.5 G.2)");
    for (uint32_t s = 0; s < fr.segments; ++s) {
      const uint64_t a = fr.segment_offset[s], b = s + 1 < fr.segments ? fr.segment_offset[s + 1] : fr.length;
      if (s == 0 && a != 64)
        fail(f, where + ": segment 1 starts at offset " + std::to_string(a) + ", not 64, right after the header (PS3.5 G.5)");
      if (b < a || b > fr.length)
        fail(f, where + ": segment " + std::to_string(s + 1) + " runs from offset " + std::to_string(a) + " to " +
                    std::to_string(b) + ", outside the fragment's " + std::to_string(fr.length) + " bytes (PS3.5 G.5)");
      if (b - a < least)
        fail(f, where + ": segment " + std::to_string(s + 1) + " is " + std::to_string(b - a) + " bytes, fewer than the " +
                    std::to_string(least) + " that Rows x Columns = " + std::to_string(pixels) +
                    " bytes need at 128 bytes per 2-byte run (PS3.5 G.3.1)");
    }
  }
}

// PS3.5 G.3.2: the segments of one checked RLE frame into `out`, `pixels`
// samples of `bytes` bytes in the host's (little-endian) order; segment s
// holds byte `bytes - 1 - s` of every sample. A control byte n codes n + 1
// literal bytes (0..127), one byte repeated 1 - n times (-127..-1), or
// nothing (-128). A segment must fill its Rows x Columns bytes; what it codes
// beyond them (an odd-length padding byte, a run past the end) is dropped,
// as pydicom and GDCM do.
void decode_rle_frame(const std::string& label, const DicomFile& d, const Fragment& fr, size_t pixels, int bytes,
                      uint8_t* out) {
  for (int s = 0; s < bytes; ++s) {
    const size_t a = fr.segment_offset[s], b = s + 1 < bytes ? fr.segment_offset[s + 1] : fr.length;
    const uint8_t* in = d.bytes.data() + fr.offset + a;
    const size_t n = b - a;
    uint8_t* o = out + (bytes - 1 - s);
    size_t i = 0, filled = 0;
    while (filled < pixels) {
      if (i >= n)
        fail(label, "RLE segment " + std::to_string(s + 1) + " (byte " + std::to_string(fr.offset + a) + ", " +
                        std::to_string(n) + " bytes) ends after " + std::to_string(filled) + " of its " +
                        std::to_string(pixels) + " bytes (Rows x Columns, PS3.5 G.3.2)");
      const int c = int(int8_t(in[i++]));
      if (c >= 0) {
        const size_t len = size_t(c) + 1;
        if (len > n - i)
          fail(label, "RLE segment " + std::to_string(s + 1) + " (byte " + std::to_string(fr.offset + a) +
                          "): a literal run of " + std::to_string(len) + " bytes at byte " +
                          std::to_string(fr.offset + a + i - 1) + " runs past the segment's end (PS3.5 G.3.2)");
        const size_t take = std::min(len, pixels - filled);
        for (size_t m = 0; m < take; ++m) o[(filled + m) * size_t(bytes)] = in[i + m];
        i += len;
        filled += take;
      } else if (c != -128) {
        if (i >= n)
          fail(label, "RLE segment " + std::to_string(s + 1) + " (byte " + std::to_string(fr.offset + a) +
                          "): a replicate run at its last byte has no byte to repeat (PS3.5 G.3.2)");
        const uint8_t v = in[i++];
        const size_t take = std::min(size_t(1 - c), pixels - filled);
        for (size_t m = 0; m < take; ++m) o[(filled + m) * size_t(bytes)] = v;
        filled += take;
      }
    }
  }
}

// PS3.5 A.4 for the JPEG frames (lossless JPEG, JPEG-LS, JPEG 2000) of file
// f: a single frame may be split over several fragments, which are then one
// stream; several frames take one fragment each. Memory follows the input: a
// lossless JPEG sample takes at least one bit (a Huffman code), so the
// fragments hold at least Rows x Columns / 8 bytes per frame; JPEG-LS run
// mode and JPEG 2000 code a flat image in far fewer, so there the bound is
// one byte per kMaxCodecRatio bytes of samples (a blank 512 x 512 slice of
// 16 bits needs 8 bytes; their markers alone take more).
constexpr uint64_t kMaxCodecRatio = 65536;

void check_jpeg_frames(const std::string& f, const DicomFile& d, uint32_t rows, uint32_t columns, int bytes,
                       uint32_t frames) {
  const std::string codec = codec_name(d.codec);
  if (!d.encapsulated)
    fail(f, "the transfer syntax is " + codec + ", but PixelData (7FE0,0010) is not encapsulated (PS3.5 A.4)");
  if (bytes > 2)
    fail(f, "BitsAllocated is " + std::to_string(8 * bytes) + "; " + codec + " frames are read with at most 16 bits per sample");
  if (d.fragments.empty()) fail(f, "PixelData (7FE0,0010) holds no fragment after its Basic Offset Table (PS3.5 A.4)");
  if (frames > 1 && d.fragments.size() != frames)
    fail(f, "PixelData (7FE0,0010) holds " + std::to_string(d.fragments.size()) + " fragments for " +
                std::to_string(frames) + " frames; frames split over fragments are not read (PS3.5 A.4.1)");
  uint64_t have = 0;
  for (const Fragment& fr : d.fragments) have += fr.length;
  const uint64_t samples = uint64_t(rows) * columns * frames;
  if (d.codec == PixelCodec::JpegLossless) {
    if (have * 8 < samples)
      fail(f, "PixelData (7FE0,0010) holds " + std::to_string(have) + " bytes of JPEG, fewer than the " +
                  std::to_string((samples + 7) / 8) + " that " + std::to_string(samples) +
                  " samples of at least one bit need (T.81 H.2)");
  } else if (have * kMaxCodecRatio < samples * uint64_t(bytes)) {
    fail(f, "PixelData (7FE0,0010) holds " + std::to_string(have) + " bytes of " + codec + " for " +
                std::to_string(samples * uint64_t(bytes)) + " bytes of samples; more than " +
                std::to_string(kMaxCodecRatio) + " bytes of samples per compressed byte are not read");
  }
}

// One JPEG frame into `out`, by the codec of the file; what the stream says
// about its samples.
FrameCodecInfo decode_jpeg_frame(const std::string& label, const DicomFile& d, uint32_t frame, uint32_t frames, uint32_t rows,
                       uint32_t columns, int bytes, uint8_t* out) {
  const auto run = [&](const uint8_t* data, size_t size, const std::string& where, size_t base) {
    switch (d.codec) {
      case PixelCodec::JpegLs: return decode_jpegls(data, size, rows, columns, bytes, out, where, base);
      case PixelCodec::Jpeg2000: return decode_jpeg2000(data, size, rows, columns, bytes, out, where, base);
      default: {
        const JpegLosslessInfo j = decode_jpeg_lossless(data, size, rows, columns, bytes, out, where, base);
        FrameCodecInfo info;
        info.precision = j.precision;
        info.point_transform = j.point_transform;
        return info;
      }
    }
  };
  if (frames > 1 || d.fragments.size() == 1) {
    const Fragment& fr = d.fragments[frame];
    return run(d.bytes.data() + fr.offset, fr.length, label, fr.offset);
  }
  std::vector<uint8_t> joined;  // a frame over several fragments: one stream
  for (const Fragment& fr : d.fragments) joined.insert(joined.end(), d.bytes.begin() + std::ptrdiff_t(fr.offset),
                                                      d.bytes.begin() + std::ptrdiff_t(fr.offset + fr.length));
  return run(joined.data(), joined.size(), label + " (its fragments joined, offsets from the first)",
             d.fragments[0].offset);
}

// How a frame's codec lost information, or "" when it did not.
std::string lossy_frame(PixelCodec codec, const FrameCodecInfo& i) {
  if (codec == PixelCodec::JpegLs && i.near > 0) return "JPEG-LS near-lossless (NEAR " + std::to_string(i.near) + ")";
  if (codec == PixelCodec::Jpeg2000 && !i.reversible) return "JPEG 2000 irreversible (9-7 wavelet)";
  if (codec == PixelCodec::JpegLossless && i.point_transform > 0)
    return "lossless JPEG with point transform " + std::to_string(i.point_transform) + " (the low " +
           std::to_string(i.point_transform) + " bits dropped)";
  return "";
}

Volume read_series(const std::string& path, const DicomReadOptions& options, ScanNotes* notes) {
  std::vector<DicomSeries> all = find_series(path, notes);
  if (all.empty()) fail(path, "no DICOM image files found");
  const DicomSeries* series = nullptr;
  if (!options.series_uid.empty()) {
    for (const DicomSeries& s : all)
      if (s.uid == options.series_uid) series = &s;
    if (!series) fail(path, "no series with SeriesInstanceUID " + options.series_uid);
  } else if (all.size() == 1) {
    series = &all[0];
  } else {
    std::string list;
    for (const DicomSeries& s : all)
      list += "\n  " + s.uid + " (" + std::to_string(s.files.size()) + (s.files.size() == 1 ? " file" : " files") +
              (s.modality.empty() ? "" : ", " + s.modality) + (s.description.empty() ? "" : ", " + s.description) + ")";
    fail(path, "holds " + std::to_string(all.size()) + " series; choose one with --series UID:" + list);
  }
  if (notes->broken.count(series->uid)) fail(path, "a file of the series is broken: " + notes->broken[series->uid]);

  // Attributes of every file (their headers from the scan), and of every
  // frame of a multi-frame file.
  const auto text = [](const Node* n, uint32_t t) {
    if (!n) return std::string();
    const auto it = n->text.find(t);
    return it == n->text.end() ? std::string() : it->second;
  };
  std::vector<SliceInfo> slices;
  for (const std::string& f : series->files) {
    const DicomFile& d = notes->headers.at(f);
    const auto us = [&](uint32_t t) { return d.us.count(t) ? int(d.us.at(t)) : -1; };
    const auto need_us = [&](uint32_t t, const char* name) {
      if (us(t) < 0) fail(f, std::string("has no ") + name);
      return uint32_t(us(t));
    };
    SliceInfo c;  // what all frames of the file share
    c.file = f;
    c.rows = need_us(kRows, "Rows (0028,0010)");
    c.columns = need_us(kColumns, "Columns (0028,0011)");
    c.bits_allocated = int(need_us(kBitsAllocated, "BitsAllocated (0028,0100)"));
    c.bits_stored = us(kBitsStored) >= 0 ? us(kBitsStored) : c.bits_allocated;
    c.representation = int(need_us(kPixelRepresentation, "PixelRepresentation (0028,0103)"));
    if (us(kSamplesPerPixel) >= 0 && us(kSamplesPerPixel) != 1)
      fail(f, "SamplesPerPixel (0028,0002) is " + std::to_string(us(kSamplesPerPixel)) +
                  ": colour images are not volumes of one value per voxel");
    const std::string photometric = trim(text(&d, kPhotometric));
    if (!photometric.empty() && photometric != "MONOCHROME1" && photometric != "MONOCHROME2")
      fail(f, "PhotometricInterpretation (0028,0004) is " + photometric + ", not MONOCHROME1 or MONOCHROME2");
    if (c.bits_allocated != 8 && c.bits_allocated != 16 && c.bits_allocated != 32)
      fail(f, "BitsAllocated (0028,0100) is " + std::to_string(c.bits_allocated) + ", not 8, 16 or 32");
    if (c.bits_stored < 1 || c.bits_stored > c.bits_allocated)
      fail(f, "BitsStored (0028,0101) is " + std::to_string(c.bits_stored) + ", not 1.." +
                  std::to_string(c.bits_allocated));
    if (c.representation != 0 && c.representation != 1)
      fail(f, "PixelRepresentation (0028,0103) is " + std::to_string(c.representation) + ", not 0 or 1");
    if (c.rows < limits::kMinDim || c.columns < limits::kMinDim || c.rows > limits::kMaxDim ||
        c.columns > limits::kMaxDim || uint64_t(c.rows) * c.columns > limits::kMaxSliceSize)
      fail(f, "Rows x Columns " + std::to_string(c.rows) + " x " + std::to_string(c.columns) +
                  " is outside 2..32768 each and 2^25 in all (spec §9)");
    if (!d.unsupported_ts.empty())
      fail(f, "TransferSyntaxUID (0002,0010) is " + d.unsupported_ts +
                  ", a compressed or deflated transfer syntax; " + std::string(kReadSyntaxes) + " (decompress the "
                  "series first, e.g. with gdcmconv --raw IN OUT or dcmdjpeg IN OUT)");
    uint32_t frames = 1;
    if (!trim(text(&d, kFrames)).empty()) {
      const double n = numbers(f, text(&d, kFrames), "NumberOfFrames (0028,0008)", 1)[0];
      if (!(n >= 1 && n <= limits::kMaxDim && n == std::floor(n)))
        fail(f, "NumberOfFrames (0028,0008) is " + trim(text(&d, kFrames)) + ", not a whole number in 1..32768");
      frames = uint32_t(n);
    }
    if (frames > 1 && series->files.size() > 1)
      fail(f, "is a multi-frame file (NumberOfFrames " + std::to_string(frames) +
                  ") in a series of several files; read it alone with --series or as its own folder");
    // The pixel data is there before the volume is allocated: memory follows
    // the input, not the Rows, Columns and frames a small file can claim.
    const uint64_t need = uint64_t(c.rows) * c.columns * uint64_t(c.bits_allocated / 8) * frames;
    if (d.codec == PixelCodec::Rle) {
      check_rle_frames(f, d, c.rows, c.columns, c.bits_allocated / 8, frames);
    } else if (d.codec != PixelCodec::Native) {
      check_jpeg_frames(f, d, c.rows, c.columns, c.bits_allocated / 8, frames);
    } else {
      if (d.encapsulated)
        fail(f, "PixelData (7FE0,0010) is encapsulated (compressed) in an uncompressed transfer syntax");
      if (d.pixel_length < need)
        throw Error(ErrorCode::VolumeData, f + ": PixelData (7FE0,0010) has " + std::to_string(d.pixel_length) +
                                               " bytes, fewer than Rows x Columns x BitsAllocated/8" +
                                               (frames > 1 ? " x NumberOfFrames" : "") + " = " + std::to_string(need));
    }
    // PS3.3 C.7.6.16: in a multi-frame file the geometry and the rescale of a
    // frame are in its item of the per-frame functional groups, or in the
    // shared ones.
    const auto per = d.seqs.find(kPerFrameGroups);
    if (frames > 1 && (per == d.seqs.end() || per->second.size() != frames))
      fail(f, "PerFrameFunctionalGroupsSequence (5200,9230) has " +
                  std::to_string(per == d.seqs.end() ? 0 : per->second.size()) + " items, NumberOfFrames says " +
                  std::to_string(frames));
    const auto group = [&](uint32_t frame, uint32_t seq) -> const Node* {
      if (frames == 1) return nullptr;
      const Node& item = per->second[frame];
      const auto it = item.seqs.find(seq);
      if (it != item.seqs.end() && !it->second.empty()) return &it->second[0];
      const auto shared = d.seqs.find(kSharedGroups);
      if (shared != d.seqs.end() && !shared->second.empty()) {
        const auto jt = shared->second[0].seqs.find(seq);
        if (jt != shared->second[0].seqs.end() && !jt->second.empty()) return &jt->second[0];
      }
      return nullptr;
    };
    for (uint32_t fr = 0; fr < frames; ++fr) {
      SliceInfo s = c;
      s.frame = fr;
      s.label = frames > 1 ? f + " (frame " + std::to_string(fr + 1) + ")" : f;
      const Node* pos = frames > 1 ? group(fr, kPlanePosition) : &d;
      const Node* orient = frames > 1 ? group(fr, kPlaneOrientation) : &d;
      const Node* measures = frames > 1 ? group(fr, kPixelMeasures) : &d;
      const Node* rescale = frames > 1 ? group(fr, kValueTransformation) : &d;
      if (!rescale) rescale = &d;
      const char* in_groups = frames > 1 ? " in its functional groups" : "";
      const auto need_text = [&](const Node* n, uint32_t t, const char* name) {
        const std::string v = text(n, t);
        if (trim(v).empty()) fail(s.label, std::string("has no ") + name + in_groups);
        return v;
      };
      const std::vector<double> ipp = numbers(s.label, need_text(pos, kPosition, "ImagePositionPatient (0020,0032)"),
                                              "ImagePositionPatient (0020,0032)", 3);
      const std::vector<double> iop =
          numbers(s.label, need_text(orient, kOrientation, "ImageOrientationPatient (0020,0037)"),
                  "ImageOrientationPatient (0020,0037)", 6);
      const std::vector<double> ps = numbers(s.label, need_text(measures, kPixelSpacing, "PixelSpacing (0028,0030)"),
                                             "PixelSpacing (0028,0030)", 2);
      for (int a = 0; a < 3; ++a) s.position[a] = ipp[a], s.row[a] = iop[a], s.col[a] = iop[3 + a];
      s.row_spacing = ps[0];
      s.col_spacing = ps[1];
      if (!(s.row_spacing > 0) || !(s.col_spacing > 0)) fail(s.label, "PixelSpacing (0028,0030) must be positive");
      if (!trim(text(rescale, kSlope)).empty())
        s.slope = numbers(s.label, text(rescale, kSlope), "RescaleSlope (0028,1053)", 1)[0];
      if (!trim(text(rescale, kIntercept)).empty())
        s.intercept = numbers(s.label, text(rescale, kIntercept), "RescaleIntercept (0028,1052)", 1)[0];
      if (s.slope == 0) fail(s.label, "RescaleSlope (0028,1053) is 0");
      slices.push_back(s);
    }
  }
  if (slices.size() < limits::kMinDim)
    fail(slices[0].label, "the series has one image; a volume needs at least 2 slices");
  if (slices.size() > limits::kMaxDim)
    fail(path, "the series has " + std::to_string(slices.size()) + " slices, more than 32768 (spec §9)");

  // One orientation, pixel grid and pixel format for all.
  const SliceInfo& first = slices[0];
  const double row_len = std::sqrt(dot(first.row, first.row)), col_len = std::sqrt(dot(first.col, first.col));
  if (std::fabs(row_len - 1) > 1e-3 || std::fabs(col_len - 1) > 1e-3 || std::fabs(dot(first.row, first.col)) > 1e-3)
    fail(first.label, "ImageOrientationPatient (0020,0037) is not two orthogonal unit vectors");
  const std::array<double, 3> normal = cross(first.row, first.col);
  for (SliceInfo& s : slices) {
    for (int a = 0; a < 3; ++a)
      if (std::fabs(s.row[a] - first.row[a]) > 1e-4 || std::fabs(s.col[a] - first.col[a]) > 1e-4)
        fail(s.label, "ImageOrientationPatient (0020,0037) differs from that of " + first.label +
                         ": the files are not one stack of parallel slices");
    if (s.rows != first.rows || s.columns != first.columns)
      fail(s.label, "Rows x Columns " + std::to_string(s.rows) + " x " + std::to_string(s.columns) + " differs from " +
                       std::to_string(first.rows) + " x " + std::to_string(first.columns) + " of " + first.label);
    if (std::fabs(s.row_spacing - first.row_spacing) > 1e-4 * first.row_spacing ||
        std::fabs(s.col_spacing - first.col_spacing) > 1e-4 * first.col_spacing)
      fail(s.label, "PixelSpacing (0028,0030) differs from that of " + first.label);
    if (s.bits_allocated != first.bits_allocated || s.bits_stored != first.bits_stored ||
        s.representation != first.representation)
      fail(s.label, "BitsAllocated, BitsStored or PixelRepresentation differs from that of " + first.label);
    s.along = dot(s.position, normal);
  }
  std::stable_sort(slices.begin(), slices.end(), [](const SliceInfo& a, const SliceInfo& b) { return a.along < b.along; });

  // Evenly spaced along the normal, each slice where the step puts it.
  const size_t nz = slices.size();
  const double extent = slices.back().along - slices.front().along;
  const double gap = extent / double(nz - 1);
  std::array<double, 3> step;
  for (int a = 0; a < 3; ++a) step[a] = (slices.back().position[a] - slices.front().position[a]) / double(nz - 1);
  const double step_len = std::sqrt(dot(step, step));
  for (size_t k = 0; k + 1 < nz; ++k) {
    const double d = slices[k + 1].along - slices[k].along;
    if (d <= 1e-3 * std::max(first.row_spacing, first.col_spacing))
      fail(slices[k + 1].label, "lies at the same position as " + slices[k].label + " (" +
                                   vec_text(slices[k].position) +
                                   "): the series holds more than one volume (echoes, phases or repeats)");
    if (std::fabs(d - gap) > 0.01 * gap)
      fail(slices[k + 1].label, "is " + num_text(d) + " mm from the slice before it (" + slices[k].label +
                                   "), but the series' slices are " + num_text(gap) +
                                   " mm apart on average: a volume needs evenly spaced slices (a missing slice?)");
  }
  for (size_t k = 0; k < nz; ++k) {
    std::array<double, 3> off;
    for (int a = 0; a < 3; ++a) off[a] = slices[k].position[a] - (slices.front().position[a] + double(k) * step[a]);
    if (std::sqrt(dot(off, off)) > 0.01 * step_len + 1e-3)
      fail(slices[k].label, "ImagePositionPatient (0020,0032) " + vec_text(slices[k].position) +
                               " is off the line through the first and last slice's positions: the slices are not "
                               "one regular stack");
  }

  Volume v;
  v.dims = {first.columns, first.rows, uint32_t(nz)};
  const bool is_signed = first.representation == 1;
  v.type = first.bits_allocated == 8    ? (is_signed ? VoxelType::I8 : VoxelType::U8)
           : first.bits_allocated == 16 ? (is_signed ? VoxelType::I16 : VoxelType::U16)
                                        : (is_signed ? VoxelType::I32 : VoxelType::U32);
  const size_t bytes = size_t(first.bits_allocated / 8);
  const size_t slice_bytes = size_t(first.columns) * first.rows * bytes;
  v.data.resize(slice_bytes * nz);
  bool one_rescale = true;
  for (const SliceInfo& s : slices)
    one_rescale = one_rescale && s.slope == first.slope && s.intercept == first.intercept;

  const bool one_file = series->files.size() == 1;  // a multi-frame file: read once
  // The first sign of lossy compression (Volume::lossy): a frame's codec, else the attribute.
  std::string lossy, lossy_attr;
  DicomFile multi;
  for (size_t k = 0; k < nz; ++k) {
    const SliceInfo& s = slices[k];
    DicomFile one;
    if (!one_file || k == 0) load(s.file, one_file ? &multi : &one);
    const DicomFile& d = one_file ? multi : one;
    const uint64_t at = uint64_t(s.frame) * slice_bytes;
    uint8_t* out = v.data.data() + k * slice_bytes;
    // PS3.3 C.7.6.1.1.5: a file whose values went through lossy compression
    // says so, even when it is stored uncompressed now.
    if (lossy_attr.empty() && trim(text(&d, kLossy)) == "01") {
      const std::string method = trim(text(&d, kLossyMethod));
      lossy_attr = "LossyImageCompression (0028,2110) is 01" + (method.empty() ? std::string() : ", method " + method);
    }
    if (d.codec != PixelCodec::Native) {
      // As at the scan: the file is read again here.
      const uint32_t frames = one_file ? uint32_t(nz) : 1u;
      if (d.codec == PixelCodec::Rle) {
        if (!one_file || k == 0) check_rle_frames(s.file, d, first.rows, first.columns, int(bytes), frames);
        decode_rle_frame(s.label, d, d.fragments[s.frame], size_t(first.columns) * first.rows, int(bytes), out);
      } else {
        if (!one_file || k == 0) check_jpeg_frames(s.file, d, first.rows, first.columns, int(bytes), frames);
        const FrameCodecInfo info = decode_jpeg_frame(s.label, d, s.frame, frames, first.rows, first.columns, int(bytes), out);
        if (lossy.empty()) lossy = lossy_frame(d.codec, info);
      }
    } else {
      if (d.encapsulated || d.pixel_length < at + slice_bytes)
        throw Error(ErrorCode::VolumeData, s.label + ": PixelData (7FE0,0010) changed while it was read");
      std::memcpy(out, d.bytes.data() + d.pixel_offset + at, slice_bytes);
      if (d.big_endian && bytes > 1)
        for (size_t i = 0; i < slice_bytes; i += bytes) std::reverse(out + i, out + i + bytes);
    }
    // Only BitsStored bits are the value: the others are masked off, or are
    // copies of the sign bit for signed values (§C.7.6.3.1.1 of PS3.3).
    if (s.bits_stored < s.bits_allocated) {
      const int b = s.bits_stored;
      const size_t n = slice_bytes / bytes;
      for (size_t i = 0; i < n; ++i) {
        uint32_t u = 0;
        std::memcpy(&u, out + i * bytes, bytes);
        const uint32_t mask = (uint32_t(1) << b) - 1;  // b < BitsAllocated <= 32
        u &= mask;
        if (is_signed && ((u >> (b - 1)) & 1)) u |= ~mask;
        std::memcpy(out + i * bytes, &u, bytes);  // the low bytes: the host is little-endian, as Volume::data
      }
    }
  }

  // Index (column i, row j, slice k) -> LPS: P + i*dc*row + j*dr*col + k*step;
  // RAS negates x and y.
  const double sign[3] = {-1, -1, 1};
  for (int r = 0; r < 3; ++r) {
    v.affine.m[r][0] = sign[r] * first.row[r] * first.col_spacing;
    v.affine.m[r][1] = sign[r] * first.col[r] * first.row_spacing;
    v.affine.m[r][2] = sign[r] * step[r];
    v.affine.m[r][3] = sign[r] * slices.front().position[r];
  }
  if (one_rescale) {
    v.scale_slope = first.slope;
    v.scale_inter = first.intercept;
  } else {
    // Physical values: the stored ones are not comparable between slices.
    std::vector<uint8_t> phys(v.voxel_count() * sizeof(float));
    const size_t per = size_t(first.columns) * first.rows;
    for (size_t k = 0; k < nz; ++k)
      for (size_t i = 0; i < per; ++i) {
        const float f = float(v.value(k * per + i) * slices[k].slope + slices[k].intercept);
        std::memcpy(phys.data() + (k * per + i) * sizeof(float), &f, sizeof f);
      }
    v.data = std::move(phys);
    v.type = VoxelType::F32;
  }
  v.format = "dicom";
  v.units = "mm";
  v.modality = series->modality;
  v.description = series->description;
  v.lossy = lossy.empty() ? lossy_attr : lossy;
  std::string name = path;
  while (name.size() > 1 && name.back() == '/') name.pop_back();
  const size_t slash = name.find_last_of('/');
  v.source = slash == std::string::npos ? name : name.substr(slash + 1);
  return v;
}
}  // namespace

}  // namespace isc::convert
