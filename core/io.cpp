// Strict mesh readers: OBJ (+ OpenSubdiv `t` tags), OFF (+ C/N/ST variants), PLY (ascii and binary,
// `face` and `tristrips`), STL (ascii and binary). See docs/formats.md for exactly what is accepted.
// The whole file is read into memory; numbers are parsed with std::from_chars. Every malformed input
// raises qc::InputError "FILE:LINE: what" (text) or "FILE: what (byte N)" (binary).
#include "core/io.h"

#include "core/errors.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_map>

namespace qc {

namespace fs = std::filesystem;

namespace {

constexpr long long kMaxCount = std::numeric_limits<int>::max() / 2;  // vertices / faces / indices

[[noreturn]] void fail(const std::string& file, long line, const std::string& msg) {
  throw InputError(file, line, msg);
}
[[noreturn]] void fail_at_byte(const std::string& file, const std::string& msg, size_t byte) {
  throw InputError(file, 0, msg + " (byte " + std::to_string(byte) + ")");
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Whole file into memory; directories, missing and unreadable paths are InputErrors.
std::string load_file(const fs::path& path, const std::string& name) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail(name, 0, "is a directory, not a mesh file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(name, 0, std::string("cannot open: ") + std::strerror(errno));
  std::string data;
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.append(buf, n);
  bool err = std::ferror(f) != 0;
  int e = errno;
  std::fclose(f);
  if (err) fail(name, 0, std::string("read error: ") + std::strerror(e));
  if (data.empty()) fail(name, 0, "empty file");
  return data;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (is_space(s.front()) || s.front() == '\n')) s.remove_prefix(1);
  while (!s.empty() && (is_space(s.back()) || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

/// Splits a line into whitespace-separated tokens (reuses `out`).
void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0, n = line.size();
  while (i < n) {
    while (i < n && is_space(line[i])) ++i;
    if (i >= n) break;
    size_t j = i;
    while (j < n && !is_space(line[j])) ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
}

bool parse_double(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool parse_int(std::string_view t, long long& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

std::string quote(std::string_view t) {
  std::string s(t.substr(0, 40));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + s + (t.size() > 40 ? "...'" : "'");
}

/// Iterates the lines of a text buffer with 1-based line numbers. Rejects NUL bytes (binary data).
class Lines {
 public:
  Lines(const std::string& data, const std::string& name) : p_(data.data()), end_(data.data() + data.size()) {
    if (data.size() >= 3 && std::memcmp(data.data(), "\xEF\xBB\xBF", 3) == 0) p_ += 3;  // UTF-8 BOM
    if (const void* z = std::memchr(data.data(), '\0', data.size())) {
      const char* zp = static_cast<const char*>(z);
      long line = 1 + static_cast<long>(std::count(data.data(), zp, '\n'));
      fail(name, line, "binary data (NUL byte) in a text file");
    }
  }
  bool next(std::string_view& line) {
    if (p_ >= end_) return false;
    const char* nl = static_cast<const char*>(std::memchr(p_, '\n', static_cast<size_t>(end_ - p_)));
    const char* e = nl ? nl : end_;
    line = std::string_view(p_, static_cast<size_t>(e - p_));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    p_ = nl ? nl + 1 : end_;
    ++line_no_;
    return true;
  }
  long line() const { return line_no_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
  long line_no_ = 0;
};

void check_finite(const std::string& name, long line, const Vec3d& p) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    fail(name, line, "non-finite vertex coordinate (NaN or Inf)");
}

void require_faces(const RawMesh& m) {
  if (m.points.empty()) fail(m.source, 0, "no vertices");
  if (m.faces.empty()) fail(m.source, 0, "no faces");
}

// ------------------------------------------------------------------------------------------------
// OBJ
// ------------------------------------------------------------------------------------------------

/// Parses `t NAME nI/nF/nS ints... floats... strings...` (OpenSubdiv regression shapes).
struct PendingTagRefs {  // vertex / face references to check once all `v` and `f` lines are read
  std::vector<std::pair<int, long>> vertices;  // (index, line)
  std::vector<std::pair<int, long>> faces;
};

void parse_tag(const std::string& name, long line, const std::vector<std::string_view>& tok, MeshTags& tags,
               PendingTagRefs& refs) {
  if (tok.size() < 2) fail(name, line, "`t` line without a tag name");
  std::string tag(tok[1]);
  if (tag.rfind("facevarying", 0) == 0) return;  // face-varying data only: no effect on positions
  auto unsupported = [&] {
    if (std::find(tags.unsupported.begin(), tags.unsupported.end(), tag) == tags.unsupported.end())
      tags.unsupported.push_back(tag);
  };
  static const char* known[] = {"crease", "corner", "hole", "interpolateboundary", "creasemethod",
                                "smoothtriangles", "tvertex"};
  if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return tag == k; }) == std::end(known)) {
    unsupported();
    return;
  }
  if (tok.size() < 3) fail(name, line, "`t " + tag + "` without the nInts/nFloats/nStrings field");
  long long counts[3] = {0, 0, 0};
  {
    std::string_view c = tok[2];
    for (int k = 0; k < 3; ++k) {
      size_t slash = k < 2 ? c.find('/') : std::string_view::npos;
      std::string_view part = c.substr(0, slash);
      if (!parse_int(part, counts[k]) || counts[k] < 0 || counts[k] > kMaxCount ||
          (k < 2 && slash == std::string_view::npos))
        fail(name, line, "`t " + tag + "`: bad count field " + quote(tok[2]) + " (expected nInts/nFloats/nStrings)");
      if (k < 2) c = c.substr(slash + 1);
    }
  }
  const size_t ni = static_cast<size_t>(counts[0]), nf = static_cast<size_t>(counts[1]),
               ns = static_cast<size_t>(counts[2]);
  if (tok.size() != 3 + ni + nf + ns)
    fail(name, line, "`t " + tag + "` declares " + std::to_string(ni) + "/" + std::to_string(nf) + "/" +
                         std::to_string(ns) + " values but has " + std::to_string(tok.size() - 3));
  std::vector<int> ints(ni);
  std::vector<double> floats(nf);
  for (size_t i = 0; i < ni; ++i) {
    long long v;
    if (!parse_int(tok[3 + i], v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(name, line, "`t " + tag + "`: " + quote(tok[3 + i]) + " is not an integer");
    ints[i] = static_cast<int>(v);
  }
  for (size_t i = 0; i < nf; ++i) {
    if (!parse_double(tok[3 + ni + i], floats[i]) || !std::isfinite(floats[i]))
      fail(name, line, "`t " + tag + "`: " + quote(tok[3 + ni + i]) + " is not a finite number");
  }
  std::vector<std::string_view> strings(tok.begin() + static_cast<long>(3 + ni + nf), tok.end());

  auto sharpness = [&](size_t j, size_t n_items) {
    if (nf == 0) fail(name, line, "`t " + tag + "` without a sharpness value");
    if (nf > 1 && nf != n_items)
      fail(name, line, "`t " + tag + "` has " + std::to_string(nf) + " sharpness values for " +
                           std::to_string(n_items) + " items (need 1 or one per item)");
    return std::max(0.0, nf > 1 ? floats[j] : floats[0]);
  };
  auto vref = [&](int v) { refs.vertices.push_back({v, line}); return v; };

  if (tag == "crease") {
    if (ni % 2 != 0) fail(name, line, "`t crease` needs vertex pairs (an even number of integers)");
    for (size_t j = 0; j < ni / 2; ++j)
      tags.creases.push_back({vref(ints[2 * j]), vref(ints[2 * j + 1]), sharpness(j, ni / 2)});
  } else if (tag == "corner") {
    for (size_t j = 0; j < ni; ++j) tags.corners.push_back({vref(ints[j]), sharpness(j, ni)});
  } else if (tag == "hole") {
    for (int f : ints) {
      refs.faces.push_back({f, line});
      tags.holes.push_back(f);
    }
  } else if (tag == "tvertex") {
    for (int v : ints) tags.t_vertices.push_back(vref(v));
  } else if (tag == "interpolateboundary") {
    if (ni != 1) fail(name, line, "`t interpolateboundary` needs exactly one integer (0, 1 or 2)");
    // OpenSubdiv regression harness: 0 none, 1 edge-and-corner, 2 edge-only.
    if (ints[0] == 0) tags.boundary = BoundaryInterpolation::None;
    else if (ints[0] == 1) tags.boundary = BoundaryInterpolation::EdgeAndCorner;
    else if (ints[0] == 2) tags.boundary = BoundaryInterpolation::EdgeOnly;
    else fail(name, line, "`t interpolateboundary` value " + std::to_string(ints[0]) + " (expected 0, 1 or 2)");
    tags.boundary_tagged = true;
  } else if (tag == "creasemethod") {
    if (strings.size() != 1) fail(name, line, "`t creasemethod` needs one string (normal or chaikin)");
    if (strings[0] == "normal") tags.crease_method = CreaseMethod::Uniform;
    else if (strings[0] == "chaikin") tags.crease_method = CreaseMethod::Chaikin;
    else fail(name, line, "`t creasemethod` " + quote(strings[0]) + " (expected normal or chaikin)");
  } else if (tag == "smoothtriangles") {
    if (strings.size() != 1) fail(name, line, "`t smoothtriangles` needs one string (catmark or smooth)");
    if (strings[0] == "smooth") tags.smooth_triangles = true;
    else if (strings[0] == "catmark") tags.smooth_triangles = false;
    else fail(name, line, "`t smoothtriangles` " + quote(strings[0]) + " (expected catmark or smooth)");
  }
}

RawMesh read_obj(const std::string& data, const std::string& name) {
  RawMesh m;
  m.source = name;
  Lines lines(data, name);
  std::string_view line;
  std::vector<std::string_view> tok;
  PendingTagRefs refs;
  while (lines.next(line)) {
    if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    split(line, tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    const long ln = lines.line();
    if (kw == "v") {
      if (tok.size() < 4) fail(name, ln, "vertex needs 3 coordinates");
      Vec3d p;
      for (int k = 0; k < 3; ++k)
        if (!parse_double(tok[1 + k], p[k])) fail(name, ln, "bad vertex coordinate " + quote(tok[1 + k]));
      check_finite(name, ln, p);
      if (static_cast<long long>(m.points.size()) >= kMaxCount) fail(name, ln, "too many vertices");
      m.points.push_back(p);
    } else if (kw == "f" || kw == "fo") {
      if (tok.size() < 4)
        fail(name, ln, "face with " + std::to_string(tok.size() - 1) + " vertices (need at least 3)");
      std::vector<int> f;
      f.reserve(tok.size() - 1);
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        std::string_view vpart = t.substr(0, t.find('/'));
        long long idx;
        if (!parse_int(vpart, idx)) fail(name, ln, "bad face vertex " + quote(t));
        // vt / vn parts: must be integers or empty (v//vn); their values are ignored.
        if (vpart.size() < t.size()) {
          std::string_view rest = t.substr(vpart.size() + 1);
          size_t slash2 = rest.find('/');
          std::string_view vt = rest.substr(0, slash2);
          std::string_view vn = slash2 == std::string_view::npos ? std::string_view() : rest.substr(slash2 + 1);
          long long dummy;
          if ((!vt.empty() && !parse_int(vt, dummy)) || (slash2 != std::string_view::npos && !parse_int(vn, dummy)) ||
              vn.find('/') != std::string_view::npos)
            fail(name, ln, "bad face vertex " + quote(t));
        }
        const long long nv = static_cast<long long>(m.points.size());
        if (idx == 0) fail(name, ln, "vertex index 0 (OBJ indices start at 1)");
        if (idx < 0) {
          if (nv + idx < 0)
            fail(name, ln, "relative vertex index " + std::to_string(idx) + " out of range (only " +
                               std::to_string(nv) + " vertices so far)");
          idx = nv + idx;
        } else {
          if (idx > kMaxCount) fail(name, ln, "vertex index " + std::to_string(idx) + " out of range");
          idx = idx - 1;  // range checked at the end: OBJ may reference vertices defined later
        }
        f.push_back(static_cast<int>(idx));
      }
      m.faces.push_back(std::move(f));
      m.face_lines.push_back(ln);
    } else if (kw == "t") {
      parse_tag(name, ln, tok, m.tags, refs);
    }
    // Everything else (vt, vn, vp, mtllib, usemtl, o, g, s, l, p, curves...) does not describe the
    // polygon surface and is ignored.
  }
  const long long nv = static_cast<long long>(m.points.size());
  for (size_t i = 0; i < m.faces.size(); ++i)
    for (int v : m.faces[i])
      if (v >= nv)
        fail(name, m.face_lines[i], "vertex index " + std::to_string(v + 1) + " out of range (file has " +
                                        std::to_string(nv) + " vertices)");
  require_faces(m);
  for (auto [v, ln] : refs.vertices)
    if (v < 0 || v >= nv)
      fail(name, ln, "tag vertex index " + std::to_string(v) + " out of range (0-based, file has " +
                         std::to_string(nv) + " vertices)");
  for (auto [f, ln] : refs.faces)
    if (f < 0 || f >= static_cast<long long>(m.faces.size()))
      fail(name, ln, "tag face index " + std::to_string(f) + " out of range (0-based, file has " +
                         std::to_string(m.faces.size()) + " faces)");
  return m;
}

// ------------------------------------------------------------------------------------------------
// OFF
// ------------------------------------------------------------------------------------------------

/// Next line with content (comments after '#' removed), split into tokens. False at end of file.
bool next_content(Lines& lines, std::vector<std::string_view>& tok) {
  std::string_view line;
  while (lines.next(line)) {
    if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    split(line, tok);
    if (!tok.empty()) return true;
  }
  return false;
}

RawMesh read_off(const std::string& data, const std::string& name) {
  RawMesh m;
  m.source = name;
  Lines lines(data, name);
  std::vector<std::string_view> tok;
  if (!next_content(lines, tok)) fail(name, 0, "empty file (no OFF header)");
  // Header keyword: [ST][C][N][4][n]OFF. We accept ST, C, N (extra per-vertex values are ignored).
  std::string_view kw = tok[0];
  {
    std::string_view k = kw;
    if (k.size() < 3 || k.substr(k.size() - 3) != "OFF")
      fail(name, lines.line(), "not an OFF file: header " + quote(kw) + " (expected OFF, COFF, NOFF, CNOFF, STOFF)");
    k.remove_suffix(3);
    if (k.substr(0, 2) == "ST") k.remove_prefix(2);
    if (!k.empty() && k.front() == 'C') k.remove_prefix(1);
    if (!k.empty() && k.front() == 'N') k.remove_prefix(1);
    if (!k.empty())
      fail(name, lines.line(), "unsupported OFF variant " + quote(kw) + " (4D and nOFF are not supported)");
  }
  size_t first_count = 1;
  if (tok.size() > 1 && lower(std::string(tok[1])) == "binary") fail(name, lines.line(), "binary OFF is not supported");
  if (tok.size() == 1) {
    if (!next_content(lines, tok)) fail(name, lines.line(), "missing vertex/face counts after the OFF header");
    first_count = 0;
  }
  const long counts_line = lines.line();
  if (tok.size() - first_count < 2) fail(name, counts_line, "expected counts line 'VERTICES FACES EDGES'");
  long long nv = 0, nf = 0, ne = 0;
  if (!parse_int(tok[first_count], nv) || !parse_int(tok[first_count + 1], nf) ||
      (tok.size() - first_count > 2 && !parse_int(tok[first_count + 2], ne)))
    fail(name, counts_line, "bad counts line (expected three integers 'VERTICES FACES EDGES')");
  if (tok.size() - first_count > 3) fail(name, counts_line, "extra values on the counts line");
  if (nv < 0 || nf < 0) fail(name, counts_line, "negative vertex or face count");
  // Fail fast on absurd counts (before allocating): a vertex line takes at least 6 bytes ("0 0 0\n"),
  // a face line at least 2 (the last line may lack its newline).
  const long double need = 6.0L * nv + 2.0L * nf - 1;
  if (need > static_cast<long double>(lines.remaining()) || nv > kMaxCount || nf > kMaxCount)
    fail(name, counts_line, "header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                                " faces but only " + std::to_string(lines.remaining()) + " bytes follow");
  if (nv == 0) fail(name, counts_line, "no vertices");
  if (nf == 0) fail(name, counts_line, "no faces");
  m.points.resize(static_cast<size_t>(nv));
  for (long long i = 0; i < nv; ++i) {
    if (!next_content(lines, tok))
      fail(name, lines.line(), "unexpected end of file: read " + std::to_string(i) + " of " + std::to_string(nv) +
                                   " vertices");
    const long ln = lines.line();
    if (tok.size() < 3) fail(name, ln, "vertex needs 3 coordinates");
    Vec3d& p = m.points[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k)
      if (!parse_double(tok[k], p[k])) fail(name, ln, "bad vertex coordinate " + quote(tok[k]));
    for (size_t k = 3; k < tok.size(); ++k) {  // normal / colour / texture values
      double d;
      if (!parse_double(tok[k], d)) fail(name, ln, "bad vertex value " + quote(tok[k]));
    }
    check_finite(name, ln, p);
  }
  m.faces.reserve(static_cast<size_t>(nf));
  m.face_lines.reserve(static_cast<size_t>(nf));
  for (long long i = 0; i < nf; ++i) {
    if (!next_content(lines, tok))
      fail(name, lines.line(), "unexpected end of file: read " + std::to_string(i) + " of " + std::to_string(nf) +
                                   " faces");
    const long ln = lines.line();
    long long n;
    if (!parse_int(tok[0], n)) fail(name, ln, "bad face vertex count " + quote(tok[0]));
    if (n < 3) fail(name, ln, "face with " + std::to_string(n) + " vertices (need at least 3)");
    const size_t avail = tok.size() - 1;
    std::vector<int> f;
    f.reserve(static_cast<size_t>(std::min<long long>(n, static_cast<long long>(avail))));
    size_t k = 0;
    for (; k < static_cast<size_t>(n) && k < avail; ++k) {
      long long idx;
      if (!parse_int(tok[1 + k], idx)) break;
      if (idx < 0 || idx >= nv)
        fail(name, ln, "vertex index " + std::to_string(idx) + " out of range (" + std::to_string(nv) +
                           " vertices, 0-based)");
      f.push_back(static_cast<int>(idx));
    }
    size_t colour_from = k;
    if (k < static_cast<size_t>(n)) {
      // The kitten_messy.off rule: declared n indices, but the first k >= 3 are integers and the rest
      // of the line, starting at the first non-integer token, is exactly an RGB or RGBA colour.
      const size_t rest = avail - k;
      bool colour = k >= 3 && (rest == 3 || rest == 4);
      for (size_t j = k; colour && j < avail; ++j) {
        double d;
        colour = parse_double(tok[1 + j], d);
      }
      if (!colour) {
        if (k < avail)
          fail(name, ln, "face declares " + std::to_string(n) + " vertices but " + quote(tok[1 + k]) +
                             " is not a vertex index");
        fail(name, ln, "face declares " + std::to_string(n) + " vertices but lists only " + std::to_string(avail));
      }
      m.warnings.push_back(InputError::format(
          name, ln,
          "face declares " + std::to_string(n) + " vertices but lists " + std::to_string(k) +
              " indices followed by an " + (rest == 4 ? "RGBA" : "RGB") + " colour: read as a " +
              std::to_string(k) + "-gon"));
    }
    const size_t extra = avail - colour_from;
    if (extra > 4)
      fail(name, ln, "face line has " + std::to_string(extra) + " values after the " + std::to_string(f.size()) +
                         " vertex indices (at most a 4-component colour allowed)");
    for (size_t j = colour_from; j < avail; ++j) {
      double d;
      if (!parse_double(tok[1 + j], d)) fail(name, ln, "bad face colour value " + quote(tok[1 + j]));
    }
    m.faces.push_back(std::move(f));
    m.face_lines.push_back(ln);
  }
  // Anything after the declared faces (e.g. edge lists) is ignored.
  return m;
}

// ------------------------------------------------------------------------------------------------
// PLY
// ------------------------------------------------------------------------------------------------

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64, None };

PlyType ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::I8;
  if (s == "uchar" || s == "uint8") return PlyType::U8;
  if (s == "short" || s == "int16") return PlyType::I16;
  if (s == "ushort" || s == "uint16") return PlyType::U16;
  if (s == "int" || s == "int32") return PlyType::I32;
  if (s == "uint" || s == "uint32") return PlyType::U32;
  if (s == "float" || s == "float32") return PlyType::F32;
  if (s == "double" || s == "float64") return PlyType::F64;
  return PlyType::None;
}
size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::I8: case PlyType::U8: return 1;
    case PlyType::I16: case PlyType::U16: return 2;
    case PlyType::I32: case PlyType::U32: case PlyType::F32: return 4;
    case PlyType::F64: return 8;
    default: return 0;
  }
}
bool ply_is_int(PlyType t) { return t != PlyType::F32 && t != PlyType::F64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::None;        // value type (list item type for lists)
  PlyType count_type = PlyType::None;  // None: scalar property
  bool is_list() const { return count_type != PlyType::None; }
};
struct PlyElement {
  std::string name;
  long long count = 0;
  long line = 0;
  std::vector<PlyProperty> props;
  size_t min_bytes() const {  // binary: smallest possible size of one entry
    size_t s = 0;
    for (auto& p : props) s += p.is_list() ? ply_size(p.count_type) : ply_size(p.type);
    return s;
  }
};

/// Reads values of a binary body with bounds checks and byte-order conversion.
class BinaryCursor {
 public:
  BinaryCursor(const std::string& data, size_t pos, bool big_endian, const std::string& name)
      : d_(reinterpret_cast<const unsigned char*>(data.data())), n_(data.size()), pos_(pos), big_(big_endian),
        name_(name) {}
  size_t pos() const { return pos_; }
  void need(size_t bytes, const char* what) {
    if (n_ - pos_ < bytes) fail_at_byte(name_, std::string("unexpected end of file while reading ") + what, pos_);
  }
  void skip(size_t bytes) { pos_ += bytes; }
  template <class T>
  T raw() {
    unsigned char b[sizeof(T)];
    std::memcpy(b, d_ + pos_, sizeof(T));
    if (big_) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  /// Caller must have checked need(ply_size(t)).
  double read_double(PlyType t) {
    switch (t) {
      case PlyType::I8: return raw<int8_t>();
      case PlyType::U8: return raw<uint8_t>();
      case PlyType::I16: return raw<int16_t>();
      case PlyType::U16: return raw<uint16_t>();
      case PlyType::I32: return raw<int32_t>();
      case PlyType::U32: return raw<uint32_t>();
      case PlyType::F32: return raw<float>();
      case PlyType::F64: return raw<double>();
      default: return 0;
    }
  }
  long long read_int(PlyType t) {
    switch (t) {
      case PlyType::I8: return raw<int8_t>();
      case PlyType::U8: return raw<uint8_t>();
      case PlyType::I16: return raw<int16_t>();
      case PlyType::U16: return raw<uint16_t>();
      case PlyType::I32: return raw<int32_t>();
      case PlyType::U32: return raw<uint32_t>();
      default: return 0;
    }
  }

 private:
  const unsigned char* d_;
  size_t n_, pos_;
  bool big_;
  const std::string& name_;
};

/// Token stream over the ascii PLY body, with line numbers.
class AsciiTokens {
 public:
  AsciiTokens(const std::string& data, size_t pos, long line, const std::string& name)
      : p_(data.data() + pos), end_(data.data() + data.size()), line_(line), last_line_(line - 1), name_(name) {}
  long line() const { return line_; }
  std::string_view next(const char* what) {
    while (p_ < end_ && (is_space(*p_) || *p_ == '\n')) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    if (p_ >= end_) fail(name_, last_line_, std::string("unexpected end of file while reading ") + what);
    last_line_ = line_;
    const char* s = p_;
    while (p_ < end_ && !is_space(*p_) && *p_ != '\n') ++p_;
    return std::string_view(s, static_cast<size_t>(p_ - s));
  }
  double read_double(const char* what) {
    auto t = next(what);
    double v;
    if (!parse_double(t, v)) fail(name_, line_, std::string("bad ") + what + " " + quote(t));
    return v;
  }
  long long read_int(const char* what) {
    auto t = next(what);
    long long v;
    if (!parse_int(t, v)) fail(name_, line_, std::string("bad ") + what + " " + quote(t) + " (expected an integer)");
    return v;
  }

 private:
  const char* p_;
  const char* end_;
  long line_;
  long last_line_;  // line of the last token (end-of-file errors point there)
  const std::string& name_;
};

enum class PlyFormat { Ascii, LE, BE, None };

/// The parsed PLY header.
struct PlyHeader {
  PlyFormat format = PlyFormat::None;
  std::vector<PlyElement> elements;
  size_t body = 0;  // byte offset of the body
  long line = 0;    // number of header lines (the ascii body starts on line + 1)
};

/// The header up to end_header: format, elements and their properties.
PlyHeader read_ply_header(const std::string& data, const std::string& name) {
  PlyHeader h;
  size_t pos = 0;
  long line = 0;
  PlyFormat& format = h.format;
  std::vector<PlyElement>& elements = h.elements;
  std::vector<std::string_view> tok;
  bool end_header = false;
  while (pos < data.size()) {
    size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) nl = data.size();
    std::string_view ln(data.data() + pos, nl - pos);
    pos = std::min(nl + 1, data.size());
    ++line;
    if (!ln.empty() && ln.back() == '\r') ln.remove_suffix(1);
    if (ln.find('\0') != std::string_view::npos) fail(name, line, "binary data (NUL byte) in the PLY header");
    split(ln, tok);
    if (line == 1) {
      if (tok.size() != 1 || tok[0] != "ply") fail(name, 1, "not a PLY file (first line must be 'ply')");
      continue;
    }
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "format") {
      if (tok.size() != 3) fail(name, line, "bad format line");
      if (tok[1] == "ascii") format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian") format = PlyFormat::LE;
      else if (tok[1] == "binary_big_endian") format = PlyFormat::BE;
      else fail(name, line, "unknown PLY format " + quote(tok[1]));
      if (tok[2] != "1.0") fail(name, line, "unsupported PLY version " + quote(tok[2]));
    } else if (tok[0] == "element") {
      if (tok.size() != 3) fail(name, line, "bad element line (expected 'element NAME COUNT')");
      PlyElement e;
      e.name = std::string(tok[1]);
      e.line = line;
      if (!parse_int(tok[2], e.count) || e.count < 0) fail(name, line, "bad element count " + quote(tok[2]));
      elements.push_back(std::move(e));
    } else if (tok[0] == "property") {
      if (elements.empty()) fail(name, line, "property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.count_type = ply_type(tok[2]);
        p.type = ply_type(tok[3]);
        p.name = std::string(tok[4]);
        if (p.count_type == PlyType::None || !ply_is_int(p.count_type))
          fail(name, line, "bad list count type " + quote(tok[2]));
        if (p.type == PlyType::None) fail(name, line, "unknown property type " + quote(tok[3]));
      } else if (tok.size() == 3) {
        p.type = ply_type(tok[1]);
        p.name = std::string(tok[2]);
        if (p.type == PlyType::None) fail(name, line, "unknown property type " + quote(tok[1]));
      } else {
        fail(name, line, "bad property line");
      }
      elements.back().props.push_back(std::move(p));
    } else if (tok[0] == "end_header") {
      end_header = true;
      break;
    } else {
      fail(name, line, "unknown PLY header keyword " + quote(tok[0]));
    }
  }
  if (!end_header) fail(name, line, "PLY header without end_header");
  if (format == PlyFormat::None) fail(name, line, "PLY header without a format line");
  h.body = pos;
  h.line = line;
  return h;
}

/// Fails fast on counts the data cannot hold (before any allocation).
void check_ply_counts(const PlyHeader& h, size_t body_bytes, const std::string& name) {
  const PlyFormat format = h.format;
  const std::vector<PlyElement>& elements = h.elements;
  long double need = 0;
  for (auto& e : elements) {
    long double per = format == PlyFormat::Ascii ? 2.0L * std::max<size_t>(1, e.props.size())
                                              : static_cast<long double>(e.min_bytes());
    need += per * static_cast<long double>(e.count);
    if (need > static_cast<long double>(body_bytes) || e.count > kMaxCount)
      fail(name, e.line, "element '" + e.name + "' declares " + std::to_string(e.count) + " entries but only " +
                             std::to_string(body_bytes) + " bytes follow the header");
  }
}

/// The vertex element and the indices of its x, y, z properties.
const PlyElement& ply_vertex_element(const PlyHeader& h, int xyz[3], const std::string& name) {
  const std::vector<PlyElement>& elements = h.elements;
  const PlyElement* vertex_el = nullptr;
  for (auto& e : elements)
    if (e.name == "vertex") vertex_el = &e;
  if (!vertex_el) fail(name, 0, "PLY without a vertex element");
  for (size_t i = 0; i < vertex_el->props.size(); ++i) {
    const auto& p = vertex_el->props[i];
    for (int k = 0; k < 3; ++k)
      if (p.name == std::string(1, static_cast<char>('x' + k))) {
        if (p.is_list()) fail(name, vertex_el->line, "vertex property " + p.name + " is a list");
        xyz[k] = static_cast<int>(i);
      }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) fail(name, vertex_el->line, "vertex element without x, y, z");
  return *vertex_el;
}

/// The index of the vertex_indices list of a face or tristrips element.
int ply_index_property(const PlyElement& e, const std::string& name) {
  int idx_prop = -1;
  for (size_t i = 0; i < e.props.size(); ++i)
    if (e.props[i].is_list() && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
      idx_prop = static_cast<int>(i);
  if (idx_prop < 0) fail(name, e.line, "element '" + e.name + "' without a vertex_indices list");
  if (!ply_is_int(e.props[static_cast<size_t>(idx_prop)].type))
    fail(name, e.line, "vertex_indices of a non-integer type");
  return idx_prop;
}

/// Faces and strips as they are read, with their line (0 in a binary body).
struct PlyFaceSink {
  RawMesh& m;
  void emit_face(std::vector<int>&& f, long ln) {
    m.faces.push_back(std::move(f));
    m.face_lines.push_back(ln);
  }
  void emit_strip(const std::vector<int>& strip, long ln) {
    // Triangle k of a strip is (s[k], s[k+1], s[k+2]), with the first two swapped for odd k so that
    // every triangle has the strip's orientation. -1 restarts (parity restarts too); triangles with
    // a repeated vertex (used to join strips) are dropped.
    size_t start = 0;
    for (size_t i = 0; i <= strip.size(); ++i) {
      if (i < strip.size() && strip[i] >= 0) continue;
      for (size_t k = start; k + 2 < i; ++k) {
        int a = strip[k], b = strip[k + 1], c = strip[k + 2];
        if ((k - start) % 2 == 1) std::swap(a, b);
        if (a == b || b == c || a == c) continue;
        emit_face({a, b, c}, ln);
      }
      start = i + 1;
    }
  }
};

/// What the readers do with element e: the vertices, faces or triangle strips (with the index of
/// their vertex_indices list; have_faces set), or none of them (-1).
struct PlyRole {
  bool is_vertex, is_face, is_strip;
  int idx_prop;
};
PlyRole ply_role(const PlyElement& e, const PlyElement* vertex_el, const std::string& name, bool& have_faces) {
  PlyRole r{&e == vertex_el, e.name == "face", e.name == "tristrips", -1};
  if (r.is_face || r.is_strip) {
    r.idx_prop = ply_index_property(e, name);
    have_faces = true;
  }
  return r;
}

/// The ascii body: every element's entries, tokens separated by white space and line ends.
void read_ply_ascii_body(const std::string& data, const PlyHeader& h, const PlyElement* vertex_el, const int xyz[3],
                         RawMesh& m, bool& have_faces, const std::string& name) {
  const long long nv = vertex_el->count;
  PlyFaceSink sink{m};
  const size_t body = h.body;
  const long line = h.line;
  // Header lines counted; the body starts on line `line + 1`.
  AsciiTokens ts(data, body, line + 1, name);
  std::vector<int> list;
  for (auto& e : h.elements) {
    const auto [is_vertex, is_face, is_strip, idx_prop] = ply_role(e, vertex_el, name, have_faces);
    if (is_vertex) m.points.resize(static_cast<size_t>(e.count));
    for (long long r = 0; r < e.count; ++r) {
      Vec3d p(0, 0, 0);
      long entry_line = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        const auto& pr = e.props[i];
        if (pr.is_list()) {
          long long n = ts.read_int("list count");
          if (i == 0) entry_line = ts.line();
          if (n < 0 || n > kMaxCount) fail(name, ts.line(), "bad list count " + std::to_string(n));
          const bool want = static_cast<int>(i) == idx_prop;
          if (want) list.clear();
          for (long long j = 0; j < n; ++j) {
            if (want) {
              long long v = ts.read_int("vertex index");
              if ((v < 0 && !(is_strip && v == -1)) || v >= nv)
                fail(name, ts.line(), "vertex index " + std::to_string(v) + " out of range (" + std::to_string(nv) +
                                          " vertices)");
              list.push_back(static_cast<int>(v));
            } else {
              ts.read_double("list value");
            }
          }
          if (want && is_face && n < 3)
            fail(name, ts.line(), "face with " + std::to_string(n) + " vertices (need at least 3)");
        } else {
          double v = ts.read_double("property value");
          if (i == 0) entry_line = ts.line();
          if (is_vertex)
            for (int k = 0; k < 3; ++k)
              if (xyz[k] == static_cast<int>(i)) p[k] = v;
        }
      }
      if (is_vertex) {
        check_finite(name, entry_line, p);
        m.points[static_cast<size_t>(r)] = p;
      } else if (is_face) {
        sink.emit_face(std::vector<int>(list), entry_line);
      } else if (is_strip) {
        sink.emit_strip(list, entry_line);
      }
    }
  }
}

/// The binary body (either byte order); unknown fixed-size elements are skipped in one step.
void read_ply_binary_body(const std::string& data, const PlyHeader& h, const PlyElement* vertex_el, const int xyz[3],
                          RawMesh& m, bool& have_faces, const std::string& name) {
  const long long nv = vertex_el->count;
  PlyFaceSink sink{m};
  const size_t body = h.body;
  const PlyFormat format = h.format;
  BinaryCursor cur(data, body, format == PlyFormat::BE, name);
  std::vector<int> list;
  for (auto& e : h.elements) {
    const auto [is_vertex, is_face, is_strip, idx_prop] = ply_role(e, vertex_el, name, have_faces);
    const bool fixed = std::none_of(e.props.begin(), e.props.end(), [](auto& p) { return p.is_list(); });
    const size_t stride = e.min_bytes();
    if (is_vertex) m.points.resize(static_cast<size_t>(e.count));
    if (!is_vertex && !is_face && !is_strip && fixed) {  // unknown element of fixed size: skip at once
      cur.need(stride * static_cast<size_t>(e.count), ("element " + e.name).c_str());
      cur.skip(stride * static_cast<size_t>(e.count));
      continue;
    }
    for (long long r = 0; r < e.count; ++r) {
      const size_t entry_start = cur.pos();
      if (is_vertex && fixed) cur.need(stride, "vertex");
      Vec3d p(0, 0, 0);
      for (size_t i = 0; i < e.props.size(); ++i) {
        const auto& pr = e.props[i];
        if (pr.is_list()) {
          cur.need(ply_size(pr.count_type), "list count");
          long long n = cur.read_int(pr.count_type);
          if (n < 0 || n > kMaxCount) fail_at_byte(name, "bad list count " + std::to_string(n), cur.pos());
          const size_t isz = ply_size(pr.type);
          cur.need(isz * static_cast<size_t>(n), "list");
          if (static_cast<int>(i) == idx_prop) {
            list.resize(static_cast<size_t>(n));
            for (long long j = 0; j < n; ++j) {
              const size_t at = cur.pos();
              long long v = cur.read_int(pr.type);
              if ((v < 0 && !(is_strip && v == -1)) || v >= nv)
                fail_at_byte(name, "vertex index " + std::to_string(v) + " out of range (" + std::to_string(nv) +
                                       " vertices)", at);
              list[static_cast<size_t>(j)] = static_cast<int>(v);
            }
            if (is_face && n < 3)
              fail_at_byte(name, "face with " + std::to_string(n) + " vertices (need at least 3)", entry_start);
          } else {
            cur.skip(isz * static_cast<size_t>(n));
          }
        } else {
          const size_t sz = ply_size(pr.type);
          if (!is_vertex || !fixed) cur.need(sz, "property");
          if (is_vertex && (static_cast<int>(i) == xyz[0] || static_cast<int>(i) == xyz[1] ||
                            static_cast<int>(i) == xyz[2])) {
            double v = cur.read_double(pr.type);
            for (int k = 0; k < 3; ++k)
              if (xyz[k] == static_cast<int>(i)) p[k] = v;
          } else {
            cur.skip(sz);
          }
        }
      }
      if (is_vertex) {
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
          fail_at_byte(name, "non-finite coordinate (NaN or Inf) in vertex " + std::to_string(r), entry_start);
        m.points[static_cast<size_t>(r)] = p;
      } else if (is_face) {
        sink.emit_face(std::vector<int>(list), 0);
      } else if (is_strip) {
        sink.emit_strip(list, 0);
      }
    }
  }
}

RawMesh read_ply(const std::string& data, const std::string& name) {
  RawMesh m;
  m.source = name;
  const PlyHeader header = read_ply_header(data, name);
  check_ply_counts(header, data.size() - header.body, name);
  int xyz[3] = {-1, -1, -1};
  const PlyElement* vertex_el = &ply_vertex_element(header, xyz, name);
  bool have_faces = false;
  if (header.format == PlyFormat::Ascii) read_ply_ascii_body(data, header, vertex_el, xyz, m, have_faces, name);
  else read_ply_binary_body(data, header, vertex_el, xyz, m, have_faces, name);
  if (!have_faces) fail(name, 0, "PLY without a face or tristrips element");
  require_faces(m);
  return m;
}

// ------------------------------------------------------------------------------------------------
// STL
// ------------------------------------------------------------------------------------------------

/// Welds bit-identical corner positions (STL has no indices); first appearance defines the order.
class Welder {
 public:
  explicit Welder(RawMesh& m) : m_(m) {}
  int index(const Vec3d& p) {
    Key k;
    for (int i = 0; i < 3; ++i) {
      double d = p[i] == 0.0 ? 0.0 : p[i];  // -0 and +0 are the same position
      std::memcpy(&k[static_cast<size_t>(i)], &d, sizeof d);
    }
    auto [it, inserted] = map_.try_emplace(k, static_cast<int>(m_.points.size()));
    if (inserted) m_.points.push_back(p);
    return it->second;
  }
  void reserve(size_t n) { map_.reserve(n); }

 private:
  using Key = std::array<uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      uint64_t h = 1469598103934665603ull;
      for (uint64_t v : k) h = (h ^ v) * 1099511628211ull ^ (v >> 29);
      return static_cast<size_t>(h);
    }
  };
  RawMesh& m_;
  std::unordered_map<Key, int, Hash> map_;
};

RawMesh read_stl_binary(const std::string& data, const std::string& name) {
  RawMesh m;
  m.source = name;
  uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  if (n == 0) fail(name, 0, "no faces (binary STL with 0 triangles)");
  Welder w(m);
  w.reserve(static_cast<size_t>(n) / 2 + 3);
  m.faces.reserve(n);
  m.face_lines.assign(n, 0);
  const char* d = data.data() + 84;
  for (uint32_t t = 0; t < n; ++t, d += 50) {
    std::vector<int> f(3);
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      std::memcpy(xyz, d + 12 + 12 * c, 12);
      Vec3d p(xyz[0], xyz[1], xyz[2]);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        fail_at_byte(name, "non-finite coordinate (NaN or Inf) in triangle " + std::to_string(t),
                     static_cast<size_t>(d - data.data()) + 12 + 12 * static_cast<size_t>(c));
      f[static_cast<size_t>(c)] = w.index(p);
    }
    m.faces.push_back(std::move(f));
  }
  return m;
}

RawMesh read_stl_ascii(const std::string& data, const std::string& name) {
  RawMesh m;
  m.source = name;
  Welder w(m);
  Lines lines(data, name);
  std::string_view line;
  std::vector<std::string_view> tok;
  enum class St { Start, Solid, Facet, Loop, EndLoop } st = St::Start;
  std::vector<int> f;
  long facet_line = 0;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    const long ln = lines.line();
    const std::string_view kw = tok[0];
    auto expect = [&](const char* what) { fail(name, ln, std::string("expected ") + what + ", got " + quote(kw)); };
    switch (st) {
      case St::Start:
        if (kw != "solid") expect("'solid'");
        st = St::Solid;
        break;
      case St::Solid:
        if (kw == "endsolid") st = St::Start;
        else if (kw == "facet") {
          if (tok.size() != 5 || tok[1] != "normal") fail(name, ln, "expected 'facet normal NX NY NZ'");
          for (int k = 0; k < 3; ++k) {
            double d;
            if (!parse_double(tok[2 + k], d)) fail(name, ln, "bad normal value " + quote(tok[2 + k]));
          }
          st = St::Facet;
          facet_line = ln;
        } else expect("'facet' or 'endsolid'");
        break;
      case St::Facet:
        if (kw != "outer" || tok.size() != 2 || tok[1] != "loop") expect("'outer loop'");
        f.clear();
        st = St::Loop;
        break;
      case St::Loop:
        if (kw == "vertex") {
          if (tok.size() != 4) fail(name, ln, "expected 'vertex X Y Z'");
          Vec3d p;
          for (int k = 0; k < 3; ++k)
            if (!parse_double(tok[1 + k], p[k])) fail(name, ln, "bad vertex coordinate " + quote(tok[1 + k]));
          check_finite(name, ln, p);
          f.push_back(w.index(p));
        } else if (kw == "endloop") {
          if (f.size() < 3)
            fail(name, ln, "facet with " + std::to_string(f.size()) + " vertices (need at least 3)");
          m.faces.push_back(f);
          m.face_lines.push_back(facet_line);
          st = St::EndLoop;
        } else expect("'vertex' or 'endloop'");
        break;
      case St::EndLoop:
        if (kw != "endfacet") expect("'endfacet'");
        st = St::Solid;
        break;
    }
  }
  if (st != St::Start && st != St::Solid) fail(name, lines.line(), "unexpected end of file inside a facet");
  if (m.faces.empty()) fail(name, 0, "no faces (ascii STL without facets)");
  return m;
}

RawMesh read_stl(const std::string& data, const std::string& name) {
  if (data.size() >= 84) {
    uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (84 + 50 * static_cast<uint64_t>(n) == data.size()) return read_stl_binary(data, name);
  }
  // Not the exact binary size: ascii if it starts with "solid" (binary files may start so too, but
  // then their size matched above).
  size_t i = 0;
  while (i < data.size() && (is_space(data[i]) || data[i] == '\n')) ++i;
  if (data.compare(i, 5, "solid") == 0 && std::memchr(data.data(), '\0', std::min<size_t>(data.size(), 4096)) == nullptr)
    return read_stl_ascii(data, name);
  if (data.size() < 84) fail_at_byte(name, "truncated binary STL: shorter than the 84-byte header", data.size());
  uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  fail_at_byte(name,
               "binary STL declares " + std::to_string(n) + " triangles (" +
                   std::to_string(84 + 50 * static_cast<uint64_t>(n)) + " bytes) but the file has " +
                   std::to_string(data.size()) + " bytes",
               data.size());
}

}  // namespace

MeshFormat format_from_extension(const std::filesystem::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".stl") return MeshFormat::Stl;
  if (ext == ".gltf" || ext == ".glb") return MeshFormat::Gltf;
  return MeshFormat::Unknown;
}

RawMesh read_raw_mesh(const std::filesystem::path& path) {
  const std::string name = path.string();
  MeshFormat fmt = format_from_extension(path);
  if (fmt == MeshFormat::Gltf) fail(name, 0, "glTF input is not read by the mesh readers (use OBJ, OFF, PLY or STL)");
  const std::string data = load_file(path, name);
  if (fmt == MeshFormat::Unknown) {  // sniff the content
    std::string_view head(data.data(), std::min<size_t>(data.size(), 64));
    std::string_view t = trim(head);
    if (t.rfind("ply", 0) == 0) fmt = MeshFormat::Ply;
    else if (t.find("OFF") != std::string_view::npos && t.find("OFF") < 6) fmt = MeshFormat::Off;
    else if (t.rfind("solid", 0) == 0) fmt = MeshFormat::Stl;
    else fail(name, 0, "unknown mesh format (expected a .obj, .off, .ply or .stl file)");
  }
  switch (fmt) {
    case MeshFormat::Obj: return read_obj(data, name);
    case MeshFormat::Off: return read_off(data, name);
    case MeshFormat::Ply: return read_ply(data, name);
    case MeshFormat::Stl: return read_stl(data, name);
    default: fail(name, 0, "unknown mesh format");
  }
}

}  // namespace qc
