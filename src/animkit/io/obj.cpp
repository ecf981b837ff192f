#include "animkit/io/obj.h"

#include <cstdio>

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
        for (Eigen::Index v = 0; v < pp.positions.rows(); ++v) {
          std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", pp.positions(v, 0), pp.positions(v, 1), pp.positions(v, 2));
          out << line;
        }
        if (normals)
          for (Eigen::Index v = 0; v < pp.normals.rows(); ++v) {
            std::snprintf(line, sizeof line, "vn %.6g %.6g %.6g\n", pp.normals(v, 0), pp.normals(v, 1), pp.normals(v, 2));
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
