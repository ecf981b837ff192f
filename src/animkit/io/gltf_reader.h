#pragma once
// Bounds-checked decoding of a glTF's accessors (private to io): every index, offset, stride and
// count checked against what the file holds, normalised integers as glTF 2.0 §3.11 says, and
// the decoded data bounded by a multiple of the bytes read.
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "animkit/core/error.h"
#include "animkit/core/limits.h"
#include "animkit/deform/mesh_data.h"
#include "animkit/io/gltf_container.h"

namespace animkit::detail {

using tinygltf::Model;

inline int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

inline int component_size(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// Decodes one component to float; normalised integers as glTF 2.0 §3.11 says.
inline double decode(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0;
}

// glTF stores floats: a JSON number beyond float's range would become infinite.
inline bool fits_float(double v) { return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max(); }

// An upper bound on decoded elements, so that a corrupt count cannot ask for gigabytes.
constexpr size_t kMaxElements = size_t(1) << 27;

class Reader {
 public:
  // `bytes_read`: the file and its external buffers; the decoded data may be at most a fixed
  // multiple of it (accessors can share bytes, so a small file could otherwise ask for gigabytes).
  Reader(const Model& m, std::string file, size_t bytes_read)
      : m_(m), file_(std::move(file)), budget_(limits::kDecodeAllowance + limits::kDecodeMultiple * bytes_read) {}
  const std::string& file() const { return file_; }

  void charge(size_t bytes, const std::string& where) const {
    if (bytes > budget_ - used_)
      fail(where, "decoding it would bring the accessors' data to more than " + std::to_string(budget_ >> 20) +
                      " MiB, " + std::to_string(limits::kDecodeMultiple) +
                      " times the bytes read (accessors reused too often?)");
    used_ += bytes;
  }

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(file_, where, what);
  }

  const tinygltf::Accessor& accessor(int i, const std::string& user) const {
    if (i < 0 || static_cast<size_t>(i) >= m_.accessors.size())
      fail(user, "accessor index " + std::to_string(i) + " out of range (the file has " +
                     std::to_string(m_.accessors.size()) + ")");
    return m_.accessors[i];
  }

  // Points into a buffer view for `count` elements of `elem_size` bytes at `stride`, after
  // checking that every byte lies inside the view and the view inside its buffer.
  const unsigned char* view_data(int view_index, size_t offset, size_t count, size_t elem_size, size_t* stride,
                                 const std::string& where) const {
    if (view_index < 0 || static_cast<size_t>(view_index) >= m_.bufferViews.size())
      fail(where, "bufferView " + std::to_string(view_index) + " out of range");
    const tinygltf::BufferView& bv = m_.bufferViews[view_index];
    const std::string vwhere = idx("bufferViews", view_index);
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_.buffers.size())
      fail(vwhere, "buffer " + std::to_string(bv.buffer) + " out of range");
    const auto& data = m_.buffers[bv.buffer].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      fail(vwhere, "byte range " + std::to_string(bv.byteOffset) + "+" + std::to_string(bv.byteLength) +
                       " exceeds buffer " + std::to_string(bv.buffer) + " of " + std::to_string(data.size()) +
                       " bytes");
    size_t s = bv.byteStride ? bv.byteStride : elem_size;
    if (s < elem_size)
      fail(vwhere,
           "byteStride " + std::to_string(s) + " is smaller than an element (" + std::to_string(elem_size) + " bytes)");
    *stride = s;
    // offset + (count - 1) · stride + element ≤ byteLength, in arithmetic that cannot wrap.
    if (offset > bv.byteLength)
      fail(where, "byteOffset " + std::to_string(offset) + " lies beyond bufferView " + std::to_string(view_index) +
                      " (" + std::to_string(bv.byteLength) + " bytes)");
    if (count > 0) {
      size_t span = 0, last = 0;
      if (__builtin_mul_overflow(count - 1, s, &span) || __builtin_add_overflow(span, elem_size, &last) ||
          __builtin_add_overflow(last, offset, &last) || last > bv.byteLength)
        fail(where, std::to_string(count) + " elements of " + std::to_string(elem_size) + " bytes (stride " +
                        std::to_string(s) + ") from byte " + std::to_string(offset) + " do not fit in bufferView " +
                        std::to_string(view_index) + " (" + std::to_string(bv.byteLength) + " bytes)");
    }
    return data.data() + bv.byteOffset + offset;
  }

  // Decodes an accessor to doubles, count × components, sparse substitution applied.
  std::vector<double> read(int ai, const std::string& user, int want_components = 0) const {
    const tinygltf::Accessor& a = accessor(ai, user);
    const std::string where = idx("accessors", ai);
    const int nc = component_count(a.type);
    const int cs = component_size(a.componentType);
    if (nc == 0) fail(where, "unknown accessor type " + std::to_string(a.type));
    if (cs == 0) fail(where, "unknown componentType " + std::to_string(a.componentType));
    if (want_components && nc != want_components)
      fail(where, "has " + std::to_string(nc) + " components per element, " + user + " needs " +
                      std::to_string(want_components));
    if (a.count > kMaxElements) fail(where, "count " + std::to_string(a.count) + " is implausibly large");
    const size_t elem = static_cast<size_t>(nc) * cs;
    // Every bound is checked before anything is allocated.
    size_t stride = 0;
    const unsigned char* p =
        a.bufferView >= 0 ? view_data(a.bufferView, a.byteOffset, a.count, elem, &stride, where) : nullptr;
    if (a.bufferView < 0 && a.byteOffset != 0) fail(where + ".byteOffset", "is given without a bufferView");
    charge(a.count * nc * sizeof(double), where);
    std::vector<double> out(a.count * nc, 0.0);
    if (p) {
      for (size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < nc; ++c) out[i * nc + c] = decode(p + i * stride + c * cs, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
      const auto& sp = a.sparse;
      const std::string swhere = where + ".sparse";
      if (sp.count < 0 || static_cast<size_t>(sp.count) > a.count)
        fail(swhere, "count " + std::to_string(sp.count) + " exceeds the accessor's count");
      const int ics = component_size(sp.indices.componentType);
      if (ics == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
          sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT)
        fail(swhere + ".indices", "componentType must be an unsigned integer type");
      size_t istride = 0, vstride = 0;
      if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) fail(swhere, "byteOffset must not be negative");
      const unsigned char* ip = view_data(sp.indices.bufferView, std::max(0, sp.indices.byteOffset), sp.count, ics,
                                          &istride, swhere + ".indices");
      const unsigned char* vp = view_data(sp.values.bufferView, std::max(0, sp.values.byteOffset), sp.count, elem,
                                          &vstride, swhere + ".values");
      istride = ics;  // sparse indices and values are tightly packed
      vstride = elem;
      for (int k = 0; k < sp.count; ++k) {
        const double di = decode(ip + k * istride, sp.indices.componentType, false);
        const size_t i = static_cast<size_t>(di);
        if (i >= a.count)
          fail(swhere + ".indices", "index " + std::to_string(i) + " at position " + std::to_string(k) +
                                        " is outside the accessor (count " + std::to_string(a.count) + ")");
        for (int c = 0; c < nc; ++c) out[i * nc + c] = decode(vp + k * vstride + c * cs, a.componentType, a.normalized);
      }
    }
    return out;
  }

  size_t count(int ai, const std::string& user) const { return accessor(ai, user).count; }

  std::vector<float> read_floats(int ai, const std::string& user, int want_components = 0, bool finite = true) const {
    std::vector<double> d = read(ai, user, want_components);
    std::vector<float> f(d.size());
    for (size_t i = 0; i < d.size(); ++i) {
      if (finite && !std::isfinite(d[i]))
        fail(idx("accessors", ai),
             "element " + std::to_string(i / std::max(1, want_components)) + " is not finite (used by " + user + ")");
      f[i] = static_cast<float>(d[i]);
    }
    return f;
  }

  Points read_points(int ai, const std::string& user) const {
    std::vector<float> f = read_floats(ai, user, 3);
    Points p(f.size() / 3, 3);
    std::copy(f.begin(), f.end(), p.data());
    return p;
  }

 private:
  const Model& m_;
  std::string file_;
  size_t budget_;
  mutable size_t used_ = 0;
};

}  // namespace animkit::detail
