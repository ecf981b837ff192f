// animkit convert IN OUT [--clip C] [--scale S] [--up y|z] [--euler ORDER] [--fps F] [--start S] [--end E]
//                        [--no-mesh]
#include <cmath>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/scene/edit.h"
#include "animkit/scene/stick_figure.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_convert(CLI::App& app) {
  struct Opts {
    std::string in, out, clip, up = "y", euler;
    double scale = 1, fps = 0;
    std::optional<double> start, end;
    bool json = false, no_mesh = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("IN", o->in,
                 "Input (.bvh, .gltf, .glb, .osim, .asf, .amc; an .amc finds its .asf by --asf or beside it)")
      ->required();
  app.add_option("OUT", o->out, "Output (.bvh, .gltf, .glb)")->required();
  app.add_option("--clip", o->clip, "Clip to write to BVH (name or index; default the first)");
  app.add_option("--scale", o->scale, "Multiply every length by this (e.g. 0.01 for centimetres to metres)")
      ->check(CLI::Range(1e-12, 1e12));
  app.add_option("--up", o->up, "Up axis of the input: y (default) or z (rotated to Y-up, -90 deg about X)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_option("--euler", o->euler,
                 "Rotation channel order for BVH output (default: the input BVH's own orders, else ZXY)");
  app.add_option("--fps", o->fps, "Resample to this frame rate (BVH output; default: the clip's own)")
      ->check(CLI::PositiveNumber);
  app.add_option("--start", o->start, "Trim: first time (seconds) kept (BVH output)");
  app.add_option("--end", o->end, "Trim: last time (seconds) kept (BVH output)");
  app.add_flag("--no-mesh", o->no_mesh,
               "glTF output of a skeleton without meshes (BVH, OpenSim): the bare node hierarchy, without the skinned "
               "stick figure that makes the motion visible in viewers");
  app.add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    const std::string out_ext = file_extension(o->out);
    if (out_ext != ".bvh" && out_ext != ".gltf" && out_ext != ".glb")
      throw InputError(o->out, "OUT", "unknown output type \"" + out_ext + "\" (animkit writes .bvh, .gltf and .glb)");
    Scene s = load_scene(o->in, o->load);
    if (o->up == "z") rotate_scene(s, z_up_to_y_up());
    if (o->scale != 1) scale_scene(s, static_cast<float>(o->scale));
    const Clip* clip = nullptr;
    if (!o->clip.empty())
      clip = &s.clips[s.find_clip(o->clip)];
    else if (!s.clips.empty())
      clip = &s.clips[0];
    size_t frames = 0;
    bool stick_figure = false;
    if (out_ext == ".bvh") {
      BvhExportOptions bo;
      bo.fps = o->fps;
      bo.start = o->start;
      bo.end = o->end;
      // BVH → BVH keeps the input's joints and channel layout unless an order is asked for.
      BvhData layout;
      if (file_extension(o->in) == ".bvh" && o->euler.empty()) {
        layout = load_bvh(o->in);
        bo.layout = &layout;
      }
      if (!o->euler.empty()) bo.euler_order = o->euler;
      const BvhData b = scene_to_bvh(s, clip, bo);
      if (o->scale != 1 && bo.layout) {
        // The layout's offsets are the unscaled originals: take them from the scaled skeleton.
        BvhData scaled = b;
        for (size_t j = 0; j < scaled.joints.size(); ++j)
          scaled.joints[j].offset = s.skeleton.rest[j].translation.cast<double>();
        save_bvh(scaled, o->out);
      } else {
        save_bvh(b, o->out);
      }
      frames = b.frame_count();
    } else {
      if (o->fps > 0 || o->start || o->end)
        throw InputError(o->out, "--fps/--start/--end", "resampling and trimming apply to BVH output");
      // A bare skeleton shows nothing in most viewers: give it a body unless asked not to.
      if (!o->no_mesh && !s.gltf_source && s.meshes.empty()) stick_figure = add_stick_figure(s);
      save_gltf(s, o->out);
      if (clip && !clip->tracks.empty()) frames = clip->tracks[0].times.size();
    }
    if (o->json) {
      nlohmann::ordered_json j = {
          {"in", o->in},         {"out", o->out},       {"nodes", s.nodes.size()},
          {"clips", s.clips.size()}, {"frames", frames}, {"stick_figure", stick_figure}};
      print_json(j, 2, o->in);
    } else {
      std::printf("wrote %s (%zu nodes, %zu frames%s)\n", o->out.c_str(), s.nodes.size(), frames,
                  stick_figure ? ", with a stick figure" : "");
    }
    return 0;
  };
}

}  // namespace animkit::cli
