// animkit simulate IN.(glb|gltf|vrm) [--clip C] [--fps 60] [--duration S] [--warmup S] [--name N]
//                  --out OUT.(glb|gltf|vrm) [--json]
// animkit springs add IN --chain JOINT JOINT... [--stiffness K] [--drag D] [--gravity-power G]
//                  [--gravity-dir X,Y,Z] [--hit-radius R] [--center NODE] [--sphere NODE:R[:X,Y,Z]]
//                  [--capsule NODE:R:X,Y,Z:X,Y,Z] [--name N] --out OUT [--json]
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
namespace {

void require_gltf_out(const std::string& out) {
  const std::string ext = file_extension(out);
  if (ext != ".gltf" && ext != ".glb" && ext != ".vrm")
    throw InputError(out, "--out", "unknown output type \"" + ext + "\" (springs are written in .glb, .gltf and .vrm)");
}

int node_named(const Scene& s, const std::string& name, const std::string& option) {
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == name) return static_cast<int>(i);
  std::vector<std::string> names;
  for (const Node& n : s.nodes) names.push_back(n.name);
  throw InputError(s.source, option, unknown_name_message("node", name, names));
}

Vec3 parse_vec3(const std::string& text, const std::string& option) {
  Vec3 v;
  size_t start = 0;
  for (int c = 0; c < 3; ++c) {
    const size_t comma = c < 2 ? text.find(',', start) : text.size();
    if (comma == std::string::npos) throw InputError("", option, quoted_token(text) + " is not X,Y,Z");
    const std::string part = text.substr(start, comma - start);
    char* end = nullptr;
    const double d = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(d) || std::abs(d) > 1e6)
      throw InputError("", option, quoted_token(text) + " is not X,Y,Z (finite numbers within ±1e6)");
    v[c] = static_cast<float>(d);
    start = comma + 1;
  }
  return v;
}

// NODE:R[:X,Y,Z] (sphere) or NODE:R:X,Y,Z:X,Y,Z (capsule); node names may hold ':' (Mixamo's),
// so the fields are taken from the right.
SpringCollider parse_collider(const Scene& s, const std::string& text, bool capsule, const std::string& option) {
  std::vector<std::string> parts;
  std::string rest = text;
  const int fields = capsule ? 3 : 1;  // after the node: R, then offsets
  for (int k = 0; k < fields + 1; ++k) {
    const size_t c = rest.rfind(':');
    if (c == std::string::npos) break;
    parts.insert(parts.begin(), rest.substr(c + 1));
    rest.resize(c);
    if (!capsule && k == 0 && parts[0].find(',') == std::string::npos) break;  // NODE:R
  }
  SpringCollider col;
  col.shape = capsule ? SpringCollider::Shape::Capsule : SpringCollider::Shape::Sphere;
  if (parts.empty() || (capsule && parts.size() != 3))
    throw InputError("", option,
                     quoted_token(text) + (capsule ? " is not NODE:R:X,Y,Z:X,Y,Z" : " is not NODE:R[:X,Y,Z]"));
  col.node = node_named(s, rest, option);
  char* end = nullptr;
  const double r = std::strtod(parts[0].c_str(), &end);
  if (parts[0].empty() || end != parts[0].c_str() + parts[0].size() || !(r > 0) || r > 1e6)
    throw InputError("", option, quoted_token(text) + ": the radius must be a number above 0");
  col.radius = static_cast<float>(r);
  if (parts.size() > 1) col.offset = parse_vec3(parts[1], option);
  if (parts.size() > 2) col.tail = parse_vec3(parts[2], option);
  return col;
}

}  // namespace

const Clip* simulated_clip(const Scene& scene, const Clip* clip, double duration, double fps, bool off, Clip& storage) {
  if (off || (scene.springs.springs.empty() && scene.constraints.empty())) return clip;
  const procedural::SpringBoneModel model(scene);
  procedural::SimulateOptions o;
  o.fps = fps;
  o.duration = std::max(duration, 1 / fps);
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

Runner add_springs(CLI::App& app) {
  struct Opts {
    std::string file, out, name, center, gravity_dir = "0,-1,0";
    std::vector<std::string> chain, spheres, capsules;
    SpringJoint joint;
    bool json = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  app.require_subcommand(1);
  CLI::App* add =
      app.add_subcommand("add", "Add a spring (a chain of joints, its parameters and colliders) to a character");
  add_load_options(*add, &o->load, false);
  add->add_option("FILE", o->file, "The character (.glb, .gltf, .vrm)")->required();
  add->add_option("--chain", o->chain,
                  "The spring's joints from the top down, each below the one before (at least two)")
      ->required()
      ->expected(2, 1 << 16);
  add->add_option("--stiffness", o->joint.stiffness, "Pull back towards the rest direction (default 1)")
      ->check(CLI::Range(0.0, 1e6));
  add->add_option("--drag", o->joint.drag_force, "Damping of the motion, 0 to 1 (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  add->add_option("--gravity-power", o->joint.gravity_power, "Strength of gravity (default 0)")
      ->check(CLI::Range(0.0, 1e6));
  add->add_option("--gravity-dir", o->gravity_dir, "Direction of gravity X,Y,Z (default 0,-1,0)");
  add->add_option("--hit-radius", o->joint.hit_radius, "The joints' radius against colliders (default 0)")
      ->check(CLI::Range(0.0, 1e6));
  add->add_option("--center", o->center, "A node whose own motion the chain ignores (the first joint or above it)");
  add->add_option("--sphere", o->spheres, "A sphere collider NODE:RADIUS[:X,Y,Z] (offset in the node's space)")
      ->take_all();
  add->add_option("--capsule", o->capsules, "A capsule collider NODE:RADIUS:X,Y,Z:X,Y,Z (its two ends)")->take_all();
  add->add_option("--name", o->name, "The spring's name");
  add->add_option("--out", o->out, "Output (.glb, .gltf, .vrm)")->required();
  add->add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    require_gltf_out(o->out);
    Scene s = load_scene(o->file, o->load);
    o->joint.gravity_dir = parse_vec3(o->gravity_dir, "--gravity-dir");
    Spring spring;
    spring.name = o->name;
    for (const std::string& j : o->chain) {
      SpringJoint joint = o->joint;
      joint.node = node_named(s, j, "--chain");
      spring.joints.push_back(joint);
    }
    if (!o->center.empty()) spring.center = node_named(s, o->center, "--center");
    SpringColliderGroup group;
    group.name = o->name;
    for (const std::string& c : o->spheres) {
      group.colliders.push_back(static_cast<int>(s.springs.colliders.size()));
      s.springs.colliders.push_back(parse_collider(s, c, false, "--sphere"));
    }
    for (const std::string& c : o->capsules) {
      group.colliders.push_back(static_cast<int>(s.springs.colliders.size()));
      s.springs.colliders.push_back(parse_collider(s, c, true, "--capsule"));
    }
    if (!group.colliders.empty()) {
      spring.collider_groups.push_back(static_cast<int>(s.springs.groups.size()));
      s.springs.groups.push_back(std::move(group));
    }
    s.springs.springs.push_back(std::move(spring));
    check_spring_bones(s, o->file);
    save_gltf(s, o->out);
    const size_t index = s.springs.springs.size() - 1;
    if (o->json) {
      nlohmann::ordered_json j = {{"file", o->file},
                                  {"out", o->out},
                                  {"spring", index},
                                  {"joints", o->chain.size()},
                                  {"colliders", o->spheres.size() + o->capsules.size()}};
      print_json(j, 2, o->file);
    } else {
      std::printf("wrote %s (spring %zu: %zu joints, %zu colliders)\n", o->out.c_str(), index, o->chain.size(),
                  o->spheres.size() + o->capsules.size());
    }
    return 0;
  };
}

Runner add_constrain(CLI::App& app) {
  struct Opts {
    std::string file, out;
    std::vector<std::string> aim, roll, rotation;
    bool json = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load, false);
  app.add_option("FILE", o->file, "The character (.glb, .gltf, .vrm)")->required();
  app.add_option("--aim", o->aim,
                 "NODE,SOURCE,AXIS[,WEIGHT]: NODE turns its AXIS (+X, -X, +Y, -Y, +Z, -Z) towards SOURCE")
      ->take_all();
  app.add_option("--roll", o->roll, "NODE,SOURCE,AXIS[,WEIGHT]: NODE rolls about its AXIS (X, Y, Z) as SOURCE does")
      ->take_all();
  app.add_option("--rotation", o->rotation, "NODE,SOURCE[,WEIGHT]: NODE turns from its rest as SOURCE does")
      ->take_all();
  app.add_option("--out", o->out, "Output (.glb, .gltf, .vrm)")->required();
  app.add_flag("--json", o->json, "Print a JSON summary");
  return [o]() {
    require_gltf_out(o->out);
    Scene s = load_scene(o->file, o->load);
    auto parse = [&](const std::string& text, NodeConstraint::Kind kind, const std::string& option) {
      std::vector<std::string> parts;
      size_t start = 0;
      while (true) {
        const size_t comma = text.find(',', start);
        parts.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      const size_t axes = kind == NodeConstraint::Kind::Rotation ? 0 : 1;
      if (parts.size() < 2 + axes || parts.size() > 3 + axes)
        throw InputError(
            "", option,
            quoted_token(text) + (axes ? " is not NODE,SOURCE,AXIS[,WEIGHT]" : " is not NODE,SOURCE[,WEIGHT]"));
      NodeConstraint c;
      c.kind = kind;
      c.node = node_named(s, parts[0], option);
      c.source = node_named(s, parts[1], option);
      if (axes) {
        const std::vector<std::string> names = kind == NodeConstraint::Kind::Roll
                                                   ? std::vector<std::string>{"X", "Y", "Z"}
                                                   : std::vector<std::string>{"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
        const auto it = std::find(names.begin(), names.end(), parts[2]);
        if (it == names.end())
          throw InputError("", option, quoted_token(parts[2]) + " is not an axis (" + name_list(names) + ")");
        c.axis = static_cast<int>(it - names.begin());
      }
      if (parts.size() == 3 + axes) {
        const std::string& w = parts.back();
        char* end = nullptr;
        const double v = std::strtod(w.c_str(), &end);
        if (w.empty() || end != w.c_str() + w.size() || !(v >= 0 && v <= 1))
          throw InputError("", option, quoted_token(w) + ": the weight must be a number from 0 to 1");
        c.weight = static_cast<float>(v);
      }
      // One constraint a node: a new one replaces the node's old one.
      std::erase_if(s.constraints, [&](const NodeConstraint& k) { return k.node == c.node; });
      s.constraints.push_back(c);
    };
    for (const std::string& t : o->aim) parse(t, NodeConstraint::Kind::Aim, "--aim");
    for (const std::string& t : o->roll) parse(t, NodeConstraint::Kind::Roll, "--roll");
    for (const std::string& t : o->rotation) parse(t, NodeConstraint::Kind::Rotation, "--rotation");
    if (o->aim.empty() && o->roll.empty() && o->rotation.empty())
      throw InputError("", "--aim", "give at least one constraint (--aim, --roll or --rotation)");
    std::sort(s.constraints.begin(), s.constraints.end(),
              [](const NodeConstraint& a, const NodeConstraint& b) { return a.node < b.node; });
    check_spring_bones(s, o->file);
    save_gltf(s, o->out);
    if (o->json) {
      print_json({{"file", o->file}, {"out", o->out}, {"constraints", s.constraints.size()}}, 2, o->file);
    } else {
      std::printf("wrote %s (%zu node constraints)\n", o->out.c_str(), s.constraints.size());
    }
    return 0;
  };
}

}  // namespace animkit::cli
