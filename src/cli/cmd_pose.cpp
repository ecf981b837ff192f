// animkit pose FILE [--clip NAME|INDEX] --time SECONDS [--loop] | --rest | --bind [--json] [--out POSED.obj]
#include <cmath>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/load.h"
#include "animkit/io/obj.h"
#include "animkit/scene/edit.h"
#include "animkit/scene/pose.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_pose(CLI::App& app) {
  struct Opts {
    std::string file, clip, out;
    SkinningMethod skinning = SkinningMethod::Linear;
    double time = 0;
    int frame = -1;
    bool json = false, loop = false, rest = false, bind = false, no_springs = false;
    LoadOptions load;
    LayerOptions layers;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene file (.gltf, .glb, .bvh, .asf, .amc)")->required();
  app.add_option("--clip", o->clip, "Clip name or index (default: the first clip, if any)");
  auto* time = app.add_option("--time", o->time, "Time in seconds");
  auto* frame =
      app.add_option("--frame", o->frame, "Frame number (frame-based files such as BVH: time = frame × frame time)")
          ->check(CLI::NonNegativeNumber);
  time->excludes(frame);
  frame->excludes(time);
  app.add_flag("--loop", o->loop, "Wrap the time into the clip's range instead of clamping");
  auto* rest = app.add_flag("--rest", o->rest, "The rest pose (the nodes' own transforms), whatever the clips say");
  auto* bind = app.add_flag("--bind", o->bind,
                            "The bind pose: joints where the skins' inverse bind matrices put them, skinned meshes "
                            "as stored");
  app.callback([time, frame, rest, bind]() {
    if (time->count() + frame->count() + rest->count() + bind->count() == 0)
      throw CLI::RequiredError("--time, --frame, --rest or --bind");
  });
  for (CLI::Option* a : {rest, bind})
    for (CLI::Option* b : {time, frame}) a->excludes(b);
  rest->excludes(bind);
  app.add_flag("--json", o->json, "Print the posed nodes and meshes as one JSON object");
  app.add_option("--out", o->out, "Write the posed geometry as OBJ");
  add_skinning_option(app, &o->skinning);
  add_layer_options(app, &o->layers);
  app.add_flag("--no-springs", o->no_springs,
               "Pose the clip as it is: no spring-bone simulation (by default a file with VRMC_springBone is simulated "
               "at 60 Hz from the clip's start to --time)");
  return [o]() {
    // Times are compared in single precision: beyond its range a time would be infinite.
    if (!std::isfinite(o->time) || std::abs(o->time) > 3.4028234663852886e38)
      throw InputError("", "--time", "must be a finite number of seconds within single precision");
    if (!o->out.empty() && file_extension(o->out) != ".obj")
      throw InputError(o->out, "--out", "pose writes .obj files");
    const Scene loaded = load_scene(o->file, o->load);
    if ((o->rest || o->bind) && (!o->clip.empty() || o->loop))
      throw InputError("", o->rest ? "--rest" : "--bind", "poses no clip: --clip and --loop do not apply");
    // The bind pose is the scene at rest in other transforms.
    const Scene s = o->bind ? scene_with_pose(loaded, bind_pose(loaded), nullptr, "bind") : loaded;
    const Clip* clip = nullptr;
    if (!o->rest && !o->bind) {
      if (!o->clip.empty())
        clip = &s.clips[s.find_clip(o->clip)];
      else if (!s.clips.empty())
        clip = &s.clips[0];
    }
    Clip blended;
    if (!o->layers.layers.empty()) {
      if (o->rest || o->bind || !o->clip.empty())
        throw InputError("", "--layer", "the layers are the motion: --clip, --rest and --bind do not apply");
      if (o->frame >= 0) throw InputError("", "--layer", "layers are posed by --time (each clip loops on its own)");
      blended = make_layer_blend(s, o->layers)->snapshot(static_cast<float>(o->time), "blend");
      clip = &blended;
    }
    if (o->frame >= 0) {
      if (!clip || !(clip->sample_period > 0))
        throw InputError(o->file, "--frame", "the file is not frame-based; use --time");
      // Exactly the key time: keys were made as float(f · period), so compute it the same way.
      o->time = o->frame * clip->sample_period;
    }
    PoseOptions opt;
    opt.extrapolation = o->loop ? Extrapolation::Loop : Extrapolation::Clamp;
    Clip simulated;
    if (!o->rest && !o->bind) {
      const double start = clip ? clip->start_time() : 0;
      const Clip* sim = simulated_clip(s, clip, o->time - start, 60, o->no_springs, simulated, o->loop);
      if (sim != clip) opt.extrapolation = Extrapolation::Clamp;  // the simulation has run to the time
      clip = sim;
    }
    opt.skinning = o->skinning;
    PoseWorkspace ws;
    PosedScene posed;
    pose_scene(s, clip, static_cast<float>(o->time), opt, ws, posed);
    require_finite_pose(s, posed, static_cast<float>(o->time));
    if (!o->out.empty()) save_posed_obj(s, posed, o->out);
    if (o->json) {
      using json = nlohmann::ordered_json;
      json j;
      j["clip"] = clip ? json(clip->name) : json(nullptr);
      if (o->rest || o->bind) j["pose"] = o->rest ? "rest" : "bind";
      j["time"] = o->time;
      json nodes = json::array();
      for (size_t i = 0; i < s.nodes.size(); ++i)
        nodes.push_back(
            {{"name", s.nodes[i].name}, {"parent", s.nodes[i].parent}, {"world", matrix_json(posed.node_world[i])}});
      j["nodes"] = nodes;
      json meshes = json::array();
      for (const PosedMesh& pm : posed.meshes) {
        json prims = json::array();
        for (const PosedPrimitive& pp : pm.primitives) {
          std::vector<float> flat(pp.positions.data(), pp.positions.data() + pp.positions.size());
          prims.push_back({{"positions", flat}});
        }
        meshes.push_back({{"node", pm.node}, {"mesh", pm.mesh}, {"primitives", prims}});
      }
      j["meshes"] = meshes;
      print_json(j, -1, o->file);
    } else if (o->out.empty() && (o->rest || o->bind)) {
      std::printf("posed %zu nodes and %zu mesh instance(s) in the %s pose; use --json or --out to see them\n",
                  s.nodes.size(), posed.meshes.size(), o->rest ? "rest" : "bind");
    } else if (o->out.empty()) {
      std::printf("posed %zu nodes and %zu mesh instance(s) at t = %g s%s; use --json or --out to see them\n",
                  s.nodes.size(), posed.meshes.size(), o->time, clip ? (" of \"" + clip->name + "\"").c_str() : "");
    }
    return 0;
  };
}

}  // namespace animkit::cli
