#include "animkit/io/gltf_spring_bones.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "animkit/core/error.h"
#include "animkit/io/gltf.h"

namespace animkit::detail {
namespace {

using json = nlohmann::json;
const std::string kBase = "extensions.VRMC_springBone";

std::string at(const std::string& path, const char* key, size_t i) {
  return path + "." + key + "[" + std::to_string(i) + "]";
}

struct Reader {
  const std::string& file;
  const Scene& scene;

  const json* member(const json& obj, const char* key, const std::string& path) const {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& object(const json& v, const std::string& path) const {
    if (!v.is_object()) throw InputError(file, path, "must be an object");
    return v;
  }
  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) throw InputError(file, path, "must be an array");
    return v;
  }
  int index(const json& v, size_t count, const std::string& path, const char* what) const {
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() >= static_cast<long long>(count))
      throw InputError(file, path,
                       std::string("must be the index of a ") + what + " (0 to " + std::to_string(count) + " - 1)");
    return static_cast<int>(v.get<long long>());
  }
  float number(const json& obj, const char* key, float fallback, const std::string& path, float lo, float hi) const {
    const json* v = member(obj, key, path);
    if (!v) return fallback;
    const std::string where = path + "." + key;
    if (!v->is_number()) throw InputError(file, where, "must be a number");
    const double d = v->get<double>();
    if (!std::isfinite(d) || d < lo || d > hi)
      throw InputError(
          file, where,
          std::to_string(d) + " is out of range (" + std::to_string(lo) + " to " + std::to_string(hi) + ")");
    return static_cast<float>(d);
  }
  Vec3 vec3(const json& obj, const char* key, const Vec3& fallback, const std::string& path) const {
    const json* v = member(obj, key, path);
    if (!v) return fallback;
    const std::string where = path + "." + key;
    if (!v->is_array() || v->size() != 3) throw InputError(file, where, "must be an array of 3 numbers");
    Vec3 r;
    for (int c = 0; c < 3; ++c) {
      const json& e = (*v)[c];
      if (!e.is_number() || !std::isfinite(e.get<double>()) || std::abs(e.get<double>()) > 1e6)
        throw InputError(file, where + "[" + std::to_string(c) + "]", "must be a finite number within ±1e6");
      r[c] = static_cast<float>(e.get<double>());
    }
    return r;
  }
  std::string name(const json& obj, const std::string& path) const {
    const json* v = member(obj, "name", path);
    if (!v) return "";
    if (!v->is_string()) throw InputError(file, path + ".name", "must be a string");
    return v->get<std::string>();
  }

  SpringBones read(const json& ext) const {
    SpringBones out;
    const size_t nodes = scene.nodes.size();
    if (const json* cs = member(ext, "colliders", kBase)) {
      array(*cs, kBase + ".colliders");
      for (size_t i = 0; i < cs->size(); ++i) {
        const std::string p = at(kBase, "colliders", i);
        const json& c = object((*cs)[i], p);
        SpringCollider col;
        const json* node = member(c, "node", p);
        if (!node) throw InputError(file, p + ".node", "is required");
        col.node = index(*node, nodes, p + ".node", "node");
        const json* shape = member(c, "shape", p);
        if (!shape) throw InputError(file, p + ".shape", "is required");
        object(*shape, p + ".shape");
        const json* sphere = member(*shape, "sphere", p);
        const json* capsule = member(*shape, "capsule", p);
        if (!sphere == !capsule) throw InputError(file, p + ".shape", "must hold exactly one of sphere and capsule");
        const std::string sp = p + ".shape." + (sphere ? "sphere" : "capsule");
        const json& s = object(sphere ? *sphere : *capsule, sp);
        col.shape = sphere ? SpringCollider::Shape::Sphere : SpringCollider::Shape::Capsule;
        col.offset = vec3(s, "offset", Vec3::Zero(), sp);
        col.radius = number(s, "radius", 0, sp, 0, 1e6);
        if (!(col.radius > 0)) throw InputError(file, sp + ".radius", "must be greater than 0");
        if (capsule) col.tail = vec3(s, "tail", Vec3::Zero(), sp);
        out.colliders.push_back(col);
      }
    }
    if (const json* gs = member(ext, "colliderGroups", kBase)) {
      array(*gs, kBase + ".colliderGroups");
      for (size_t i = 0; i < gs->size(); ++i) {
        const std::string p = at(kBase, "colliderGroups", i);
        const json& g = object((*gs)[i], p);
        SpringColliderGroup group;
        group.name = name(g, p);
        const json* list = member(g, "colliders", p);
        if (!list) throw InputError(file, p + ".colliders", "is required");
        array(*list, p + ".colliders");
        for (size_t k = 0; k < list->size(); ++k)
          group.colliders.push_back(index((*list)[k], out.colliders.size(), at(p, "colliders", k), "collider"));
        out.groups.push_back(std::move(group));
      }
    }
    if (const json* ss = member(ext, "springs", kBase)) {
      array(*ss, kBase + ".springs");
      for (size_t i = 0; i < ss->size(); ++i) {
        const std::string p = at(kBase, "springs", i);
        const json& s = object((*ss)[i], p);
        Spring spring;
        spring.name = name(s, p);
        const json* joints = member(s, "joints", p);
        if (!joints) throw InputError(file, p + ".joints", "is required");
        array(*joints, p + ".joints");
        for (size_t k = 0; k < joints->size(); ++k) {
          const std::string jp = at(p, "joints", k);
          const json& j = object((*joints)[k], jp);
          SpringJoint joint;
          const json* node = member(j, "node", jp);
          if (!node) throw InputError(file, jp + ".node", "is required");
          joint.node = index(*node, nodes, jp + ".node", "node");
          joint.hit_radius = number(j, "hitRadius", 0, jp, 0, 1e6);
          joint.stiffness = number(j, "stiffness", 1, jp, 0, 1e6);
          joint.gravity_power = number(j, "gravityPower", 0, jp, 0, 1e6);
          joint.gravity_dir = vec3(j, "gravityDir", Vec3(0, -1, 0), jp);
          joint.drag_force = number(j, "dragForce", 0.5f, jp, 0, 1);
          spring.joints.push_back(joint);
        }
        if (const json* groups = member(s, "colliderGroups", p)) {
          array(*groups, p + ".colliderGroups");
          for (size_t k = 0; k < groups->size(); ++k)
            spring.collider_groups.push_back(
                index((*groups)[k], out.groups.size(), at(p, "colliderGroups", k), "collider group"));
        }
        if (const json* center = member(s, "center", p)) spring.center = index(*center, nodes, p + ".center", "node");
        out.springs.push_back(std::move(spring));
      }
    }
    return out;
  }
};

bool is_below(const Scene& scene, int node, int ancestor) {
  for (int a = scene.nodes[node].parent, guard = 0; a >= 0 && guard <= static_cast<int>(scene.nodes.size());
       a = scene.nodes[a].parent, ++guard)
    if (a == ancestor) return true;
  return false;
}

}  // namespace

void check_spring_bones(const SpringBones& springs, const Scene& scene, const std::string& file) {
  const int nodes = static_cast<int>(scene.nodes.size());
  auto node_ok = [&](int n) { return n >= 0 && n < nodes; };
  for (size_t i = 0; i < springs.colliders.size(); ++i) {
    const SpringCollider& c = springs.colliders[i];
    const std::string p = at(kBase, "colliders", i);
    if (!node_ok(c.node)) throw InputError(file, p + ".node", "is not a node of the scene");
    if (!(c.radius > 0) || !std::isfinite(c.radius))
      throw InputError(file, p + ".shape", "the radius must be a finite number greater than 0");
    if (!c.offset.allFinite() || !c.tail.allFinite()) throw InputError(file, p + ".shape", "non-finite offset or tail");
  }
  for (size_t i = 0; i < springs.groups.size(); ++i)
    for (size_t k = 0; k < springs.groups[i].colliders.size(); ++k) {
      const int c = springs.groups[i].colliders[k];
      if (c < 0 || c >= static_cast<int>(springs.colliders.size()))
        throw InputError(file, at(at(kBase, "colliderGroups", i), "colliders", k), "is not a collider");
    }
  std::set<int> taken;  // a node is a joint of one spring at most
  for (size_t i = 0; i < springs.springs.size(); ++i) {
    const Spring& s = springs.springs[i];
    const std::string p = at(kBase, "springs", i);
    if (s.joints.empty()) throw InputError(file, p + ".joints", "has no joint");
    for (size_t k = 0; k < s.joints.size(); ++k) {
      const SpringJoint& j = s.joints[k];
      const std::string jp = at(p, "joints", k);
      if (!node_ok(j.node)) throw InputError(file, jp + ".node", "is not a node of the scene");
      if (!(std::isfinite(j.hit_radius) && j.hit_radius >= 0 && std::isfinite(j.stiffness) && j.stiffness >= 0 &&
            std::isfinite(j.gravity_power) && j.gravity_power >= 0 && std::isfinite(j.drag_force) &&
            j.drag_force >= 0 && j.drag_force <= 1 && j.gravity_dir.allFinite()))
        throw InputError(file, jp,
                         "hitRadius, stiffness and gravityPower must be finite and ≥ 0, dragForce from 0 to 1, "
                         "gravityDir finite");
      if (k > 0 && !is_below(scene, j.node, s.joints[k - 1].node))
        throw InputError(file, jp + ".node",
                         "node " + std::to_string(j.node) + " (\"" + scene.nodes[j.node].name +
                             "\") is not below node " + std::to_string(s.joints[k - 1].node) + " (\"" +
                             scene.nodes[s.joints[k - 1].node].name +
                             "\"), the joint before it: a spring is a chain from a node down its children");
      if (!taken.insert(j.node).second)
        throw InputError(file, jp + ".node",
                         "node " + std::to_string(j.node) +
                             " is a joint of an earlier spring (a node moves with one "
                             "spring at most)");
    }
    for (size_t k = 0; k < s.collider_groups.size(); ++k)
      if (s.collider_groups[k] < 0 || s.collider_groups[k] >= static_cast<int>(springs.groups.size()))
        throw InputError(file, at(p, "colliderGroups", k), "is not a collider group");
    if (s.center >= 0) {
      if (!node_ok(s.center)) throw InputError(file, p + ".center", "is not a node of the scene");
      if (s.center != s.joints[0].node && !is_below(scene, s.joints[0].node, s.center))
        throw InputError(file, p + ".center",
                         "node " + std::to_string(s.center) + " is neither the first joint nor one of its ancestors");
    }
  }
}

SpringBones read_spring_bones(const json& doc, const std::string& file, const Scene& scene) {
  const auto exts = doc.find("extensions");
  if (exts == doc.end() || !exts->is_object()) return {};
  const auto ext = exts->find("VRMC_springBone");
  if (ext == exts->end()) return {};
  const Reader r{file, scene};
  r.object(*ext, kBase);
  const auto version = ext->find("specVersion");
  if (version == ext->end() || !version->is_string() || version->get<std::string>() != "1.0") {
    warn(file + ": " + kBase + ".specVersion is not \"1.0\": the springs are not simulated (the extension is kept)");
    return {};
  }
  SpringBones out = r.read(*ext);
  check_spring_bones(out, scene, file);
  return out;
}

json spring_bones_json(const SpringBones& springs) {
  auto vec = [](const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); };
  json ext = json::object();
  ext["specVersion"] = "1.0";
  if (!springs.colliders.empty()) {
    json& cs = ext["colliders"] = json::array();
    for (const SpringCollider& c : springs.colliders) {
      json shape = {{"offset", vec(c.offset)}, {"radius", c.radius}};
      if (c.shape == SpringCollider::Shape::Capsule) shape["tail"] = vec(c.tail);
      cs.push_back(
          {{"node", c.node}, {"shape", {{c.shape == SpringCollider::Shape::Capsule ? "capsule" : "sphere", shape}}}});
    }
  }
  if (!springs.groups.empty()) {
    json& gs = ext["colliderGroups"] = json::array();
    for (const SpringColliderGroup& g : springs.groups) {
      json o = {{"colliders", g.colliders}};
      if (!g.name.empty()) o["name"] = g.name;
      gs.push_back(o);
    }
  }
  if (!springs.springs.empty()) {
    json& ss = ext["springs"] = json::array();
    for (const Spring& s : springs.springs) {
      json joints = json::array();
      for (const SpringJoint& j : s.joints)
        joints.push_back({{"node", j.node},
                          {"hitRadius", j.hit_radius},
                          {"stiffness", j.stiffness},
                          {"gravityPower", j.gravity_power},
                          {"gravityDir", vec(j.gravity_dir)},
                          {"dragForce", j.drag_force}});
      json o = {{"joints", joints}};
      if (!s.name.empty()) o["name"] = s.name;
      if (!s.collider_groups.empty()) o["colliderGroups"] = s.collider_groups;
      if (s.center >= 0) o["center"] = s.center;
      ss.push_back(o);
    }
  }
  return ext;
}

}  // namespace animkit::detail

namespace animkit::detail {
namespace {
const char* kind_name(NodeConstraint::Kind k) {
  return k == NodeConstraint::Kind::Roll ? "roll" : k == NodeConstraint::Kind::Aim ? "aim" : "rotation";
}
const char* const kRollAxes[] = {"X", "Y", "Z"};
const char* const kAimAxes[] = {"PositiveX", "NegativeX", "PositiveY", "NegativeY", "PositiveZ", "NegativeZ"};
std::string constraint_path(const NodeConstraint& c) {
  return "nodes[" + std::to_string(c.node) + "].extensions.VRMC_node_constraint.constraint." + kind_name(c.kind);
}
}  // namespace

std::vector<NodeConstraint> read_node_constraints(const json& doc, const std::string& file, const Scene& scene) {
  std::vector<NodeConstraint> out;
  const auto nodes = doc.find("nodes");
  if (nodes == doc.end() || !nodes->is_array()) return out;
  const Reader r{file, scene};
  for (size_t i = 0; i < nodes->size() && i < scene.nodes.size(); ++i) {
    const json& n = (*nodes)[i];
    if (!n.is_object()) continue;
    const auto exts = n.find("extensions");
    if (exts == n.end() || !exts->is_object()) continue;
    const auto ext = exts->find("VRMC_node_constraint");
    if (ext == exts->end()) continue;
    const std::string base = "nodes[" + std::to_string(i) + "].extensions.VRMC_node_constraint";
    r.object(*ext, base);
    const auto version = ext->find("specVersion");
    if (version == ext->end() || !version->is_string() || version->get<std::string>() != "1.0") {
      warn(file + ": " + base + ".specVersion is not \"1.0\": the constraint is not evaluated (it is kept)");
      continue;
    }
    const auto cj = ext->find("constraint");
    if (cj == ext->end()) throw InputError(file, base + ".constraint", "is required");
    r.object(*cj, base + ".constraint");
    NodeConstraint c;
    c.node = static_cast<int>(i);
    int kinds = 0;
    for (const auto kind : {NodeConstraint::Kind::Roll, NodeConstraint::Kind::Aim, NodeConstraint::Kind::Rotation})
      if (cj->contains(kind_name(kind))) {
        c.kind = kind;
        ++kinds;
      }
    if (kinds != 1) throw InputError(file, base + ".constraint", "must hold exactly one of roll, aim and rotation");
    const std::string p = base + ".constraint." + kind_name(c.kind);
    const json& body = r.object((*cj)[kind_name(c.kind)], p);
    const auto src = body.find("source");
    if (src == body.end()) throw InputError(file, p + ".source", "is required");
    c.source = r.index(*src, scene.nodes.size(), p + ".source", "node");
    if (c.source == c.node) throw InputError(file, p + ".source", "is the node itself");
    c.weight = r.number(body, "weight", 1, p, 0, 1);
    if (c.kind != NodeConstraint::Kind::Rotation) {
      const bool roll = c.kind == NodeConstraint::Kind::Roll;
      const char* key = roll ? "rollAxis" : "aimAxis";
      const auto axis = body.find(key);
      if (axis == body.end()) throw InputError(file, p + "." + key, "is required");
      const auto* names = roll ? kRollAxes : kAimAxes;
      const int count = roll ? 3 : 6;
      c.axis = -1;
      for (int a = 0; a < count && axis->is_string(); ++a)
        if (axis->get<std::string>() == names[a]) c.axis = a;
      if (c.axis < 0)
        throw InputError(file, p + "." + key,
                         roll ? "must be \"X\", \"Y\" or \"Z\""
                              : "must be PositiveX, NegativeX, PositiveY, NegativeY, PositiveZ or NegativeZ");
    }
    out.push_back(c);
  }
  check_node_constraints(out, scene, file);
  return out;
}

void check_node_constraints(const std::vector<NodeConstraint>& constraints, const Scene& scene,
                            const std::string& file) {
  const int n = static_cast<int>(scene.nodes.size());
  std::vector<int> of_node(n, -1);
  for (size_t i = 0; i < constraints.size(); ++i) {
    const NodeConstraint& c = constraints[i];
    if (c.node < 0 || c.node >= n || c.source < 0 || c.source >= n || c.source == c.node)
      throw InputError(file, constraint_path(c) + ".source", "must be another node of the scene");
    if (of_node[c.node] >= 0) throw InputError(file, constraint_path(c), "a node has one constraint at most");
    if (!(c.weight >= 0 && c.weight <= 1))
      throw InputError(file, constraint_path(c) + ".weight", "must be from 0 to 1");
    of_node[c.node] = static_cast<int>(i);
  }
  // What each constraint waits for (three-vrm's order): the constrained nodes on the way from
  // the root to its source, and for an aim to its parent. A cycle can have no order.
  std::vector<char> state(constraints.size(), 0);  // 0 new, 1 in progress, 2 done
  std::function<void(size_t)> visit = [&](size_t i) {
    if (state[i] == 2) return;
    if (state[i] == 1)
      throw InputError(file, constraint_path(constraints[i]) + ".source", "the constraints form a cycle");
    state[i] = 1;
    const NodeConstraint& c = constraints[i];
    std::vector<int> deps = {c.source};
    if (c.kind == NodeConstraint::Kind::Aim && scene.nodes[c.node].parent >= 0)
      deps.push_back(scene.nodes[c.node].parent);
    for (int d : deps)
      for (int a = d, guard = 0; a >= 0 && guard <= n; a = scene.nodes[a].parent, ++guard)
        if (of_node[a] >= 0) visit(static_cast<size_t>(of_node[a]));
    state[i] = 2;
  };
  for (size_t i = 0; i < constraints.size(); ++i) visit(i);
}

std::vector<std::pair<std::string, int>> read_vrm_humanoid(const json& doc, const std::string& file,
                                                           const Scene& scene) {
  std::vector<std::pair<std::string, int>> out;
  const auto exts = doc.find("extensions");
  if (exts == doc.end() || !exts->is_object()) return out;
  const Reader r{file, scene};
  std::set<std::string> seen;
  auto add = [&](const std::string& bone, const json& node, const std::string& path) {
    if (bone.empty() || bone.size() > 64) throw InputError(file, path, "a bone name of 1 to 64 characters");
    if (!seen.insert(bone).second) throw InputError(file, path, "the bone \"" + bone + "\" is given twice");
    out.emplace_back(bone, r.index(node, scene.nodes.size(), path + ".node", "node"));
  };
  if (const auto vrm = exts->find("VRMC_vrm"); vrm != exts->end()) {
    const std::string base = "extensions.VRMC_vrm.humanoid.humanBones";
    if (!vrm->is_object() || !vrm->contains("humanoid")) return out;
    const json& h = r.object((*vrm)["humanoid"], "extensions.VRMC_vrm.humanoid");
    if (!h.contains("humanBones")) return out;
    const json& bones = r.object(h["humanBones"], base);
    for (auto it = bones.begin(); it != bones.end(); ++it) {
      const std::string path = base + "." + it.key();
      const json& b = r.object(it.value(), path);
      if (!b.contains("node")) throw InputError(file, path + ".node", "is required");
      add(it.key(), b["node"], path);
    }
  } else if (const auto vrm0 = exts->find("VRM"); vrm0 != exts->end()) {
    const std::string base = "extensions.VRM.humanoid.humanBones";
    if (!vrm0->is_object() || !vrm0->contains("humanoid")) return out;
    const json& h = r.object((*vrm0)["humanoid"], "extensions.VRM.humanoid");
    if (!h.contains("humanBones")) return out;
    const json& bones = r.array(h["humanBones"], base);
    for (size_t i = 0; i < bones.size(); ++i) {
      const std::string path = base + "[" + std::to_string(i) + "]";
      const json& b = r.object(bones[i], path);
      if (!b.contains("bone") || !b["bone"].is_string()) throw InputError(file, path + ".bone", "must be a bone name");
      if (!b.contains("node")) throw InputError(file, path + ".node", "is required");
      add(b["bone"].get<std::string>(), b["node"], path);
    }
  }
  return out;
}

json node_constraint_json(const NodeConstraint& c) {
  json body = {{"source", c.source}, {"weight", c.weight}};
  if (c.kind == NodeConstraint::Kind::Roll) body["rollAxis"] = kRollAxes[std::clamp(c.axis, 0, 2)];
  if (c.kind == NodeConstraint::Kind::Aim) body["aimAxis"] = kAimAxes[std::clamp(c.axis, 0, 5)];
  return {{"specVersion", "1.0"}, {"constraint", {{kind_name(c.kind), body}}}};
}

}  // namespace animkit::detail

namespace animkit {
void check_spring_bones(const Scene& scene, const std::string& file) {
  detail::check_spring_bones(scene.springs, scene, file);
  detail::check_node_constraints(scene.constraints, scene, file);
}
}  // namespace animkit
