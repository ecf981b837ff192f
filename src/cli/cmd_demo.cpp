// animkit demo [--out DIR] [--json]: the built-in character, written as .glb plus posed .obj.
#include <cstdio>
#include <filesystem>

#include "animkit/procedural/simulate.h"
#include "animkit/core/error.h"
#include "animkit/io/gltf.h"
#include "animkit/io/obj.h"
#include "animkit/render/camera.h"
#include "animkit/render/clip_video.h"
#include "animkit/render/video.h"
#include "animkit/scene/pose.h"
#include "animkit/scene/procedural_character.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_demo(CLI::App& app) {
  struct Opts {
    std::string out = "demo-out";
    bool json = false;
    SkinningMethod skinning = SkinningMethod::Linear;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  add_skinning_option(app, &o->skinning);
  app.add_flag("--json", o->json, "Print what was written as JSON");
  return [o]() {
    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    if (ec) throw InputError(o->out, "--out", "cannot create the directory: " + ec.message());
    Scene scene = make_procedural_character();
    // The tail's secondary motion baked into the walk (the file keeps the spring too), after a
    // second of warm-up so that the first frame already swings.
    {
      procedural::SimulateOptions so;
      so.warmup = 1;
      scene.clips[0] = procedural::bake_springs(scene, procedural::SpringBoneModel(scene), &scene.clips[0], so);
    }
    const std::string glb = (std::filesystem::path(o->out) / "character.glb").string();
    save_gltf(scene, glb);
    std::vector<std::string> objs;
    PoseWorkspace ws;
    PosedScene posed;
    PoseOptions po;
    po.skinning = o->skinning;
    const Clip& walk = scene.clips[0];
    for (float t : {0.0f, 0.25f, 0.5f, 0.75f}) {
      pose_scene(scene, &walk, t, po, ws, posed);
      char name[64];
      std::snprintf(name, sizeof name, "character_t%.2f.obj", t);
      objs.push_back((std::filesystem::path(o->out) / name).string());
      save_posed_obj(scene, posed, objs.back());
    }
    // The walk as a GIF, for the README; without ffmpeg the rest of the demo still runs.
    std::string gif = (std::filesystem::path(o->out) / "character.gif").string();
    if (const std::string why = render::ffmpeg_problem(); why.empty()) {
      render::ClipVideoOptions vo;
      vo.pose = po;
      vo.framing = render::view_preset("side");  // from the side, so that the tail's swing shows
      render::write_clip_video(scene, &walk, gif, vo);
    } else {
      warn("not writing " + gif + ": " + why);
      gif.clear();
    }
    const Primitive& prim = scene.meshes[0].primitives[0];
    if (o->json) {
      nlohmann::ordered_json j = {{"glb", glb},
                                  {"obj", objs},
                                  {"joints", scene.skins[0].joints.size()},
                                  {"vertices", prim.vertex_count()},
                                  {"triangles", prim.triangle_count()},
                                  {"clip", walk.name},
                                  {"duration", walk.duration()}};
      if (!gif.empty()) j["gif"] = gif;
      print_json(j, 2, glb);
    } else {
      std::printf("wrote %s (%zu joints, %zu vertices, %zu triangles, 1 blend shape, clip \"%s\" %.2f s)\n",
                  glb.c_str(), scene.skins[0].joints.size(), prim.vertex_count(), prim.triangle_count(),
                  walk.name.c_str(), walk.duration());
      for (const std::string& f : objs) std::printf("wrote %s\n", f.c_str());
      if (!gif.empty()) std::printf("wrote %s\n", gif.c_str());
    }
    return 0;
  };
}

}  // namespace animkit::cli
