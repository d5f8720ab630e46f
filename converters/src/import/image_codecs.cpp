// JPEG 2000 through OpenJPEG, JPEG-LS through CharLS (image_codecs.h).
//
// Both libraries are given the frame from memory and asked for its header
// first; the header must describe exactly the frame the DICOM attributes
// announce (one component, Rows x Columns, at most BitsAllocated bits) before
// a sample is decoded, so the libraries allocate what the caller allocated.
// OpenJPEG runs in strict mode: a truncated codestream is an error, not a
// frame decoded in part.
#include "image_codecs.h"

#include <charls/charls.h>
#include <openjpeg.h>

#include <cstring>
#include <memory>
#include <vector>

#include "isc/error.h"

namespace isc::convert {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw Error(ErrorCode::VolumeData, where + ": " + what);
}

// Samples of `precision` bits, one per int32, into `bytes`-byte little-endian
// samples (two's complement: the low bytes of the value).
void store(const int32_t* in, size_t n, int bytes, uint8_t* out) {
  if (bytes == 1) {
    for (size_t i = 0; i < n; ++i) out[i] = uint8_t(uint32_t(in[i]));
  } else {
    for (size_t i = 0; i < n; ++i) {
      const uint32_t v = uint32_t(in[i]);
      out[2 * i] = uint8_t(v);
      out[2 * i + 1] = uint8_t(v >> 8);
    }
  }
}

// ---- JPEG 2000 -------------------------------------------------------------

// The frame as an OpenJPEG input stream.
struct MemoryStream {
  const uint8_t* data;
  size_t size, at;
};

OPJ_SIZE_T read_fn(void* buffer, OPJ_SIZE_T n, void* user) {
  auto* s = static_cast<MemoryStream*>(user);
  if (s->at >= s->size) return OPJ_SIZE_T(-1);  // end of stream
  const size_t take = std::min<size_t>(n, s->size - s->at);
  std::memcpy(buffer, s->data + s->at, take);
  s->at += take;
  return take;
}
OPJ_OFF_T skip_fn(OPJ_OFF_T n, void* user) {
  auto* s = static_cast<MemoryStream*>(user);
  if (n < 0) {
    const size_t back = std::min<size_t>(size_t(-n), s->at);
    s->at -= back;
    return -OPJ_OFF_T(back);
  }
  const size_t ahead = std::min<size_t>(size_t(n), s->size - s->at);
  s->at += ahead;
  return OPJ_OFF_T(ahead);
}
OPJ_BOOL seek_fn(OPJ_OFF_T pos, void* user) {
  auto* s = static_cast<MemoryStream*>(user);
  if (pos < 0 || uint64_t(pos) > s->size) return OPJ_FALSE;
  s->at = size_t(pos);
  return OPJ_TRUE;
}

// OpenJPEG's error messages, kept for ours (its warnings and notes are dropped).
void keep_message(const char* msg, void* user) {
  std::string& s = *static_cast<std::string*>(user);
  std::string m = msg ? msg : "";
  while (!m.empty() && (m.back() == '\n' || m.back() == '\r')) m.pop_back();
  if (s.empty()) s = m;
}
void drop_message(const char*, void*) {}

struct CodecDeleter {
  void operator()(opj_codec_t* c) const { opj_destroy_codec(c); }
};
struct StreamDeleter {
  void operator()(opj_stream_t* s) const { opj_stream_destroy(s); }
};
struct ImageDeleter {
  void operator()(opj_image_t* i) const { opj_image_destroy(i); }
};

}  // namespace

FrameCodecInfo decode_jpeg2000(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                               uint8_t* out, const std::string& where, size_t base) {
  const std::string what = where + " (JPEG 2000, byte " + std::to_string(base) + ")";
  // A codestream starts with SOC and SIZ (ISO/IEC 15444-1 A.4.1); a JP2 file
  // (Annex I) with its signature box. DICOM asks for the codestream (PS3.5
  // A.4.4), but JP2 files are met too.
  static const uint8_t kJp2[12] = {0, 0, 0, 0x0C, 'j', 'P', ' ', ' ', 0x0D, 0x0A, 0x87, 0x0A};
  OPJ_CODEC_FORMAT format;
  if (size >= 4 && data[0] == 0xFF && data[1] == 0x4F && data[2] == 0xFF && data[3] == 0x51)
    format = OPJ_CODEC_J2K;
  else if (size >= 12 && std::memcmp(data, kJp2, 12) == 0)
    format = OPJ_CODEC_JP2;
  else
    fail(what, "starts with neither SOC and SIZ (FF 4F FF 51, ISO/IEC 15444-1 A.4.1) nor a JP2 signature box");

  std::unique_ptr<opj_codec_t, CodecDeleter> codec(opj_create_decompress(format));
  if (!codec) fail(what, "OpenJPEG could not create a decoder");
  std::string message;
  opj_set_error_handler(codec.get(), keep_message, &message);
  opj_set_warning_handler(codec.get(), drop_message, nullptr);
  opj_set_info_handler(codec.get(), drop_message, nullptr);
  opj_dparameters_t params;
  opj_set_default_decoder_parameters(&params);
  if (!opj_setup_decoder(codec.get(), &params) || !opj_decoder_set_strict_mode(codec.get(), OPJ_TRUE))
    fail(what, "OpenJPEG could not set up its decoder: " + message);
  const auto library = [&](const std::string& step) {
    fail(what, step + (message.empty() ? std::string() : ": " + message) + " (OpenJPEG)");
  };

  MemoryStream src{data, size, 0};
  std::unique_ptr<opj_stream_t, StreamDeleter> stream(opj_stream_create(64 * 1024, OPJ_TRUE));
  if (!stream) fail(what, "OpenJPEG could not create a stream");
  opj_stream_set_user_data(stream.get(), &src, nullptr);
  opj_stream_set_user_data_length(stream.get(), size);
  opj_stream_set_read_function(stream.get(), read_fn);
  opj_stream_set_skip_function(stream.get(), skip_fn);
  opj_stream_set_seek_function(stream.get(), seek_fn);

  opj_image_t* raw = nullptr;
  if (!opj_read_header(stream.get(), codec.get(), &raw)) {
    if (raw) opj_image_destroy(raw);
    library("its main header cannot be read");
  }
  std::unique_ptr<opj_image_t, ImageDeleter> image(raw);
  if (image->numcomps != 1)
    fail(what, "has " + std::to_string(image->numcomps) +
                   " components; a frame of SamplesPerPixel 1 has one (ISO/IEC 15444-1 A.5.1, Csiz)");
  const opj_image_comp_t& c = image->comps[0];
  const uint64_t w = uint64_t(image->x1) - image->x0, h = uint64_t(image->y1) - image->y0;
  if (image->x1 < image->x0 || image->y1 < image->y0 || w != columns || h != rows || c.dx != 1 || c.dy != 1)
    fail(what, "is an image of " + std::to_string(w) + " x " + std::to_string(h) + " samples (subsampling " +
                   std::to_string(c.dx) + " x " + std::to_string(c.dy) + "), not Columns x Rows = " +
                   std::to_string(columns) + " x " + std::to_string(rows) + " (ISO/IEC 15444-1 A.5.1, SIZ)");
  if (c.prec < 1 || c.prec > uint32_t(8 * bytes))
    fail(what, "has " + std::to_string(c.prec) + "-bit samples, more than BitsAllocated " + std::to_string(8 * bytes) +
                   " holds (ISO/IEC 15444-1 A.5.1, Ssiz)");
  FrameCodecInfo info;
  info.precision = int(c.prec);
  info.is_signed = c.sgnd != 0;
  if (!opj_decode(codec.get(), stream.get(), image.get()) || !opj_end_decompress(codec.get(), stream.get()))
    library("its data cannot be decoded");
  if (opj_codestream_info_v2_t* cs = opj_get_cstr_info(codec.get())) {
    if (cs->m_default_tile_info.tccp_info) info.reversible = cs->m_default_tile_info.tccp_info[0].qmfbid == 1;
    opj_destroy_cstr_info(&cs);
  }
  // A JP2 file's palette (its pclr box) turns the component into several when it is applied.
  if (image->numcomps != 1)
    fail(what, "decodes to " + std::to_string(image->numcomps) + " components; a frame of SamplesPerPixel 1 has one");
  const opj_image_comp_t& d = image->comps[0];
  if (!d.data || d.w != columns || d.h != rows)
    fail(what, "decodes to " + std::to_string(d.w) + " x " + std::to_string(d.h) + " samples, not Columns x Rows = " +
                   std::to_string(columns) + " x " + std::to_string(rows) + " (OpenJPEG)");
  store(d.data, size_t(rows) * columns, bytes, out);
  return info;
}

// ---- JPEG-LS ---------------------------------------------------------------

FrameCodecInfo decode_jpegls(const uint8_t* data, size_t size, uint32_t rows, uint32_t columns, int bytes,
                             uint8_t* out, const std::string& where, size_t base) {
  const std::string what = where + " (JPEG-LS, byte " + std::to_string(base) + ")";
  struct DecoderDeleter {
    void operator()(charls_jpegls_decoder* d) const { charls_jpegls_decoder_destroy(d); }
  };
  std::unique_ptr<charls_jpegls_decoder, DecoderDeleter> dec(charls_jpegls_decoder_create());
  if (!dec) fail(what, "CharLS could not create a decoder");
  const auto check = [&](auto rc, const char* step) {
    if (int(rc) != 0) fail(what, std::string(step) + ": " + charls_get_error_message(rc) + " (CharLS)");
  };
  check(charls_jpegls_decoder_set_source_buffer(dec.get(), data, size), "the stream cannot be read");
  check(charls_jpegls_decoder_read_header(dec.get()), "its header cannot be read");
  charls_frame_info fi{};
  check(charls_jpegls_decoder_get_frame_info(dec.get(), &fi), "its frame header cannot be read");
  if (fi.component_count != 1)
    fail(what, "has " + std::to_string(fi.component_count) +
                   " components; a frame of SamplesPerPixel 1 has one (ISO/IEC 14495-1 C.2.2, Nf)");
  if (fi.width != columns || fi.height != rows)
    fail(what, "is an image of " + std::to_string(fi.width) + " x " + std::to_string(fi.height) +
                   " samples, not Columns x Rows = " + std::to_string(columns) + " x " + std::to_string(rows) +
                   " (ISO/IEC 14495-1 C.2.2, SOF55)");
  if (fi.bits_per_sample < 2 || fi.bits_per_sample > 8 * bytes)
    fail(what, "has " + std::to_string(fi.bits_per_sample) + "-bit samples, more than BitsAllocated " +
                   std::to_string(8 * bytes) + " holds (ISO/IEC 14495-1 C.2.2, P)");
  FrameCodecInfo info;
  info.precision = fi.bits_per_sample;
  int32_t near = 0;
  check(charls_jpegls_decoder_get_near_lossless(dec.get(), 0, &near), "its scan header cannot be read");
  info.near = near;
  // CharLS writes samples of up to 8 bits in one byte, wider ones in two
  // (host order, little endian here).
  const int sample = fi.bits_per_sample <= 8 ? 1 : 2;
  const size_t n = size_t(rows) * columns;
  if (sample == bytes) {
    check(charls_jpegls_decoder_decode_to_buffer(dec.get(), out, n * size_t(bytes), 0), "its data cannot be decoded");
  } else {  // 8-bit samples in 16-bit words
    std::vector<uint8_t> tmp(n);
    check(charls_jpegls_decoder_decode_to_buffer(dec.get(), tmp.data(), n, 0), "its data cannot be decoded");
    for (size_t i = 0; i < n; ++i) out[2 * i] = tmp[i], out[2 * i + 1] = 0;
  }
  return info;
}

}  // namespace isc::convert
