#include "animkit/io/obj.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/core/file_io.h"

namespace animkit {

void save_posed_obj(const Scene& scene, const PosedScene& posed, const std::string& path) {
  write_file_atomic(path, [&](std::ostream& out) {
    out << "# animkit posed geometry from " << scene.source << "\n";
    size_t base = 1;  // OBJ indices are 1-based and global to the file
    char line[128];
    for (const PosedMesh& pm : posed.meshes) {
      const Mesh& mesh = scene.meshes[pm.mesh];
      const std::string& nn = scene.nodes[pm.node].name;
      out << "o node" << pm.node << "_" << (nn.empty() ? (mesh.name.empty() ? "mesh" : mesh.name) : nn) << "\n";
      for (size_t pi = 0; pi < pm.primitives.size(); ++pi) {
        const PosedPrimitive& pp = pm.primitives[pi];
        const Primitive& src = mesh.primitives[pi];
        const bool normals = pp.normals.rows() == pp.positions.rows() && pp.normals.rows() > 0;
        if (!pp.positions.allFinite() || !pp.normals.allFinite())
          throw InputError(path, "o node" + std::to_string(pm.node),
                           "the posed geometry is not finite (the input's numbers overflow); nothing was written");
        for (Eigen::Index v = 0; v < pp.positions.rows(); ++v) {
          std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", pp.positions(v, 0), pp.positions(v, 1),
                        pp.positions(v, 2));
          out << line;
        }
        if (normals)
          for (Eigen::Index v = 0; v < pp.normals.rows(); ++v) {
            std::snprintf(line, sizeof line, "vn %.6g %.6g %.6g\n", pp.normals(v, 0), pp.normals(v, 1),
                          pp.normals(v, 2));
            out << line;
          }
        for (size_t t = 0; t + 2 < src.indices.size(); t += 3) {
          const size_t a = base + src.indices[t], b = base + src.indices[t + 1], c = base + src.indices[t + 2];
          if (normals)
            std::snprintf(line, sizeof line, "f %zu//%zu %zu//%zu %zu//%zu\n", a, a, b, b, c, c);
          else
            std::snprintf(line, sizeof line, "f %zu %zu %zu\n", a, b, c);
          out << line;
        }
        base += pp.positions.rows();
      }
    }
  });
}

}  // namespace animkit

// ---------------------------------------------------------------------------------------------
// Reading.

namespace animkit {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The next whitespace-separated token of `line` from `at` (empty at the end).
std::string_view next_token(std::string_view line, size_t& at) {
  while (at < line.size() && is_space(line[at])) ++at;
  const size_t b = at;
  while (at < line.size() && !is_space(line[at])) ++at;
  return line.substr(b, at - b);
}

}  // namespace

ObjMesh parse_obj(const char* data, size_t size, const std::string& name) {
  ObjMesh mesh;
  std::vector<double> xyz;
  std::string_view text(data, size);
  size_t pos = 0;
  int line_no = 0;
  bool warned = false;
  std::vector<int64_t> face;
  auto fail = [&](const std::string& what) -> void { throw InputError(name, "line " + std::to_string(line_no), what); };
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    // A trailing backslash continues a statement on the next line.
    std::string joined;
    while (!line.empty() &&
           (line.back() == '\\' || (line.size() > 1 && line.back() == '\r' && line[line.size() - 2] == '\\'))) {
      joined.append(line.substr(0, line.find_last_of('\\')));
      joined.push_back(' ');
      if (pos >= text.size()) {
        line = {};
        break;
      }
      eol = text.find('\n', pos);
      if (eol == std::string_view::npos) eol = text.size();
      line = text.substr(pos, eol - pos);
      pos = eol + 1;
      ++line_no;
    }
    if (!joined.empty()) {
      joined.append(line);
      line = joined;
    }
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    size_t at = 0;
    const std::string_view key = next_token(line, at);
    if (key.empty()) continue;
    if (key == "v") {
      for (int c = 0; c < 3; ++c) {
        const std::string_view t = next_token(line, at);
        if (t.empty()) fail("a vertex needs 3 coordinates");
        double v;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
        if (r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
          fail(quoted_token(t, 40) + " is not a finite number");
        if (std::abs(v) > 3.4028234663852886e38)
          fail(quoted_token(t, 40) + " is beyond single precision (animkit's limit for coordinates)");
        xyz.push_back(v);
      }
      // An optional w (and vertex colours some tools append) are ignored.
    } else if (key == "f") {
      face.clear();
      const int64_t nv = static_cast<int64_t>(xyz.size() / 3);
      for (std::string_view t = next_token(line, at); !t.empty(); t = next_token(line, at)) {
        const std::string_view ref = t.substr(0, t.find('/'));
        int64_t i = 0;
        const auto r = std::from_chars(ref.data(), ref.data() + ref.size(), i);
        if (ref.empty() || r.ec != std::errc() || r.ptr != ref.data() + ref.size() || i == 0)
          fail(quoted_token(t, 40) + " is not a vertex reference (1-based, or negative to count back)");
        const int64_t idx = i > 0 ? i - 1 : nv + i;
        if (idx < 0 || idx >= nv)
          fail("vertex " + std::to_string(i) + " does not exist (" + std::to_string(nv) + " vertices so far)");
        face.push_back(idx);
      }
      if (face.size() < 3) fail("a face needs at least 3 vertices");
      for (size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.push_back(static_cast<uint32_t>(face[0]));
        mesh.triangles.push_back(static_cast<uint32_t>(face[k]));
        mesh.triangles.push_back(static_cast<uint32_t>(face[k + 1]));
        mesh.triangle_lines.push_back(line_no);
      }
    } else if (key == "vn" || key == "vt" || key == "vp" || key == "o" || key == "g" || key == "s" || key == "usemtl" ||
               key == "mtllib" || key == "l" || key == "p") {
      continue;
    } else if (!warned) {
      warned = true;
      warn(name + ": line " + std::to_string(line_no) + ": skipped the unsupported OBJ statement " + quoted_token(key, 40) +
           " (and any others)");
    }
  }
  mesh.positions.resize(static_cast<Eigen::Index>(xyz.size() / 3), 3);
  if (!xyz.empty()) std::copy(xyz.begin(), xyz.end(), mesh.positions.data());
  return mesh;
}

ObjMesh load_obj(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_obj(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

void save_obj(const ObjMesh& mesh, const std::string& path, const std::string& name) {
  write_file_atomic(path, [&](std::ostream& out) {
    out << "# animkit\no " << name << "\n";
    char line[128];
    for (Eigen::Index v = 0; v < mesh.positions.rows(); ++v) {
      if (!mesh.positions.row(v).allFinite())
        throw InputError(path, "vertex " + std::to_string(v + 1),
                         "is not finite (the deformation overflows); nothing was written");
      // 17 significant digits: a double written and read back is the same double.
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", mesh.positions(v, 0), mesh.positions(v, 1),
                    mesh.positions(v, 2));
      out << line;
    }
    for (size_t t = 0; t + 2 < mesh.triangles.size(); t += 3) {
      std::snprintf(line, sizeof line, "f %u %u %u\n", mesh.triangles[t] + 1, mesh.triangles[t + 1] + 1,
                    mesh.triangles[t + 2] + 1);
      out << line;
    }
  });
}

CageFaces cage_faces(const ObjMesh& m) {
  CageFaces F(static_cast<Eigen::Index>(m.triangle_count()), 3);
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) F(static_cast<Eigen::Index>(t), k) = static_cast<int>(m.triangles[3 * t + k]);
  return F;
}

void with_obj_face_lines(const ObjMesh& m, const std::function<void()>& check) {
  try {
    check();
  } catch (const InputError& e) {
    const std::string& w = e.where();
    if (w.rfind("face ", 0) == 0) {
      const size_t f = std::stoul(w.substr(5));
      if (f < m.triangle_lines.size())
        throw InputError(e.file(), "line " + std::to_string(m.triangle_lines[f]) + " (" + w + ")", e.problem());
    }
    throw;
  }
}

ObjMesh load_obj_cage(const std::string& path) {
  ObjMesh cage = load_obj(path);
  with_obj_face_lines(cage, [&] { validate_cage(cage.positions, cage_faces(cage), path); });
  return cage;
}

ObjMesh load_obj_cage_pose(const std::string& path, const ObjMesh& rest) {
  ObjMesh pose = load_obj(path);
  with_obj_face_lines(pose, [&] {
    check_same_cage_topology(rest.positions, cage_faces(rest), pose.positions, cage_faces(pose), path);
  });
  return pose;
}

}  // namespace animkit
