// animkit constrain IN [--aim NODE,SOURCE,AXIS[,W]] [--roll NODE,SOURCE,AXIS[,W]] [--rotation NODE,SOURCE[,W]]
//                   --out OUT [--json]
#include <algorithm>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "cli_common.h"

namespace animkit::cli {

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
