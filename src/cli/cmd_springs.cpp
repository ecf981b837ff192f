// animkit springs add IN --chain JOINT JOINT... [--stiffness K] [--drag D] [--gravity-power G]
//                  [--gravity-dir X,Y,Z] [--hit-radius R] [--center NODE] [--sphere NODE:R[:X,Y,Z]]
//                  [--capsule NODE:R:X,Y,Z:X,Y,Z] [--name N] --out OUT [--json]
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "cli_common.h"

namespace animkit::cli {
namespace {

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

}  // namespace animkit::cli
