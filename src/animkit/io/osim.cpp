#include "animkit/io/osim.h"

#include "animkit/io/marker_set.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include "animkit/core/error.h"
#include "animkit/core/euler.h"
#include "animkit/core/file_io.h"
#include "animkit/curves/cubic_spline.h"
#include "animkit/io/xml.h"

namespace animkit {
namespace {

struct Context {
  const std::string& file;
  [[noreturn]] void fail(const XmlNode& at, const std::string& what) const {
    throw InputError(file, "line " + std::to_string(at.line) + " <" + at.name + ">", what);
  }
};

// Whitespace-separated finite numbers of an element's text.
std::vector<double> numbers(const Context& c, const XmlNode& n) {
  std::vector<double> out;
  const std::string& s = n.text;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) ++i;
    if (i >= s.size()) break;
    size_t e = i;
    while (e < s.size() && !(s[e] == ' ' || s[e] == '\t' || s[e] == '\n' || s[e] == '\r')) ++e;
    const char* b = s.data() + i + (s[i] == '+' ? 1 : 0);
    double v;
    const auto r = std::from_chars(b, s.data() + e, v);
    if (r.ec != std::errc() || r.ptr != s.data() + e || !std::isfinite(v))
      c.fail(n, "\"" + s.substr(i, e - i) + "\" is not a finite number");
    out.push_back(v);
    i = e;
  }
  return out;
}

Eigen::Vector3d vec3(const Context& c, const XmlNode& parent, const char* name) {
  const XmlNode* n = parent.child(name);
  if (!n) c.fail(parent, std::string("has no <") + name + ">");
  const std::vector<double> v = numbers(c, *n);
  if (v.size() != 3) c.fail(*n, "expected 3 numbers, found " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

const XmlNode& required(const Context& c, const XmlNode& parent, const char* name) {
  const XmlNode* n = parent.child(name);
  if (!n) c.fail(parent, std::string("has no <") + name + ">");
  return *n;
}

std::string trimmed(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// "/bodyset/femur_r" → "femur_r", "/ground" → "ground".
std::string body_of_path(const Context& c, const XmlNode& n) {
  const std::string p = trimmed(n.text);
  if (p == "/ground" || p == "ground") return "ground";
  const std::string prefix = "/bodyset/";
  if (p.compare(0, prefix.size(), prefix) == 0 && p.size() > prefix.size() &&
      p.find('/', prefix.size()) == std::string::npos)
    return p.substr(prefix.size());
  c.fail(n, "frame path \"" + p + "\" is not /ground or /bodyset/BODY");
}

// OpenSim's orientation: body-fixed X-Y-Z Euler angles, radians.
Eigen::Quaterniond body_fixed_xyz(const Eigen::Vector3d& a) { return quaternion_from_euler(a, EulerAxes{0, 1, 2}); }

// A TransformAxis function at x.
double function_value(const Context& c, const XmlNode& f, double x, int depth = 0) {
  if (depth > 8) c.fail(f, "functions nest too deep");
  if (f.name == "Constant") {
    const std::vector<double> v = numbers(c, required(c, f, "value"));
    if (v.size() != 1) c.fail(f, "<value> must hold one number");
    return v[0];
  }
  if (f.name == "LinearFunction") {
    const std::vector<double> v = numbers(c, required(c, f, "coefficients"));
    if (v.size() != 2) c.fail(f, "<coefficients> must hold 2 numbers (slope, intercept)");
    return v[0] * x + v[1];
  }
  if (f.name == "MultiplierFunction") {
    const std::vector<double> s = numbers(c, required(c, f, "scale"));
    if (s.size() != 1) c.fail(f, "<scale> must hold one number");
    const XmlNode& inner = required(c, f, "function");
    if (inner.children.size() != 1) c.fail(inner, "must hold exactly one function");
    return s[0] * function_value(c, inner.children[0], x, depth + 1);
  }
  if (f.name == "SimmSpline" || f.name == "NaturalCubicSpline") {
    const std::vector<double> xs = numbers(c, required(c, f, "x")), ys = numbers(c, required(c, f, "y"));
    if (xs.size() != ys.size() || xs.size() < 2) c.fail(f, "needs as many <y> as <x> values, at least 2");
    for (size_t k = 1; k < xs.size(); ++k)
      if (!(xs[k] > xs[k - 1])) c.fail(f, "<x> must increase");
    // SIMM's spline and the natural one differ only in their end conditions, which matter
    // little at the default coordinate values inside the range.
    const Eigen::VectorXd t = Eigen::Map<const Eigen::VectorXd>(xs.data(), static_cast<Eigen::Index>(xs.size()));
    const Eigen::MatrixXd v = Eigen::Map<const Eigen::VectorXd>(ys.data(), static_cast<Eigen::Index>(ys.size()));
    return curves::natural_cubic_spline(t, v).value(x)[0];
  }
  c.fail(f, "function type " + f.name + " is not supported (Constant, LinearFunction, MultiplierFunction, SimmSpline)");
}

// The joint's frames: <frames> PhysicalOffsetFrame children, or the bodies themselves.
struct Frame {
  std::string body;
  Eigen::Isometry3d in_body = Eigen::Isometry3d::Identity();
};

Frame resolve_frame(const Context& c, const XmlNode& joint, const char* socket) {
  const XmlNode& s = required(c, joint, socket);
  const std::string ref = trimmed(s.text);
  if (const XmlNode* frames = joint.child("frames"))
    for (const XmlNode& f : frames->children)
      if (f.name == "PhysicalOffsetFrame" && f.attribute("name") && *f.attribute("name") == ref) {
        Frame out;
        out.body = body_of_path(c, required(c, f, "socket_parent"));
        out.in_body.translation() = vec3(c, f, "translation");
        out.in_body.linear() = body_fixed_xyz(vec3(c, f, "orientation")).toRotationMatrix();
        return out;
      }
  Frame out;
  out.body = body_of_path(c, s);  // a body directly
  return out;
}

// M in F at the coordinates' default values: CustomJoint's SpatialTransform (translations along
// their axes in F, then the three rotations body-fixed in order); other joint types have no
// offset at their default (zero) coordinates.
Eigen::Isometry3d default_motion(const Context& c, const XmlNode& joint) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const XmlNode* st = joint.child("SpatialTransform");
  if (joint.name != "CustomJoint" || !st) return X;
  std::map<std::string, double> defaults;
  if (const XmlNode* coords = joint.child("coordinates"))
    for (const XmlNode& k : coords->children)
      if (k.name == "Coordinate" && k.attribute("name")) {
        double v = 0;
        if (const XmlNode* d = k.child("default_value")) {
          const std::vector<double> n = numbers(c, *d);
          if (n.size() != 1) c.fail(*d, "must hold one number");
          v = n[0];
        }
        defaults[*k.attribute("name")] = v;
      }
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  for (const XmlNode& ax : st->children) {
    if (ax.name != "TransformAxis") continue;
    const std::string* an = ax.attribute("name");
    if (!an) c.fail(ax, "has no name");
    const std::string coord = trimmed(ax.child("coordinates") ? ax.child("coordinates")->text : "");
    if (coord.find(' ') != std::string::npos) c.fail(ax, "axes driven by several coordinates are not supported");
    double x = 0;
    if (!coord.empty()) {
      const auto it = defaults.find(coord);
      if (it == defaults.end()) c.fail(ax, "coordinate \"" + coord + "\" is not one of the joint's");
      x = it->second;
    }
    const Eigen::Vector3d axis = vec3(c, ax, "axis");
    if (!(axis.norm() > 0)) c.fail(ax, "the axis is zero");
    const XmlNode* fn = nullptr;
    for (const XmlNode& k : ax.children)
      if (k.name != "coordinates" && k.name != "axis") fn = &k;
    const double value = fn ? function_value(c, *fn, x) : 0.0;
    if (an->compare(0, 8, "rotation") == 0)
      r = r * Eigen::AngleAxisd(value, axis.normalized());
    else if (an->compare(0, 11, "translation") == 0)
      t += value * axis.normalized();
    else
      c.fail(ax, "axis name \"" + *an + "\" is neither rotationN nor translationN");
  }
  X.translation() = t;
  X.linear() = r.toRotationMatrix();
  return X;
}

const XmlNode* find_set(const XmlNode& model, const char* set) {
  const XmlNode* s = model.child(set);
  return s ? s->child("objects") : nullptr;
}

}  // namespace

OsimModel parse_osim(const char* text, size_t size, const std::string& file) {
  const Context c{file};
  const XmlNode doc = parse_xml(text, size, file);
  if (doc.name != "OpenSimDocument") c.fail(doc, "not an OpenSim document (the root element is <" + doc.name + ">)");
  if (const std::string* v = doc.attribute("Version"); v && std::atoi(v->c_str()) < 40000)
    c.fail(doc, "OpenSim document version " + *v + ": only OpenSim 4 models (40000 and later) are read");
  const XmlNode& m = required(c, doc, "Model");
  OsimModel out;
  if (const std::string* n = m.attribute("name")) out.name = *n;
  if (const XmlNode* bodies = find_set(m, "BodySet"))
    for (const XmlNode& b : bodies->children)
      if (b.name == "Body") {
        if (!b.attribute("name")) c.fail(b, "a body has no name");
        out.bodies.push_back(*b.attribute("name"));
      }
  if (const XmlNode* joints = find_set(m, "JointSet"))
    for (const XmlNode& j : joints->children) {
      OsimJoint jt;
      jt.type = j.name;
      jt.line = j.line;
      if (!j.attribute("name")) c.fail(j, "a joint has no name");
      jt.name = *j.attribute("name");
      const Frame f = resolve_frame(c, j, "socket_parent_frame"), mf = resolve_frame(c, j, "socket_child_frame");
      jt.parent_body = f.body;
      jt.parent_offset = f.in_body;
      jt.child_body = mf.body;
      jt.child_offset = mf.in_body;
      jt.default_motion = default_motion(c, j);
      out.joints.push_back(std::move(jt));
    }
  if (const XmlNode* markers = find_set(m, "MarkerSet"))
    for (const XmlNode& k : markers->children)
      if (k.name == "Marker") {
        OsimMarker mk;
        if (!k.attribute("name")) c.fail(k, "a marker has no name");
        mk.name = *k.attribute("name");
        mk.body = body_of_path(c, required(c, k, "socket_parent_frame"));
        mk.location = vec3(c, k, "location");
        out.markers.push_back(std::move(mk));
      }
  if (out.bodies.empty()) c.fail(m, "the model has no bodies");
  return out;
}

OsimModel load_osim(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_osim(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

std::vector<std::pair<std::string, double>> parse_osim_marker_weights(const char* text, size_t size,
                                                                      const std::string& file) {
  const Context c{file};
  const XmlNode doc = parse_xml(text, size, file);
  std::vector<std::pair<std::string, double>> out;
  std::vector<const XmlNode*> stack{&doc};
  while (!stack.empty()) {  // every IKMarkerTask, depth first
    const XmlNode& n = *stack.back();
    stack.pop_back();
    for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back(&*it);
    if (n.name != "IKMarkerTask") continue;
    if (!n.attribute("name")) c.fail(n, "a task has no name");
    double w = 1;
    if (const XmlNode* wn = n.child("weight")) {
      const std::vector<double> v = numbers(c, *wn);
      if (v.size() != 1 || !weight_in_range(v[0]))
        c.fail(*wn, "the weight must be one number: 0 (left out) or from 1e-9 to 1e9");
      w = v[0];
    }
    if (const XmlNode* a = n.child("apply")) {
      const std::string t = trimmed(a->text);
      if (t != "true" && t != "false") c.fail(*a, "must be true or false, not \"" + t + "\"");
      if (t == "false") w = 0;
    }
    out.emplace_back(*n.attribute("name"), w);
  }
  if (out.empty()) c.fail(doc, "no IKMarkerTask in the file");
  return out;
}

std::vector<std::pair<std::string, double>> load_osim_marker_weights(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_osim_marker_weights(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

Scene osim_to_scene(const OsimModel& model, const std::string& file) {
  // Each body's joint (the one that has it as child).
  std::map<std::string, const OsimJoint*> joint_of;
  for (const OsimJoint& j : model.joints) {
    if (j.child_body == "ground")
      throw InputError(file, "line " + std::to_string(j.line), "joint " + j.name + " has the ground as its child");
    if (!joint_of.emplace(j.child_body, &j).second)
      throw InputError(file, "line " + std::to_string(j.line),
                       "body " + j.child_body + " is the child of two joints (closed loops are not supported)");
  }
  std::map<std::string, int> known;
  for (const std::string& b : model.bodies) known[b] = 0;
  for (const OsimJoint& j : model.joints)
    for (const std::string* b : {&j.parent_body, &j.child_body})
      if (*b != "ground" && !known.count(*b))
        throw InputError(file, "line " + std::to_string(j.line),
                         "joint " + j.name + " names body \"" + *b + "\", which the BodySet lacks");
  Scene scene;
  scene.source = file;
  scene.format = "OpenSim model (.osim)";
  std::map<std::string, int> index;  // body → node
  // Parents first, breadth-first from the ground (O(n log n), whatever the file's order).
  std::map<std::string, std::vector<const OsimJoint*>> joints_from;  // parent body → its joints, in file order
  for (const OsimJoint& j : model.joints) joints_from[j.parent_body].push_back(&j);
  std::vector<const OsimJoint*> queue = joints_from["ground"];
  for (size_t q = 0; q < queue.size(); ++q) {
    const OsimJoint& j = *queue[q];
    const bool root = j.parent_body == "ground";
    // The child's joint frame M in the parent's skeleton frame (the parent's own M; the
    // ground's frame for a root): (parent M in parent body)⁻¹ · F · X_FM.
    Eigen::Isometry3d parent_m = Eigen::Isometry3d::Identity();
    if (!root) parent_m = joint_of.at(j.parent_body)->child_offset;
    const Eigen::Isometry3d local = parent_m.inverse() * j.parent_offset * j.default_motion;
    Transform t;
    t.translation = local.translation().cast<float>();
    t.rotation = Quat(Eigen::Quaterniond(local.linear()).normalized().cast<float>());
    Node node;
    node.name = j.child_body;
    node.parent = root ? -1 : index.at(j.parent_body);
    node.local = t;
    index[j.child_body] = static_cast<int>(scene.nodes.size());
    scene.nodes.push_back(std::move(node));
    if (auto it = joints_from.find(j.child_body); it != joints_from.end())
      queue.insert(queue.end(), it->second.begin(), it->second.end());
  }
  if (queue.size() != model.joints.size())
    for (const OsimJoint& j : model.joints)
      if (!index.count(j.child_body))
        throw InputError(file, "line " + std::to_string(j.line),
                         "joint " + j.name + " does not connect body " + j.child_body + " to the ground");
  if (scene.nodes.empty()) throw InputError(file, "JointSet", "no joint connects a body to the ground");
  scene.build_skeleton();  // parents first: joint i is node i
  return scene;
}

std::vector<OsimMarkerPlacement> osim_marker_placements(const OsimModel& model, const Skeleton& sk,
                                                        const std::string& file) {
  std::map<std::string, const OsimJoint*> joint_of;
  for (const OsimJoint& j : model.joints) joint_of[j.child_body] = &j;
  std::vector<OsimMarkerPlacement> out;
  for (const OsimMarker& m : model.markers) {
    const int j = sk.find(m.body);
    if (j < 0 || !joint_of.count(m.body))
      throw InputError(file, "MarkerSet", "marker " + m.name + " is on body \"" + m.body + "\", which no joint moves");
    // Body frame → the body's joint frame M (the skeleton joint's frame).
    out.push_back({m.name, j, joint_of.at(m.body)->child_offset.inverse() * m.location});
  }
  return out;
}

}  // namespace animkit
