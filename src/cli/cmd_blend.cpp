// animkit blend FILE --layer CLIP[:WEIGHT][:mask=JOINTS][:additive] ... --out OUT.(glb|gltf|bvh)
//               [--fps F] [--duration S] [--name N] [--rotation nlerp|slerp] [--threshold T] [--json]
#include <cstdio>

#include "animkit/blend/layers.h"
#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/scene/stick_figure.h"
#include "cli_common.h"

namespace animkit::cli {

void add_layer_options(CLI::App& app, LayerOptions* o) {
  app.add_option("--layer", o->layers,
                 "A layer of the blend: CLIP[:WEIGHT][:mask=JOINT,...][:additive] (the clip looped; the mask takes "
                 "the joints and everything below them; additive: against its own first frame, added on top). "
                 "Repeat for more layers")
      ->take_all();
  app.add_option("--rotation", o->rotation,
                 "How rotations blend: nlerp (normalised weighted sum, default) or slerp (running slerp in layer "
                 "order, as three.js's AnimationMixer)")
      ->check(CLI::IsMember({"nlerp", "slerp"}));
  app.add_option("--threshold", o->threshold,
                 "Total weight under which the rest pose fills in (default 0.1; 1 as three.js)")
      ->check(CLI::Range(1e-6, 1e6));
}

std::unique_ptr<blend::LayerBlend> make_layer_blend(const Scene& scene, const LayerOptions& o) {
  std::vector<blend::Layer> layers;
  for (const std::string& l : o.layers) layers.push_back(blend::parse_layer(l, scene));
  return std::make_unique<blend::LayerBlend>(
      scene, std::move(layers), o.rotation == "slerp" ? blend::RotationBlend::Slerp : blend::RotationBlend::Nlerp,
      static_cast<float>(o.threshold));
}

Runner add_blend(CLI::App& app) {
  struct Opts {
    std::string file, out, name = "blend";
    double fps = 0, duration = 0;
    bool json = false, no_mesh = false;
    LayerOptions layers;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene with the clips (.glb, .gltf, .bvh, .amc, .osim with --motion)")->required();
  add_layer_options(app, &o->layers);
  app.get_option("--layer")->required();
  app.add_option("--out", o->out, "Output: the scene with the blend as a new clip (.glb, .gltf, .vrm), or .bvh")
      ->required();
  app.add_option("--fps", o->fps, "Frames per second of the baked clip (default: the first layer's clip's, else 30)")
      ->check(CLI::Range(1e-3, 1e4));
  app.add_option("--duration", o->duration, "Seconds to bake (default: the longest normal layer's clip)")
      ->check(CLI::Range(1e-6, 1e6));
  app.add_option("--name", o->name, "Name of the baked clip (default \"blend\")");
  app.add_flag("--no-mesh", o->no_mesh, "glTF output of a bare skeleton (BVH): without the stick figure");
  app.add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    const std::string ext = file_extension(o->out);
    if (ext != ".bvh" && ext != ".gltf" && ext != ".glb" && ext != ".vrm")
      throw InputError(o->out, "--out", "unknown output type \"" + ext + "\" (animkit writes .bvh, .gltf, .glb and .vrm)");
    Scene s = load_scene(o->file, o->load);
    Clip baked = make_layer_blend(s, o->layers)->bake(o->fps, o->duration, o->name);
    const size_t frames = baked.tracks.empty() ? 0 : baked.tracks[0].times.size();
    const double rate = 1 / baked.sample_period;
    s.clips.push_back(std::move(baked));
    bool stick_figure = false;
    if (ext == ".bvh") {
      BvhExportOptions bo;
      bo.fps = rate;
      BvhData layout;
      if (file_extension(o->file) == ".bvh") {
        layout = load_bvh(o->file);
        bo.layout = &layout;
      }
      save_bvh(scene_to_bvh(s, &s.clips.back(), bo), o->out);
    } else {
      if (!o->no_mesh && !s.gltf_source && s.meshes.empty()) stick_figure = add_stick_figure(s);
      save_gltf(s, o->out);
    }
    if (o->json) {
      nlohmann::ordered_json j = {{"file", o->file},     {"out", o->out},
                                  {"clip", o->name},     {"layers", o->layers.layers.size()},
                                  {"frames", frames},    {"fps", rate},
                                  {"stick_figure", stick_figure}};
      print_json(j, 2, o->file);
    } else {
      std::printf("wrote %s (clip \"%s\": %zu layers, %zu frames at %.6g fps%s)\n", o->out.c_str(), o->name.c_str(),
                  o->layers.layers.size(), frames, rate, stick_figure ? ", with a stick figure" : "");
    }
    return 0;
  };
}

}  // namespace animkit::cli
