// to_isc(): the choice between transcode and resample.
//
//   Method::Transcode  transcode, or isc::Error(VolumeData) with its reason.
//   Method::Resample   resample (closed 2-manifold meshes only).
//   Method::Auto       transcode when the vertices lie on a regular grid's
//                      edges (exact re-coding of marching-cubes output),
//                      otherwise resample; report->why says which and why.
#include <algorithm>
#include <cmath>

#include "isc/convert/mesh_to_isc.h"
#include "resample/resample.h"
#include "transcode/transcode.h"

namespace isc::convert {
namespace {

std::string basename_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// §7: metadata values are UTF-8 without control characters.
std::string sanitize(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size();
    for (size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    if (ok && len == 1 && (c < 0x20 || c == 0x7f)) ok = false;
    if (!ok) {
      out.push_back('?');
      ++i;
    } else {
      out.append(s, i, len);
      i += len;
    }
  }
  return out;
}

void add_meta(isc::File* f, const std::string& key, const std::string& value) {
  for (const auto& kv : f->metadata)
    if (kv.first == key) return;
  if (!value.empty()) f->metadata.emplace_back(key, sanitize(value));
}

void finish(isc::File* f, const ImportedMesh& in, const char* method) {
  add_meta(f, "source", basename_of(in.source));
  add_meta(f, "method", method);
  add_meta(f, "software", std::string("libisc ") + kLibraryVersion + " isc_convert");
}

}  // namespace

isc::File to_isc(const ImportedMesh& in, const ToIscOptions& options, ToIscReport* report) {
  ToIscReport local;
  ToIscReport& r = report ? *report : local;
  r = ToIscReport{};
  if (options.tbits < 1 || options.tbits > 16) {
    throw Error(ErrorCode::InvalidArgument, "to_isc: tbits " + std::to_string(options.tbits) + " is outside 1..16 (§6)");
  }
  if (options.method == Method::Transcode && (options.resolution || options.voxel_size)) {
    throw Error(ErrorCode::InvalidArgument, "to_isc: a resolution or voxel size applies to the resample method only");
  }

  if (options.method == Method::Resample) {
    isc::File f = detail::resample(in, options, &r);
    r.why = "resample was requested";
    finish(&f, in, "resample");
    return f;
  }

  std::optional<isc::File> t = detail::transcode(in, options, &r);
  if (t) {
    r.method = Method::Transcode;
    if (r.why.empty()) r.why = "the vertices lie on the edges of a regular grid";
    finish(&*t, in, "transcode");
    return std::move(*t);
  }
  std::string why_not = r.why.empty() ? "the vertices do not lie on a regular grid's edges" : r.why;
  if (why_not.rfind(in.source + ": ", 0) == 0) why_not.erase(0, in.source.size() + 2);  // named once, in front
  if (options.method == Method::Transcode) {
    throw Error(ErrorCode::VolumeData, in.source + ": cannot transcode: " + why_not +
                                           "; use --method resample (or auto) for meshes that are not marching-cubes output");
  }

  // Auto: resample. The transcode attempt's numbers do not apply; its notices are kept.
  ToIscReport rr;
  for (const std::string& n : r.notices) rr.notices.push_back("transcode: " + n);
  isc::File f;
  try {
    f = detail::resample(in, options, &rr);
  } catch (const Error& e) {
    throw Error(e.code(), std::string(e.what()) + " (and it cannot be transcoded: " + why_not + ")", e.offset());
  }
  rr.why = "cannot transcode (" + why_not + "), so resampled its signed distance";
  r = std::move(rr);
  finish(&f, in, "resample");
  return f;
}

}  // namespace isc::convert
