// animkit retarget SOURCE --onto TARGET [--map MAP.json|PRESET|SRC:TGT|auto] [--clip C] [--scale S]
//                         [--name N] [--no-mesh] --out OUT [--json]
#include <algorithm>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/retarget/retarget.h"
#include "animkit/scene/stick_figure.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_retarget(CLI::App& app) {
  struct Opts {
    std::string source, onto, map = "auto", clip, name, out;
    std::vector<std::string> ik;
    double scale = 0;
    bool json = false, no_mesh = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load, false);
  app.add_option("SOURCE", o->source, "The motion (.bvh, .glb, .gltf, .amc with its .asf)")->required();
  app.add_option("--onto", o->onto, "The character to play it (.glb, .gltf, .vrm, .bvh)")->required();
  std::string presets;
  for (const retarget::BonePreset& p : retarget::bone_presets()) presets += (presets.empty() ? "" : ", ") + p.name;
  app.add_option("--map", o->map,
                 "Which source joint drives which target joint: a JSON file ({\"map\": {\"SourceJoint\": "
                 "\"TargetJoint\"}}), a preset for both (" +
                     presets +
                     "), SOURCE_PRESET:TARGET_PRESET, or auto (default: each side's preset, else a guess by names "
                     "and topology; what it matched and left is printed)");
  app.add_option("--clip", o->clip, "The source clip (name or index; default the first)");
  app.add_option("--scale", o->scale,
                 "Target length per source length for the root's path (default: the ratio of leg lengths)")
      ->check(CLI::Range(1e-9, 1e9));
  app.add_option("--ik", o->ik,
                 "Limbs to fix by IK after the transfer: feet (pinned where the source's feet stand still on the "
                 "floor, so that they do not slide), hands (put where the source's hands are, scaled as the root's "
                 "path); comma-separated")
      ->delimiter(',')
      ->check(CLI::IsMember({"feet", "hands"}));
  app.add_option("--name", o->name, "The new clip's name (default: the source clip's)");
  app.add_option("--out", o->out, "Output: the target with the motion as a new clip (.glb, .gltf, .vrm, .bvh)")->required();
  app.add_flag("--no-mesh", o->no_mesh, "glTF output of a bare skeleton target (BVH): without the stick figure");
  app.add_flag("--json", o->json, "Print a JSON summary (the map, the bone-direction errors)");
  return [o]() {
    const std::string out_ext = file_extension(o->out);
    if (out_ext != ".bvh" && out_ext != ".gltf" && out_ext != ".glb" && out_ext != ".vrm")
      throw InputError(o->out, "--out",
                       "unknown output type \"" + out_ext + "\" (animkit writes .bvh, .gltf, .glb and .vrm)");
    const Scene source = load_scene(o->source, o->load);
    LoadOptions tl = o->load;
    tl.asf.clear();
    Scene target = load_scene(o->onto, tl);
    if (source.clips.empty())
      throw InputError(o->source, "animations", "the source has no clip: there is no motion to retarget");
    const Clip& clip = source.clips[o->clip.empty() ? 0 : source.find_clip(o->clip)];
    if (target.skeleton.size() == 0) throw InputError(o->onto, "nodes", "the target has no skeleton");
    if (target.gltf_source && target.skins.empty() && o->map == "auto")
      throw InputError(o->onto, "skins",
                       "the target has no skin, so no skeleton to retarget onto (a node hierarchy can still be "
                       "driven with --map MAP.json)");
    // A VRM's own humanoid (its file says which node plays which bone), as joints.
    auto vrm_of = [](const Scene& s) {
      retarget::HumanoidJoints h;
      h.preset = "vrm";
      const std::vector<std::string>& known = retarget::humanoid_bones();
      for (const auto& [bone, node] : s.humanoid)
        if (std::find(known.begin(), known.end(), bone) != known.end() && s.joint_of_node[node] >= 0)
          h.bones.emplace_back(bone, s.joint_of_node[node]);
      return h;
    };
    const retarget::HumanoidJoints source_vrm = vrm_of(source), target_vrm = vrm_of(target);
    const retarget::BoneMap map = retarget::make_bone_map(o->map, source.skeleton, o->source, target.skeleton, o->onto,
                                                          &source_vrm, &target_vrm);
    retarget::RetargetOptions ro;
    ro.scale = o->scale;
    ro.clip_name = o->name;
    for (const std::string& limb : o->ik) (limb == "feet" ? ro.ik_feet : ro.ik_hands) = true;
    retarget::RetargetResult r = retarget::retarget_clip(source, clip, target, map, ro);
    const retarget::DirectionQuality q =
        retarget::bone_direction_quality(source, clip, target, r.clip, map, r.times);
    const std::vector<retarget::FootContacts> contacts =
        ro.ik_feet ? r.contacts : retarget::detect_foot_contacts(source, clip, map, r.times);
    const std::vector<retarget::FootSliding> sliding =
        retarget::foot_sliding(source, clip, target, r.clip, map, r.times, contacts);
    const size_t frames = r.times.size();
    const std::string clip_name = r.clip.name;
    target.clips.push_back(std::move(r.clip));
    bool stick_figure = false;
    if (out_ext == ".bvh") {
      BvhExportOptions bo;
      BvhData layout;
      if (file_extension(o->onto) == ".bvh") {
        layout = load_bvh(o->onto);
        bo.layout = &layout;
      }
      if (clip.sample_period > 0) bo.fps = 1 / clip.sample_period;
      save_bvh(scene_to_bvh(target, &target.clips.back(), bo), o->out);
    } else {
      if (!o->no_mesh && !target.gltf_source && target.meshes.empty()) stick_figure = add_stick_figure(target);
      save_gltf(target, o->out);
    }
    const Skeleton& ss = source.skeleton;
    const Skeleton& ts = target.skeleton;
    if (o->json) {
      nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
      for (const retarget::BonePair& p : map.pairs)
        pairs.push_back({{"bone", p.bone}, {"source_joint", ss.names[p.source]}, {"target_joint", ts.names[p.target]}});
      nlohmann::ordered_json bones = nlohmann::ordered_json::array();
      for (const retarget::BoneDirectionError& b : q.bones)
        bones.push_back({{"source_bone", b.source + " > " + b.child_source},
                         {"target_bone", b.target + " > " + b.child_target},
                         {"median_deg", b.median_deg},
                         {"max_deg", b.max_deg}});
      nlohmann::ordered_json slides = nlohmann::ordered_json::array();
      for (const retarget::FootSliding& f : sliding)
        slides.push_back({{"bone", f.bone},
                          {"contact_frames", f.frames},
                          {"source_leg_lengths_per_s", f.source},
                          {"target_leg_lengths_per_s", f.target}});
      nlohmann::ordered_json j = {
          {"source", o->source},
          {"onto", o->onto},
          {"out", o->out},
          {"clip", clip_name},
          {"frames", frames},
          {"scale", r.scale},
          {"stick_figure", stick_figure},
          {"map",
           {{"source_preset", map.source_preset},
            {"target_preset", map.target_preset},
            {"pairs", pairs},
            {"unmatched", map.unmatched}}},
          {"bone_directions", {{"median_deg", q.median_deg}, {"max_deg", q.max_deg}, {"bones", bones}}},
          {"foot_sliding", slides},
          {"ik", {{"frames", r.ik_frames}, {"unreached", r.ik_unreached}}}};
      print_json(j, 2, o->source);
    } else {
      std::printf("map: source %s, target %s, %zu joints paired", map.source_preset.c_str(),
                  map.target_preset.c_str(), map.pairs.size());
      if (!map.unmatched.empty()) {
        std::printf("; left:");
        for (size_t i = 0; i < map.unmatched.size(); ++i) std::printf("%s %s", i ? "," : "", map.unmatched[i].c_str());
      }
      std::printf("\n");
      for (const retarget::BonePair& p : map.pairs)
        std::printf("  %-14s %s -> %s\n", p.bone.empty() ? "-" : p.bone.c_str(), ss.names[p.source].c_str(),
                    ts.names[p.target].c_str());
      std::printf("bone directions: median %.3g deg, worst %.3g deg over %zu bones; root path scaled by %.6g\n",
                  q.median_deg, q.max_deg, q.bones.size(), r.scale);
      for (const retarget::FootSliding& f : sliding)
        std::printf("%s sliding in contact (%d frames): source %.3g, target %.3g leg lengths/s\n", f.bone.c_str(),
                    f.frames, f.source, f.target);
      if (r.ik_frames > 0)
        std::printf("IK on %d frames (%d not met to tolerance)\n", r.ik_frames, r.ik_unreached);
      std::printf("wrote %s (clip \"%s\", %zu frames%s)\n", o->out.c_str(), clip_name.c_str(), frames,
                  stick_figure ? ", with a stick figure" : "");
    }
    return 0;
  };
}

}  // namespace animkit::cli
