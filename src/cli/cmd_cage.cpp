// animkit cage MESH.obj --cage CAGE.obj --deformed-cage CAGE2.obj [--method mvc|green]
//              --out OUT.obj [--weights-out W.bin] [--sparsify TAU] [--threads N] [--json]
#include <chrono>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/obj.h"
#include "cli_common.h"

namespace animkit::cli {

static CageFaces faces_of(const ObjMesh& m) {
  CageFaces F(static_cast<Eigen::Index>(m.triangle_count()), 3);
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) F(t, k) = static_cast<int>(m.triangles[3 * t + k]);
  return F;
}

// Cage errors name "face k" (a triangle); in an OBJ file the user wants the line of its `f`.
template <class Fn>
static void with_obj_lines(const ObjMesh& m, Fn&& fn) {
  try {
    fn();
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

Runner add_cage(CLI::App& app) {
  struct Opts {
    std::string mesh, cage, deformed, method = "mvc", out, weights_out;
    double sparsify = 0;
    int threads = 0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("MESH", o->mesh, "Mesh to deform (.obj)")->required();
  app.add_option("--cage", o->cage, "Closed, outward-oriented triangle cage around the mesh (.obj)")->required();
  app.add_option("--deformed-cage", o->deformed, "The cage moved: same vertices and faces, new positions (.obj)")
      ->required();
  app.add_option("--method", o->method, "mvc (mean value coordinates) or green (Green coordinates)")
      ->check(CLI::IsMember({"mvc", "green"}))
      ->capture_default_str();
  app.add_option("--out", o->out, "Deformed mesh (.obj)")->required();
  app.add_option("--weights-out", o->weights_out, "Also write the coordinates (binary, see README)");
  app.add_option("--sparsify", o->sparsify,
                 "Drop the smallest weights of each vertex within this budget (e.g. 1e-3; see README for the error bound)")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    if (file_extension(o->out) != ".obj") throw InputError(o->out, "--out", "cage writes .obj files");
    const ObjMesh mesh = load_obj(o->mesh), cage = load_obj(o->cage), deformed = load_obj(o->deformed);
    if (mesh.positions.rows() == 0) throw InputError(o->mesh, "", "has no vertices");
    const CageFaces F = faces_of(cage);
    with_obj_lines(cage, [&] { validate_cage(cage.positions, F, o->cage); });
    with_obj_lines(deformed, [&] {
      check_same_cage_topology(cage.positions, F, deformed.positions, faces_of(deformed), o->deformed);
    });
    const CageMethod method = o->method == "green" ? CageMethod::Green : CageMethod::MeanValue;
    const auto t0 = std::chrono::steady_clock::now();
    CageWeights w = compute_cage_weights(cage.positions, F, mesh.positions, method, o->threads, o->mesh);
    if (o->sparsify > 0) sparsify_cage_weights(w, o->sparsify);
    const auto t1 = std::chrono::steady_clock::now();
    CagePoints controls;
    cage_controls(method, cage.positions, deformed.positions, F, controls);
    ObjMesh out;
    out.triangles = mesh.triangles;
    deform_with_cage(w, controls, out.positions, o->threads);
    const auto t2 = std::chrono::steady_clock::now();
    if (!o->weights_out.empty()) save_cage_weights(w, o->weights_out);
    save_obj(out, o->out, "cage_deformed");
    const double weights_s = std::chrono::duration<double>(t1 - t0).count();
    const double deform_s = std::chrono::duration<double>(t2 - t1).count();
    if (o->json) {
      nlohmann::ordered_json j = {{"out", o->out}, {"method", to_string(method)}, {"vertices", mesh.positions.rows()},
                                  {"cage_vertices", cage.positions.rows()}, {"cage_faces", F.rows()},
                                  {"stored_weights", w.stored()}, {"sparsify", o->sparsify},
                                  {"weights_seconds", weights_s}, {"deform_seconds", deform_s}};
      if (!o->weights_out.empty()) j["weights_out"] = o->weights_out;
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      std::printf("wrote %s (%lld vertices, %s coordinates in a %lld-vertex, %lld-face cage: %.3g s, deformation %.3g ms)\n",
                  o->out.c_str(), static_cast<long long>(mesh.positions.rows()), to_string(method),
                  static_cast<long long>(cage.positions.rows()), static_cast<long long>(F.rows()), weights_s, 1e3 * deform_s);
      if (!o->weights_out.empty()) std::printf("wrote %s (%lld weights)\n", o->weights_out.c_str(), static_cast<long long>(w.stored()));
    }
    return 0;
  };
}

}  // namespace animkit::cli
