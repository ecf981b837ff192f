#include "animkit/io/c3d.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/text.h"

namespace animkit {
namespace {

// Byte reader for one processor format, with every read bounds-checked.
class Bytes {
 public:
  Bytes(const unsigned char* p, size_t n, const std::string& name) : p_(p), n_(n), name_(name) {}
  void set_processor(char c) { proc_ = c; }
  char processor() const { return proc_; }
  size_t size() const { return n_; }

  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw InputError(name_, "byte " + std::to_string(at), what);
  }
  void need(size_t at, size_t len, const char* what) const {
    if (at > n_ || len > n_ - at)
      fail(at, std::string("truncated: ") + what + " needs " + std::to_string(len) + " bytes, the file ends at byte " +
                   std::to_string(n_));
  }
  uint8_t u8(size_t at) const {
    need(at, 1, "a byte");
    return p_[at];
  }
  int8_t i8(size_t at) const { return static_cast<int8_t>(u8(at)); }
  uint16_t u16(size_t at) const {
    need(at, 2, "a 16-bit word");
    return proc_ == 'M' ? static_cast<uint16_t>(p_[at] << 8 | p_[at + 1])
                        : static_cast<uint16_t>(p_[at] | p_[at + 1] << 8);
  }
  int16_t i16(size_t at) const { return static_cast<int16_t>(u16(at)); }
  float f32(size_t at) const {
    need(at, 4, "a float");
    const unsigned char* b = p_ + at;
    uint32_t bits;
    if (proc_ == 'M') {
      bits = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 | b[3];
    } else if (proc_ == 'D') {
      // VAX F-float: 16-bit words swapped relative to IEEE, exponent bias 128 instead of 127
      // and the binary point one place over: IEEE(bytes 2,3,0,1) / 4.
      bits = uint32_t(b[1]) << 24 | uint32_t(b[0]) << 16 | uint32_t(b[3]) << 8 | b[2];
      float f;
      std::memcpy(&f, &bits, 4);
      return f / 4.0f;
    } else {
      bits = uint32_t(b[3]) << 24 | uint32_t(b[2]) << 16 | uint32_t(b[1]) << 8 | b[0];
    }
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  std::string chars(size_t at, size_t len) const {
    need(at, len, "a string");
    return std::string(reinterpret_cast<const char*>(p_ + at), len);
  }

 private:
  const unsigned char* p_;
  size_t n_;
  std::string name_;
  char proc_ = 'I';
};

std::string upper_trim(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

void read_parameters(const Bytes& b, size_t start, C3dFile& c, LegacyTextReport& legacy) {
  // Parameter section header: byte 2 = number of blocks, byte 3 = processor (83 + type).
  const uint8_t blocks = b.u8(start + 2);
  const size_t end = std::min(b.size(), start + static_cast<size_t>(std::max<int>(blocks, 1)) * 512);
  std::map<int, std::string> group_names;
  struct Pending {
    int group;
    std::string name;
    C3dParameter p;
  };
  std::vector<Pending> params;
  size_t at = start + 4, kept = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    if (at + 2 > end) break;
    const int name_len = std::abs(b.i8(at));
    const int group = b.i8(at + 1);
    if (name_len == 0 || group == 0) break;  // end of the parameter records
    const std::string name = legacy(upper_trim(b.chars(at + 2, name_len)), "byte " + std::to_string(at + 2));
    const size_t offset_at = at + 2 + name_len;
    const int next = b.i16(offset_at);  // bytes from offset_at to the next record; 0 = last
    if (group < 0) {
      group_names[-group] = name;
    } else {
      C3dParameter p;
      size_t q = offset_at + 2;
      p.type = b.i8(q);
      const int ndim = b.u8(q + 1);
      size_t count = 1;
      const int esize = std::abs(p.type);
      if (esize != 1 && esize != 2 && esize != 4)
        b.fail(offset_at + 2, "parameter " + name + " has unknown data type " + std::to_string(p.type));
      for (int d = 0; d < ndim; ++d) {
        p.dimensions.push_back(b.u8(q + 2 + d));
        // The data lies inside the file: the product of the dimensions cannot pass its size
        // (checked at every step, so it cannot wrap either).
        if (__builtin_mul_overflow(count, static_cast<size_t>(p.dimensions.back()), &count) || count > b.size())
          b.fail(q + 2 + d, "parameter " + name + "'s dimensions ask for more data than the file holds");
      }
      q += 2 + ndim;
      // Some writers understate the section's block count, so the data may run past it, never
      // past the file.
      if (q > b.size() || count * esize > b.size() - q)
        b.fail(q, "parameter " + name + "'s " + std::to_string(count * esize) +
                      " bytes of data run past the end of the file (byte " + std::to_string(b.size()) + ")");
      // Records overlap only through a corrupt `next`; what is kept stays a small multiple of
      // the file's size whatever the records claim.
      kept += count * esize;
      if (kept > 2 * (b.size() - start) + 65536)
        b.fail(q, "parameter records overlap (their data adds up to more than the file holds)");
      if (p.type == -1) {
        const std::string where = "byte " + std::to_string(q);
        if (ndim <= 1)
          p.strings.push_back(legacy(trim(b.chars(q, count)), where));
        else {
          const size_t len = p.dimensions[0], n = count / std::max<size_t>(1, len);
          for (size_t i = 0; i < n; ++i)
            p.strings.push_back(legacy(trim(b.chars(q + i * len, len)), "byte " + std::to_string(q + i * len)));
        }
      } else {
        p.numbers.reserve(count);
        for (size_t i = 0; i < count; ++i) {
          const size_t e = q + i * esize;
          p.numbers.push_back(p.type == 1 ? static_cast<double>(b.i8(e)) : p.type == 2 ? b.i16(e) : b.f32(e));
        }
      }
      params.push_back({group, name, std::move(p)});
    }
    if (next <= 0) break;
    at = offset_at + static_cast<size_t>(next);
  }
  for (auto& pp : params) {
    auto g = group_names.find(pp.group);
    c.parameters[(g == group_names.end() ? "GROUP" + std::to_string(pp.group) : g->second) + ":" + pp.name] =
        std::move(pp.p);
  }
}

}  // namespace

const C3dParameter* C3dFile::parameter(const std::string& key) const {
  auto it = parameters.find(key);
  return it == parameters.end() ? nullptr : &it->second;
}

C3dFile parse_c3d(const unsigned char* bytes, size_t size, const std::string& name) {
  Bytes b(bytes, size, name);
  C3dFile c;
  if (size < 512) b.fail(0, "truncated: a C3D header is 512 bytes, the file has " + std::to_string(size));
  const uint8_t param_block = b.u8(0);
  if (b.u8(1) != 0x50) b.fail(1, "not a C3D file (byte 1 is " + std::to_string(b.u8(1)) + ", expected 80)");
  if (param_block < 2) b.fail(0, "parameter section block " + std::to_string(param_block) + " must be 2 or more");
  const size_t pstart = (static_cast<size_t>(param_block) - 1) * 512;
  b.need(pstart, 4, "the parameter section header");
  const uint8_t proc = b.u8(pstart + 3);
  if (proc == 84)
    c.processor = 'I';
  else if (proc == 85)
    c.processor = 'D';
  else if (proc == 86)
    c.processor = 'M';
  else
    b.fail(pstart + 3, "unknown processor type " + std::to_string(proc) + " (84 Intel, 85 DEC, 86 MIPS)");
  b.set_processor(c.processor);

  // Header words (1-based word n at byte 2(n-1)).
  c.point_count = b.u16(2);
  c.analog_per_frame = b.u16(4);
  c.first_frame = b.u16(6);
  c.last_frame = b.u16(8);
  c.scale = b.f32(12);
  c.data_start_block = b.u16(16);
  c.rate = b.f32(20);
  LegacyTextReport legacy(name);
  read_parameters(b, pstart, c, legacy);

  // Parameters override the header where they are more precise (frame counts > 65535, labels).
  // POINT:USED is an int16 that writers use as unsigned (up to 65535 points).
  if (const C3dParameter* p = c.parameter("POINT:USED"); p && !p->numbers.empty() && p->type == 2)
    c.point_count = static_cast<int>(static_cast<uint16_t>(static_cast<int16_t>(p->numbers[0])));
  if (const C3dParameter* p = c.parameter("POINT:SCALE");
      p && !p->numbers.empty() && std::isfinite(p->numbers[0]) && p->numbers[0] != 0)
    c.scale = p->numbers[0];
  if (const C3dParameter* p = c.parameter("POINT:RATE"); p && !p->numbers.empty() && p->numbers[0] > 0)
    c.rate = p->numbers[0];
  // POINT:DATA_START is not used: the header word says the same in sane files, and some
  // writers leave the parameter 0 (ezc3d's read_NOTworking2.c3d).
  if (!(c.rate > 0) || !std::isfinite(c.rate)) b.fail(20, "frame rate " + std::to_string(c.rate) + " is not positive");
  if (c.data_start_block < 1)
    b.fail(16, "point data block " + std::to_string(c.data_start_block) + " is not a block number");
  int frames = c.last_frame - c.first_frame + 1;
  if (const C3dParameter* p = c.parameter("POINT:FRAMES"); p && !p->numbers.empty() && p->numbers[0] > 0) {
    // POINT:FRAMES as int16 wraps above 32767; as float it holds the true count.
    double pf = p->numbers[0];
    if (p->type == 2 && pf < 0) pf += 65536;
    if (pf > 1e8) b.fail(8, "POINT:FRAMES " + std::to_string(pf) + " is implausibly large");
    if (frames <= 0 || (p->type == 4 && pf > frames)) frames = static_cast<int>(pf);
  }
  if (frames < 0)
    b.fail(6, "last frame " + std::to_string(c.last_frame) + " precedes first frame " + std::to_string(c.first_frame));

  MarkerTrajectories& m = c.markers;
  m.rate = c.rate;
  m.first_frame = c.first_frame;
  // Labels: POINT:LABELS, then LABELS2, LABELS3... for files with more than 255 points.
  std::vector<std::string> labels;
  for (int k = 1; k < 100; ++k) {
    const C3dParameter* p = c.parameter(k == 1 ? "POINT:LABELS" : "POINT:LABELS" + std::to_string(k));
    if (!p) break;
    labels.insert(labels.end(), p->strings.begin(), p->strings.end());
  }
  for (int i = 0; i < c.point_count; ++i)
    m.names.push_back(i < static_cast<int>(labels.size()) && !labels[i].empty() ? labels[i]
                                                                                : "M" + std::to_string(i + 1));
  double unit = 0.001;  // C3D's customary millimetres
  m.source_units = "mm";
  if (const C3dParameter* p = c.parameter("POINT:UNITS"); p && !p->strings.empty() && !p->strings[0].empty()) {
    m.source_units = p->strings[0];
    unit = metres_per_unit(p->strings[0]);
    if (unit == 0) {
      warn(name + ": POINT:UNITS \"" + p->strings[0] + "\" is not a unit animkit knows; assuming millimetres");
      unit = 0.001;
    }
  }
  auto screen = [&](const char* key) -> std::string {
    const C3dParameter* p = c.parameter(key);
    return p && !p->strings.empty() ? upper_trim(p->strings[0]) : "";
  };
  const std::string ys = screen("POINT:Y_SCREEN");
  if (ys == "+Z" || ys == "-Z")
    m.up_axis = 'z';
  else if (ys == "+Y" || ys == "-Y")
    m.up_axis = 'y';

  // Point data: frames × (points × 4 values + analog values), float or int16.
  const bool is_float = c.scale < 0;
  const size_t vsize = is_float ? 4 : 2;
  const size_t frame_bytes = (static_cast<size_t>(c.point_count) * 4 + c.analog_per_frame) * vsize;
  const size_t data_at = (static_cast<size_t>(c.data_start_block) - 1) * 512;
  if (data_at > size)
    b.fail(16, "point data starts at byte " + std::to_string(data_at) + ", past the end of the file (" +
                   std::to_string(size) + " bytes)");
  if (c.point_count > 0 && frame_bytes > 0) {
    const size_t present = (size - data_at) / frame_bytes;
    if (static_cast<size_t>(frames) > present) {
      warn(name + ": header declares " + std::to_string(frames) + " frames, the file holds " + std::to_string(present) +
           " (truncated?); reading those");
      frames = static_cast<int>(present);
    }
  } else if (c.point_count == 0) {
    // No points: the frames hold no marker data; a declared count alone makes no frames (it
    // would otherwise cost memory per frame for nothing the file holds).
    frames =
        frame_bytes > 0 ? static_cast<int>(std::min<size_t>(std::max(frames, 0), (size - data_at) / frame_bytes)) : 0;
  }
  const double s = std::abs(c.scale);
  m.positions.setConstant(frames, 3 * c.point_count, std::numeric_limits<double>::quiet_NaN());
  m.valid.setConstant(frames, c.point_count, false);
  double magnitude = 0;
  for (int f = 0; f < frames && c.point_count > 0; ++f) {
    const size_t fa = data_at + static_cast<size_t>(f) * frame_bytes;
    for (int i = 0; i < c.point_count; ++i) {
      const size_t pa = fa + static_cast<size_t>(i) * 4 * vsize;
      double x, y, z, r;
      if (is_float) {
        x = b.f32(pa);
        y = b.f32(pa + 4);
        z = b.f32(pa + 8);
        r = b.f32(pa + 12);
      } else {
        x = b.i16(pa) * s;
        y = b.i16(pa + 2) * s;
        z = b.i16(pa + 4) * s;
        r = b.i16(pa + 6);
      }
      // Invalid: negative residual word, all-zero coordinates, or non-finite values.
      const bool ok =
          r >= 0 && !(x == 0 && y == 0 && z == 0) && std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
      if (!ok) continue;
      m.valid(f, i) = true;
      m.positions(f, 3 * i) = x * unit;
      m.positions(f, 3 * i + 1) = y * unit;
      m.positions(f, 3 * i + 2) = z * unit;
      magnitude = std::max({magnitude, std::abs(x), std::abs(y), std::abs(z)});
    }
  }
  // A capture volume is metres across: millimetre data labelled metres shows as kilometres.
  if (unit >= 1.0 && magnitude > 100)
    warn(name + ": POINT:UNITS says \"" + m.source_units + "\" but coordinates reach " + std::to_string(magnitude) +
         " (millimetres labelled metres?)");
  return c;
}

C3dFile load_c3d(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_c3d(bytes.data(), bytes.size(), path);
}

}  // namespace animkit
