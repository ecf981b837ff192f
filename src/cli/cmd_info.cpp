// animkit info FILE [--json]
#include <charconv>
#include <cmath>
#include <algorithm>
#include <cstdio>

#include "animkit/core/error.h"

#include "animkit/core/file_io.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/io/trc.h"
#include "animkit/io/load.h"
#include "animkit/scene/pose.h"
#include "cli_common.h"

namespace animkit::cli {

// The node hierarchy, one node a line, children indented under their parent; skin joints
// marked "*", mesh holders "[mesh N]". Long trees stop after kMaxLines.
static void print_node_tree(const Scene& s, const nlohmann::ordered_json& j) {
  constexpr size_t kMaxLines = 400;
  std::vector<std::vector<int>> children(s.nodes.size());
  std::vector<int> roots;
  for (size_t i = 0; i < s.nodes.size(); ++i)
    (s.nodes[i].parent < 0 ? roots : children[s.nodes[i].parent]).push_back(static_cast<int>(i));
  std::printf("tree (* a skin's joint):\n");
  std::vector<std::pair<int, int>> stack;  // node, depth
  for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.emplace_back(*r, 1);
  size_t lines = 0;
  while (!stack.empty()) {
    const auto [n, depth] = stack.back();
    stack.pop_back();
    if (++lines > kMaxLines) {
      std::printf("  ... %zu more nodes (info --json lists them all)\n", s.nodes.size() - kMaxLines);
      return;
    }
    const Node& node = s.nodes[n];
    std::string line(2 * static_cast<size_t>(depth), ' ');
    line += node.name.empty() ? "(node " + std::to_string(n) + ")" : node.name;
    if (j["nodes"][n]["joint"].get<bool>()) line += " *";
    if (node.mesh >= 0) line += " [mesh " + std::to_string(node.mesh) + "]";
    std::printf("%s\n", line.c_str());
    for (auto c = children[n].rbegin(); c != children[n].rend(); ++c) stack.emplace_back(*c, depth + 1);
  }
}

static nlohmann::ordered_json describe(const Scene& s) {
  using json = nlohmann::ordered_json;
  json j;
  j["file"] = s.source;
  j["format"] = s.format;
  std::vector<char> is_joint(s.nodes.size(), 0);
  for (const Skin& sk : s.skins)
    for (int n : sk.joints) is_joint[n] = 1;
  json nodes = json::array();
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const Node& n = s.nodes[i];
    json jn = {{"index", i}, {"name", n.name}, {"parent", n.parent}, {"joint", bool(is_joint[i])}};
    if (n.mesh >= 0) jn["mesh"] = n.mesh;
    if (n.skin >= 0) jn["skin"] = n.skin;
    nodes.push_back(jn);
  }
  j["nodes"] = nodes;
  j["node_count"] = s.nodes.size();
  // The scene's size at rest (info reads cage rigs' structure only: their nodes then).
  if (const RestBounds b = rest_bounds(s, s.cages.empty()); !b.box.isEmpty()) {
    const Vec3 lo = b.box.min(), hi = b.box.max(), size = hi - lo;
    j["bounds"] = {{"min", {lo.x(), lo.y(), lo.z()}},
                   {"max", {hi.x(), hi.y(), hi.z()}},
                   {"size", {size.x(), size.y(), size.z()}},
                   {"of", b.of_meshes ? "meshes" : "nodes"}};
  }
  j["joint_count"] = std::count(is_joint.begin(), is_joint.end(), 1);
  json skins = json::array();
  for (const Skin& sk : s.skins) skins.push_back({{"name", sk.name}, {"joints", sk.joints.size()}});
  j["skins"] = skins;
  json clips = json::array();
  for (const Clip& c : s.clips)
    clips.push_back({{"name", c.name},
                     {"start", c.start_time()},
                     {"end", c.end_time()},
                     {"duration", c.duration()},
                     {"channels", c.tracks.size()}});
  j["clips"] = clips;
  json meshes = json::array();
  for (size_t mi = 0; mi < s.meshes.size(); ++mi) {
    const Mesh& m = s.meshes[mi];
    size_t nv = 0, nt = 0;
    int max_influences = 0;
    for (const Primitive& p : m.primitives) {
      nv += p.vertex_count();
      nt += p.triangle_count();
      max_influences = std::max(max_influences, p.influences.per_vertex);
    }
    bool skinned = false;
    for (const Node& n : s.nodes) skinned |= n.mesh == static_cast<int>(mi) && n.skin >= 0;
    meshes.push_back({{"name", m.name},
                      {"primitives", m.primitives.size()},
                      {"vertices", nv},
                      {"triangles", nt},
                      {"morph_targets", m.target_count()},
                      {"skinned", skinned},
                      {"influence_slots", max_influences}});
  }
  j["meshes"] = meshes;
  json cages = json::array();
  for (const CageBinding& b : s.cages)
    cages.push_back(
        {{"node", b.node},
         {"mesh", s.nodes[b.node].mesh},
         {"cage_node", b.cage_node},
         {"cage_mesh", b.cage_node >= 0 && b.cage_node < int(s.nodes.size()) ? s.nodes[b.cage_node].mesh : -1},
         {"method", to_string(b.method)}});
  j["cages"] = cages;
  json springs = json::array();
  for (const Spring& sp : s.springs.springs) {
    json joints = json::array();
    for (const SpringJoint& jt : sp.joints) joints.push_back(s.nodes[jt.node].name);
    springs.push_back({{"name", sp.name},
                       {"joints", joints},
                       {"collider_groups", sp.collider_groups},
                       {"center", sp.center >= 0 ? json(s.nodes[sp.center].name) : json(nullptr)}});
  }
  json colliders = json::array();
  for (const SpringCollider& c : s.springs.colliders)
    colliders.push_back({{"node", s.nodes[c.node].name},
                         {"shape", c.shape == SpringCollider::Shape::Capsule ? "capsule" : "sphere"},
                         {"radius", c.radius}});
  j["springs"] = springs;
  j["spring_colliders"] = colliders;
  json constraints = json::array();
  for (const NodeConstraint& c : s.constraints) {
    static const char* const kAim[] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    static const char* const kRoll[] = {"X", "Y", "Z"};
    json o = {{"node", s.nodes[c.node].name},
              {"kind", c.kind == NodeConstraint::Kind::Aim    ? "aim"
                       : c.kind == NodeConstraint::Kind::Roll ? "roll"
                                                              : "rotation"},
              {"source", s.nodes[c.source].name},
              {"weight", c.weight}};
    if (c.kind == NodeConstraint::Kind::Aim) o["axis"] = kAim[std::clamp(c.axis, 0, 5)];
    if (c.kind == NodeConstraint::Kind::Roll) o["axis"] = kRoll[std::clamp(c.axis, 0, 2)];
    constraints.push_back(o);
  }
  j["constraints"] = constraints;
  return j;
}

static int info_markers(const std::string& path, bool as_json) {
  const bool c3d = file_extension(path) == ".c3d";
  C3dFile file;
  const MarkerTrajectories m = c3d ? (file = load_c3d(path)).markers : load_trc(path);
  int total_gaps = 0;
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (int i = 0; i < m.marker_count(); ++i) {
    total_gaps += m.missing(i);
    markers.push_back({{"name", m.names[i]}, {"missing_frames", m.missing(i)}});
  }
  const double duration = m.frame_count() > 1 ? (m.frame_count() - 1) / m.rate : 0.0;
  if (as_json) {
    nlohmann::ordered_json j = {{"file", path},
                                {"format", c3d ? "C3D" : "TRC"},
                                {"markers", m.marker_count()},
                                {"frames", m.frame_count()},
                                {"first_frame", m.first_frame},
                                {"rate", m.rate},
                                {"duration", duration},
                                {"units", m.source_units},
                                {"gaps", total_gaps},
                                {"marker_list", markers}};
    if (c3d) j["processor"] = std::string(1, file.processor);
    print_json(j, 2, path);
  } else {
    std::printf("%s: %s%s\nmarkers: %d, frames: %d from %d at %.6g Hz (%.4g s), units %s\ngaps: %d of %lld samples\n",
                path.c_str(), c3d ? "C3D" : "TRC",
                c3d ? (std::string(" (") +
                       (file.processor == 'I'   ? "Intel"
                        : file.processor == 'D' ? "DEC"
                                                : "MIPS") +
                       ")")
                          .c_str()
                    : "",
                m.marker_count(), m.frame_count(), m.first_frame, m.rate, duration, m.source_units.c_str(), total_gaps,
                static_cast<long long>(m.frame_count()) * m.marker_count());
  }
  return 0;
}

static int info_bvh(const std::string& path, bool as_json) {
  const BvhData b = load_bvh(path);
  int joints = 0, end_sites = 0;
  nlohmann::ordered_json jj = nlohmann::ordered_json::array();
  for (const BvhJoint& j : b.joints) {
    (j.end_site ? end_sites : joints)++;
    std::string ch;
    for (BvhChannel c : j.channels) {
      static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
      // Appended piecewise: `(…) + std::string(…)` trips GCC 12's -Wrestrict false positive.
      if (!ch.empty()) ch += ' ';
      ch += names[static_cast<int>(c)];
    }
    jj.push_back({{"name", j.name}, {"parent", j.parent}, {"end_site", j.end_site}, {"channels", ch}});
  }
  const double duration = b.frame_count() > 0 ? (b.frame_count() - 1) * b.frame_time : 0.0;
  if (as_json) {
    nlohmann::ordered_json j = {{"file", path},
                                {"format", "BVH"},
                                {"joint_count", joints},
                                {"end_sites", end_sites},
                                {"channels", b.channel_count},
                                {"frames", b.frame_count()},
                                {"frame_time", b.frame_time},
                                {"fps", 1.0 / b.frame_time},
                                {"duration", duration},
                                {"joints", jj}};
    print_json(j, 2, path);
  } else {
    std::printf("%s: BVH\njoints: %d (+%d End Sites), channels: %d\nframes: %d at %.7g s (%.4g fps), duration %.4g s\n",
                path.c_str(), joints, end_sites, b.channel_count, b.frame_count(), b.frame_time, 1.0 / b.frame_time,
                duration);
  }
  return 0;
}

// An Acclaim skeleton (.asf) or motion (.amc, with its skeleton): units, bones and their dof,
// frames. An infinite limit is null in the JSON.
static int info_acclaim(const std::string& path, const LoadOptions& load, bool as_json) {
  const bool motion = file_extension(path) == ".amc";
  const std::string skeleton = motion ? find_asf_for_amc(path, load.asf) : path;
  const AsfData asf = load_asf(skeleton);
  std::optional<AmcData> amc;
  if (motion) amc = load_amc(path, asf);
  int end_nodes = 0;
  for (const AsfBone& b : asf.bones) end_nodes += b.children.empty();
  auto dofs = [](const std::vector<AsfDof>& d) {
    std::string s;
    for (AsfDof x : d) s.append(s.empty() ? "" : " ").append(to_string(x));
    return s;
  };
  auto axes = [](const std::array<int, 3>& a) {
    return std::string{char('X' + a[0]), char('X' + a[1]), char('X' + a[2])};
  };
  const double duration = amc ? (amc->frame_count() - 1) / load.amc_fps : 0.0;
  if (as_json) {
    using json = nlohmann::ordered_json;
    auto limit = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json bones = json::array();
    for (const AsfBone& b : asf.bones) {
      json limits = json::array();
      for (const auto& [lo, hi] : b.limits) limits.push_back({limit(lo), limit(hi)});
      bones.push_back({{"name", b.name},
                       {"parent", b.parent < 0 ? "root" : asf.bones[b.parent].name},
                       {"length", b.length},
                       {"direction", {b.direction.x(), b.direction.y(), b.direction.z()}},
                       {"axis", {b.axis.x(), b.axis.y(), b.axis.z()}},
                       {"axis_order", axes(b.axis_order)},
                       {"dof", dofs(b.dof)},
                       {"limits", limits}});
    }
    json j = {{"file", path},
              {"format", motion ? "Acclaim AMC" : "Acclaim ASF"},
              {"skeleton", skeleton},
              {"version", asf.version},
              {"name", asf.name},
              {"units",
               {{"mass", asf.mass},
                {"length", asf.length},
                {"metres_per_unit", asf.metres_per_unit()},
                {"angle", asf.degrees ? "deg" : "rad"}}},
              {"root",
               {{"order", dofs(asf.root.order)},
                {"axis", axes(asf.root.axis_order)},
                {"position", {asf.root.position.x(), asf.root.position.y(), asf.root.position.z()}},
                {"orientation", {asf.root.orientation.x(), asf.root.orientation.y(), asf.root.orientation.z()}}}},
              {"bone_count", asf.bones.size()},
              {"end_nodes", end_nodes},
              {"dof_count", asf.dof_count()},
              {"bones", bones}};
    if (amc) {
      j["frames"] = amc->frame_count();
      j["first_frame"] = amc->first_frame;
      j["fully_specified"] = amc->fully_specified;
      j["angle"] = amc->degrees ? "deg" : "rad";
      j["fps"] = load.amc_fps;
      j["duration"] = duration;
    }
    print_json(j, 2, path);
    return 0;
  }
  std::printf("%s: Acclaim %s%s (ASF %s \"%s\")\n", path.c_str(), motion ? "AMC, skeleton " : "ASF",
              motion ? skeleton.c_str() : "", asf.version.c_str(), asf.name.c_str());
  std::printf("bones: %zu (+ root, %d end nodes), degrees of freedom: %d (root %s)\n", asf.bones.size(), end_nodes,
              asf.dof_count(), dofs(asf.root.order).c_str());
  std::printf("units: length %.6g (a unit is 1/%.6g in = %.6g m), angles in %s\n", asf.length, asf.length,
              asf.metres_per_unit(), asf.degrees ? "degrees" : "radians");
  if (amc)
    std::printf("frames: %d (%d to %d%s) in %s at %.6g fps (the AMC holds no rate: --amc-fps), duration %.4g s\n",
                amc->frame_count(), amc->first_frame, amc->first_frame + amc->frame_count() - 1,
                amc->fully_specified ? ", fully specified" : "", amc->degrees ? "degrees" : "radians", load.amc_fps,
                duration);
  return 0;
}

Runner add_info(CLI::App& app) {
  struct Opts {
    std::string file;
    bool json = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene, model or marker file (.gltf, .glb, .bvh, .osim, .asf, .amc, .c3d, .trc)")
      ->required();
  app.add_flag("--json", o->json, "Print one JSON object");
  return [o]() {
    const std::string ext = file_extension(o->file);
    if (ext == ".bvh") return info_bvh(o->file, o->json);
    if (ext == ".asf" || ext == ".amc") return info_acclaim(o->file, o->load, o->json);
    if (ext == ".c3d" || ext == ".trc") return info_markers(o->file, o->json);
    o->load.bind_cages = false;
    const Scene s = load_scene(o->file, o->load);  // the structure; no cage coordinates needed
    const nlohmann::ordered_json j = describe(s);
    if (o->json) {
      print_json(j, 2, o->file);
      return 0;
    }
    std::printf("%s: %s\n", s.source.c_str(), s.format.c_str());
    std::printf("nodes: %zu (%d joints in %zu skin(s))\n", s.nodes.size(), j["joint_count"].get<int>(), s.skins.size());
    if (j.contains("bounds")) {
      const auto& b = j["bounds"];
      std::printf("size: %.4g x %.4g x %.4g (x, y, z of the rest pose's %s), from (%.4g, %.4g, %.4g) to (%.4g, %.4g, %.4g)\n",
                  b["size"][0].get<double>(), b["size"][1].get<double>(), b["size"][2].get<double>(),
                  b["of"].get<std::string>().c_str(), b["min"][0].get<double>(), b["min"][1].get<double>(),
                  b["min"][2].get<double>(), b["max"][0].get<double>(), b["max"][1].get<double>(),
                  b["max"][2].get<double>());
    }
    print_node_tree(s, j);
    for (size_t i = 0; i < s.clips.size(); ++i)
      std::printf("clip %zu \"%s\": %.4g s (%.4g to %.4g), %zu channels\n", i, s.clips[i].name.c_str(),
                  s.clips[i].duration(), s.clips[i].start_time(), s.clips[i].end_time(), s.clips[i].tracks.size());
    for (const auto& m : j["meshes"])
      std::printf("mesh \"%s\": %zu primitive(s), %zu vertices, %zu triangles, %zu morph targets, %s\n",
                  m["name"].get<std::string>().c_str(), m["primitives"].get<size_t>(), m["vertices"].get<size_t>(),
                  m["triangles"].get<size_t>(), m["morph_targets"].get<size_t>(),
                  m["skinned"].get<bool>() ? "skinned" : "not skinned");
    for (const auto& sp : j["springs"]) {
      std::string chain;
      for (const auto& n : sp["joints"]) chain += (chain.empty() ? "" : " > ") + n.get<std::string>();
      std::printf("spring \"%s\": %s (%zu collider groups%s)\n", sp["name"].get<std::string>().c_str(), chain.c_str(),
                  sp["collider_groups"].size(),
                  sp["center"].is_null() ? "" : (", center " + sp["center"].get<std::string>()).c_str());
    }
    if (!j["spring_colliders"].empty()) std::printf("spring colliders: %zu\n", j["spring_colliders"].size());
    for (const auto& c : j["constraints"])
      std::printf("constraint: %s follows %s (%s%s%s, weight %.3g)\n", c["node"].get<std::string>().c_str(),
                  c["source"].get<std::string>().c_str(), c["kind"].get<std::string>().c_str(),
                  c.contains("axis") ? " " : "", c.contains("axis") ? c["axis"].get<std::string>().c_str() : "",
                  c["weight"].get<double>());
    for (const auto& c : j["cages"])
      std::printf("cage rig: node %d (mesh %d) follows the cage node %d (mesh %d), %s coordinates\n",
                  c["node"].get<int>(), c["mesh"].get<int>(), c["cage_node"].get<int>(), c["cage_mesh"].get<int>(),
                  c["method"].get<std::string>().c_str());
    return 0;
  };
}

}  // namespace animkit::cli
