// animkit cage MESH.obj --cage CAGE.obj --deformed-cage CAGE2.obj [--method mvc|green]
//              --out OUT.obj [--weights-out W.bin] [--sparsify TAU] [--threads N] [--json]
// animkit cage MESH.obj --cage CAGE.obj [--key T=CAGE_T.obj ...] [--method mvc|green] --out RIG.glb
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/cage_weights.h"
#include "animkit/io/gltf.h"
#include "animkit/io/obj.h"
#include "animkit/scene/cage_rig.h"
#include "cli_common.h"

namespace animkit::cli {

// --key T=CAGE.obj, checked while parsing (a malformed or out-of-order key is a usage error).
static std::vector<std::pair<double, std::string>> parse_keys(const std::vector<std::string>& keys) {
  std::vector<std::pair<double, std::string>> out;
  for (const std::string& key : keys) {
    const size_t eq = key.find('=');
    const std::string where = "--key " + key;
    if (eq == std::string::npos || eq == 0 || eq + 1 == key.size())
      throw CLI::ValidationError(where, "expected T=CAGE.obj");
    char* end = nullptr;
    const double t = std::strtod(key.c_str(), &end);
    if (end != key.c_str() + eq || !std::isfinite(t) || std::abs(t) > 3.4028234663852886e38)  // times are float in glTF
      throw CLI::ValidationError(where, "\"" + key.substr(0, eq) + "\" is not a time in seconds");
    if (!out.empty() && !(t > out.back().first))
      throw CLI::ValidationError(
          where, "key times must increase (" + key.substr(0, eq) + " after " + std::to_string(out.back().first) + ")");
    out.emplace_back(t, key.substr(eq + 1));
  }
  return out;
}

struct CageOpts {
  std::string mesh, cage, deformed, method = "mvc", out, weights_out;
  std::vector<std::string> keys;
  double sparsify = 0;
  int threads = 0;
  bool json = false;
};

// --out RIG.glb: the mesh, the cage and its keys as one glTF file (scene/cage_rig.h).
static int write_rig(const CageOpts& o) {
  const ObjMesh mesh = load_obj(o.mesh), cage = load_obj_cage(o.cage);
  if (mesh.positions.rows() == 0) throw InputError(o.mesh, "", "has no vertices");
  const CageFaces F = cage_faces(cage);
  std::vector<float> times;
  std::vector<CagePoints> key_cages;
  for (const auto& key : parse_keys(o.keys)) {
    const double t = key.first;
    const std::string& path = key.second;
    times.push_back(static_cast<float>(t));
    key_cages.push_back(load_obj_cage_pose(path, cage).positions);
  }
  const CageMethod method = o.method == "green" ? CageMethod::Green : CageMethod::MeanValue;
  const auto t0 = std::chrono::steady_clock::now();
  Scene rig;
  try {
    rig = make_cage_rig(mesh.positions.cast<float>(), mesh.triangles, cage.positions, F, method, times, key_cages,
                        "cage", o.threads);
  } catch (const InputError& e) {  // name the files, not the in-memory rig
    throw InputError(e.where().rfind("mesh vertex", 0) == 0 ? o.mesh : o.cage, e.where(), e.problem());
  }
  const double weights_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  save_gltf(rig, o.out);
  const float duration = rig.clips.empty() ? 0.0f : rig.clips[0].duration();
  if (o.json) {
    nlohmann::ordered_json j = {{"out", o.out},
                                {"method", to_string(method)},
                                {"vertices", mesh.positions.rows()},
                                {"cage_vertices", cage.positions.rows()},
                                {"cage_faces", F.rows()},
                                {"keys", times.size()},
                                {"clip", rig.clips.empty() ? "" : rig.clips[0].name},
                                {"duration", duration},
                                {"weights_seconds", weights_s}};
    print_json(j, 2, o.out);
  } else {
    std::printf("wrote %s (cage rig: %lld vertices in a %lld-vertex cage, %s coordinates, %zu keys over %.3g s)\n",
                o.out.c_str(), static_cast<long long>(mesh.positions.rows()),
                static_cast<long long>(cage.positions.rows()), to_string(method), times.size(), duration);
  }
  return 0;
}

Runner add_cage(CLI::App& app) {
  using Opts = CageOpts;
  auto o = std::make_shared<Opts>();
  app.add_option("MESH", o->mesh, "Mesh to deform (.obj)")->required();
  app.add_option("--cage", o->cage, "Closed, outward-oriented triangle cage around the mesh (.obj)")->required();
  app.add_option("--deformed-cage", o->deformed,
                 "The cage moved: same vertices and faces, new positions (.obj); for --out .obj");
  app.add_option("--key", o->keys,
                 "T=CAGE_T.obj: the cage at time T seconds (repeatable, increasing T); for --out .glb/.gltf, "
                 "which writes a cage rig whose clip \"cage\" moves through the keys");
  app.add_option("--method", o->method, "mvc (mean value coordinates) or green (Green coordinates)")
      ->check(CLI::IsMember({"mvc", "green"}))
      ->capture_default_str();
  app.add_option("--out", o->out, "Deformed mesh (.obj), or a cage rig (.glb/.gltf) for pose/render")->required();
  app.add_option("--weights-out", o->weights_out, "Also write the coordinates (binary, see README)");
  app.add_option(
         "--sparsify", o->sparsify,
         "Drop the smallest weights of each vertex within this budget (e.g. 1e-3; see README for the error bound)")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_flag("--json", o->json, "Print a JSON summary");
  app.callback([o]() {
    const std::string ext = file_extension(o->out);
    if (ext == ".glb" || ext == ".gltf") {
      if (!o->deformed.empty())
        throw CLI::ValidationError("--deformed-cage", "makes an .obj; a cage rig takes its cages as --key T=CAGE.obj");
      if (!o->weights_out.empty() || o->sparsify > 0)
        throw CLI::ValidationError("--weights-out/--sparsify",
                                   "apply to .obj output (a cage rig computes its coordinates when loaded)");
      parse_keys(o->keys);
    } else if (ext == ".obj") {
      if (o->deformed.empty()) throw CLI::RequiredError("--deformed-cage (with an .obj output)");
      if (!o->keys.empty()) throw CLI::ValidationError("--key", "makes a cage rig: use --out RIG.glb");
    } else {
      throw CLI::ValidationError("--out", "cage writes .obj (the deformed mesh) or .glb/.gltf (a cage rig)");
    }
  });
  return [o]() {
    const std::string ext = file_extension(o->out);
    if (ext == ".glb" || ext == ".gltf") return write_rig(*o);
    const ObjMesh mesh = load_obj(o->mesh), cage = load_obj_cage(o->cage),
                  deformed = load_obj_cage_pose(o->deformed, cage);
    if (mesh.positions.rows() == 0) throw InputError(o->mesh, "", "has no vertices");
    const CageFaces F = cage_faces(cage);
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
      nlohmann::ordered_json j = {{"out", o->out},
                                  {"method", to_string(method)},
                                  {"vertices", mesh.positions.rows()},
                                  {"cage_vertices", cage.positions.rows()},
                                  {"cage_faces", F.rows()},
                                  {"stored_weights", w.stored()},
                                  {"sparsify", o->sparsify},
                                  {"weights_seconds", weights_s},
                                  {"deform_seconds", deform_s}};
      if (!o->weights_out.empty()) j["weights_out"] = o->weights_out;
      print_json(j, 2, o->out);
    } else {
      std::printf(
          "wrote %s (%lld vertices, %s coordinates in a %lld-vertex, %lld-face cage: %.3g s, deformation %.3g ms)\n",
          o->out.c_str(), static_cast<long long>(mesh.positions.rows()), to_string(method),
          static_cast<long long>(cage.positions.rows()), static_cast<long long>(F.rows()), weights_s, 1e3 * deform_s);
      if (!o->weights_out.empty())
        std::printf("wrote %s (%lld weights)\n", o->weights_out.c_str(), static_cast<long long>(w.stored()));
    }
    return 0;
  };
}

}  // namespace animkit::cli
