// animkit simulate IN.(glb|gltf|vrm) [--clip C] [--fps 60] [--duration S] [--warmup S] [--name N]
//                  --out OUT.(glb|gltf|vrm) [--json]
#include <algorithm>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/text.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/procedural/simulate.h"
#include "cli_common.h"

namespace animkit::cli {

const Clip* simulated_clip(const Scene& scene, const Clip* clip, double duration, double fps, bool off, Clip& storage,
                           bool loop) {
  if (off || (scene.springs.springs.empty() && scene.constraints.empty())) return clip;
  const procedural::SpringBoneModel model(scene);
  procedural::SimulateOptions o;
  o.fps = fps;
  o.duration = std::max(duration, 1 / fps);
  o.extrapolation = loop ? Extrapolation::Loop : Extrapolation::Clamp;
  storage = procedural::bake_springs(scene, model, clip, o);
  return &storage;
}

Runner add_simulate(CLI::App& app) {
  struct Opts {
    std::string file, out, clip, name;
    procedural::SimulateOptions sim;
    int collision_passes = 1;
    bool json = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load, false);
  app.add_option("FILE", o->file, "A glTF character with springs (VRMC_springBone: .glb, .gltf, .vrm)")->required();
  app.add_option("--clip", o->clip,
                 "The clip that drives the body (name or index; default the first; none: the rest pose)");
  app.add_option("--fps", o->sim.fps, "Simulation steps and keys per second (default 60)")
      ->check(CLI::Range(1e-3, 1e4));
  app.add_option("--duration", o->sim.duration, "Seconds to simulate (default: the clip's duration)")
      ->check(CLI::Range(1e-6, 1e6));
  app.add_option("--warmup", o->sim.warmup, "Seconds simulated on the first frame first, so that chains settle")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--collision-passes", o->collision_passes,
                 "Rounds of collision per bone and step (default 1, the specification's: a tail may stay a little "
                 "inside a collider near its bone; more rounds push it out fully)")
      ->check(CLI::Range(1, 64));
  app.add_option("--name", o->name, "Name of the baked clip (default: the driving clip's)");
  app.add_option("--out", o->out, "Output (.glb, .gltf, .vrm): the character with the clip baked")->required();
  app.add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    require_gltf_out(o->out);
    Scene s = load_scene(o->file, o->load);
    if (s.springs.springs.empty() && s.constraints.empty())
      throw InputError(o->file, "extensions.VRMC_springBone",
                       "the file has no springs or node constraints to simulate (springs add and constrain make them)");
    procedural::SpringBoneModel model(s);
    model.collision_passes = o->collision_passes;
    int clip = -1;
    if (!s.clips.empty()) clip = o->clip.empty() ? 0 : s.find_clip(o->clip);
    o->sim.name = o->name;
    Clip baked = procedural::bake_springs(s, model, clip >= 0 ? &s.clips[clip] : nullptr, o->sim);
    const size_t frames = baked.tracks.empty() ? 0 : baked.tracks.back().times.size();
    const std::string name = baked.name;
    if (clip >= 0)
      s.clips[clip] = std::move(baked);
    else
      s.clips.push_back(std::move(baked));
    save_gltf(s, o->out);
    if (o->json) {
      nlohmann::ordered_json j = {{"file", o->file},
                                  {"out", o->out},
                                  {"clip", name},
                                  {"springs", s.springs.springs.size()},
                                  {"bones", model.bones.size()},
                                  {"colliders", s.springs.colliders.size()},
                                  {"constraints", s.constraints.size()},
                                  {"frames", frames},
                                  {"fps", o->sim.fps}};
      print_json(j, 2, o->file);
    } else {
      std::printf("wrote %s (clip \"%s\": %zu spring bones baked, %zu frames at %.6g fps)\n", o->out.c_str(),
                  name.c_str(), model.bones.size(), frames, o->sim.fps);
    }
    return 0;
  };
}

}  // namespace animkit::cli
