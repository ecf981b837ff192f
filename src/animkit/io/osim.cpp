#include "animkit/io/osim.h"

#include "animkit/io/marker_set.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include "animkit/core/error.h"
#include "animkit/core/euler.h"
#include "animkit/core/file_io.h"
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

// A TransformAxis or coupler function.
CoordinateFunction parse_function(const Context& c, const XmlNode& f, int depth = 0) {
  if (depth > 8) c.fail(f, "functions nest too deep");
  auto knots = [&](std::vector<double>* xs, std::vector<double>* ys) {
    *xs = numbers(c, required(c, f, "x"));
    *ys = numbers(c, required(c, f, "y"));
    if (xs->size() != ys->size() || xs->size() < 2) c.fail(f, "needs as many <y> as <x> values, at least 2");
    for (size_t k = 1; k < xs->size(); ++k)
      if (!((*xs)[k] > (*xs)[k - 1])) c.fail(f, "<x> must increase");
  };
  if (f.name == "Constant") {
    const std::vector<double> v = numbers(c, required(c, f, "value"));
    if (v.size() != 1) c.fail(f, "<value> must hold one number");
    return CoordinateFunction::constant(v[0]);
  }
  if (f.name == "LinearFunction") {
    const std::vector<double> v = numbers(c, required(c, f, "coefficients"));
    if (v.size() != 2) c.fail(f, "<coefficients> must hold 2 numbers (slope, intercept)");
    return CoordinateFunction::linear(v[0], v[1]);
  }
  if (f.name == "PolynomialFunction") {
    std::vector<double> v = numbers(c, required(c, f, "coefficients"));
    if (v.empty() || v.size() > 64) c.fail(f, "<coefficients> must hold 1 to 64 numbers");
    return CoordinateFunction::polynomial(std::move(v));
  }
  if (f.name == "MultiplierFunction") {
    const std::vector<double> s = numbers(c, required(c, f, "scale"));
    if (s.size() != 1) c.fail(f, "<scale> must hold one number");
    const XmlNode& inner = required(c, f, "function");
    if (inner.children.size() != 1) c.fail(inner, "must hold exactly one function");
    CoordinateFunction g = parse_function(c, inner.children[0], depth + 1);
    g.scale *= s[0];
    return g;
  }
  if (f.name == "SimmSpline" || f.name == "NaturalCubicSpline" || f.name == "PiecewiseLinearFunction") {
    std::vector<double> xs, ys;
    knots(&xs, &ys);
    if (f.name == "SimmSpline") return CoordinateFunction::simm_spline(xs, ys);
    if (f.name == "NaturalCubicSpline") return CoordinateFunction::natural_spline(xs, ys);
    return CoordinateFunction::piecewise_linear(xs, ys);
  }
  c.fail(f, "function type " + f.name +
                " is not supported (Constant, LinearFunction, PolynomialFunction, MultiplierFunction, SimmSpline, "
                "NaturalCubicSpline, PiecewiseLinearFunction)");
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

// Coordinates beyond this are no joint's (radians or metres; models write ±99999.9 for "free").
constexpr double kMaxCoordinate = 1e6;

bool flag(const Context& c, const XmlNode& parent, const char* name) {
  const XmlNode* n = parent.child(name);
  if (!n) return false;
  const std::string t = trimmed(n->text);
  if (t != "true" && t != "false") c.fail(*n, "must be true or false, not \"" + t + "\"");
  return t == "true";
}

std::vector<OsimCoordinate> parse_coordinates(const Context& c, const XmlNode& joint) {
  std::vector<OsimCoordinate> out;
  const XmlNode* coords = joint.child("coordinates");
  if (!coords) return out;
  for (const XmlNode& k : coords->children) {
    if (k.name != "Coordinate") continue;
    if (!k.attribute("name")) c.fail(k, "a coordinate has no name");
    OsimCoordinate co;
    co.name = *k.attribute("name");
    co.line = k.line;
    if (const XmlNode* d = k.child("default_value")) {
      const std::vector<double> n = numbers(c, *d);
      if (n.size() != 1) c.fail(*d, "must hold one number");
      if (std::abs(n[0]) > kMaxCoordinate) c.fail(*d, "a coordinate's default beyond ±1e6 (radians or metres)");
      co.default_value = n[0];
    }
    if (const XmlNode* r = k.child("range")) {
      const std::vector<double> n = numbers(c, *r);
      if (n.size() != 2) c.fail(*r, "must hold two numbers (min max)");
      if (n[0] > n[1]) c.fail(*r, "coordinate " + co.name + ": the range's min is above its max");
      if (std::abs(n[0]) > kMaxCoordinate || std::abs(n[1]) > kMaxCoordinate)
        c.fail(*r, "a coordinate's range beyond ±1e6 (radians or metres)");
      co.min = n[0], co.max = n[1];
    }
    co.clamped = flag(c, k, "clamped");
    co.locked = flag(c, k, "locked");
    out.push_back(std::move(co));
  }
  return out;
}

// The joint's axes: CustomJoint's SpatialTransform as written; the other joint types as the
// axes they stand for, each driven by the joint's coordinates in order (OpenSim's definitions:
// a PinJoint turns about F's Z, a SliderJoint slides along X, a Universal turns about X then Y,
// Ball and Gimbal joints about X, Y, Z body-fixed, a FreeJoint as a Ball plus translations
// along X, Y, Z, a PlanarJoint about Z and along X and Y; a WeldJoint has none).
std::vector<OsimAxis> parse_axes(const Context& c, const XmlNode& joint, const std::vector<OsimCoordinate>& coords) {
  std::vector<OsimAxis> out;
  auto known = [&](const std::string& name) {
    for (const OsimCoordinate& k : coords)
      if (k.name == name) return true;
    return false;
  };
  if (joint.name == "CustomJoint") {
    const XmlNode* st = joint.child("SpatialTransform");
    if (!st) return out;
    for (const XmlNode& ax : st->children) {
      if (ax.name != "TransformAxis") continue;
      const std::string* an = ax.attribute("name");
      if (!an) c.fail(ax, "has no name");
      OsimAxis a;
      a.line = ax.line;
      if (an->compare(0, 8, "rotation") == 0)
        a.rotation = true;
      else if (an->compare(0, 11, "translation") == 0)
        a.rotation = false;
      else
        c.fail(ax, "axis name \"" + *an + "\" is neither rotationN nor translationN");
      a.coordinate = trimmed(ax.child("coordinates") ? ax.child("coordinates")->text : "");
      if (a.coordinate.find_first_of(" \t\r\n") != std::string::npos)
        c.fail(ax, "axes driven by several coordinates are not supported");
      if (!a.coordinate.empty() && !known(a.coordinate))
        c.fail(ax, "coordinate \"" + a.coordinate + "\" is not one of the joint's");
      const Eigen::Vector3d axis = vec3(c, ax, "axis");
      if (!(axis.norm() > 1e-12)) c.fail(ax, "the axis is zero");
      a.axis = axis.normalized();
      const XmlNode* fn = nullptr;
      for (const XmlNode& k : ax.children)
        if (k.name != "coordinates" && k.name != "axis") fn = &k;
      if (fn && fn->name == "function") {  // OpenSim 4.x wraps it: <function><LinearFunction>
        if (fn->children.size() != 1) c.fail(*fn, "must hold exactly one function");
        fn = &fn->children[0];
      }
      // No function: OpenSim's default, the identity of the coordinate; 0 without one.
      a.function = fn ? parse_function(c, *fn) : a.coordinate.empty() ? CoordinateFunction::constant(0)
                                                                        : CoordinateFunction::identity();
      out.push_back(std::move(a));
    }
    return out;
  }
  struct Axis {
    bool rotation;
    int dim;
  };
  std::vector<Axis> layout;
  if (joint.name == "PinJoint") layout = {{true, 2}};
  else if (joint.name == "SliderJoint") layout = {{false, 0}};
  else if (joint.name == "UniversalJoint") layout = {{true, 0}, {true, 1}};
  else if (joint.name == "BallJoint" || joint.name == "GimbalJoint") layout = {{true, 0}, {true, 1}, {true, 2}};
  else if (joint.name == "FreeJoint")
    layout = {{true, 0}, {true, 1}, {true, 2}, {false, 0}, {false, 1}, {false, 2}};
  else if (joint.name == "PlanarJoint") layout = {{true, 2}, {false, 0}, {false, 1}};
  else if (joint.name == "WeldJoint") layout = {};
  else
    c.fail(joint, "joint type " + joint.name +
                      " is not supported (CustomJoint, PinJoint, SliderJoint, UniversalJoint, BallJoint, GimbalJoint, "
                      "FreeJoint, PlanarJoint, WeldJoint)");
  if (coords.empty() && !layout.empty()) {
    // A joint that lists no coordinates gets OpenSim's own: JOINT_coord_0, _1, ...
    const std::string name = joint.attribute("name") ? *joint.attribute("name") : joint.name;
    for (size_t k = 0; k < layout.size(); ++k) {
      OsimAxis a;
      a.rotation = layout[k].rotation;
      a.axis = Eigen::Vector3d::Unit(layout[k].dim);
      a.coordinate = name + "_coord_" + std::to_string(k);
      a.line = joint.line;
      out.push_back(std::move(a));
    }
    return out;
  }
  if (coords.size() != layout.size())
    c.fail(joint, "a " + joint.name + " has " + std::to_string(layout.size()) + " coordinates, this one " +
                      std::to_string(coords.size()));
  for (size_t k = 0; k < layout.size(); ++k) {
    OsimAxis a;
    a.rotation = layout[k].rotation;
    a.axis = Eigen::Vector3d::Unit(layout[k].dim);
    a.coordinate = coords[k].name;
    a.line = joint.line;
    out.push_back(std::move(a));
  }
  return out;
}

// M in F at the coordinates' default values.
Eigen::Isometry3d default_motion(const std::vector<OsimCoordinate>& coords, const std::vector<OsimAxis>& axes) {
  CoordinateJoint j;
  Eigen::VectorXd q(coords.size());
  for (size_t k = 0; k < coords.size(); ++k) q[k] = coords[k].default_value;
  for (const OsimAxis& a : axes) {
    int index = -1;
    for (size_t k = 0; k < coords.size(); ++k)
      if (coords[k].name == a.coordinate) index = static_cast<int>(k);
    j.axes.push_back({a.rotation, a.axis, index, a.function});
  }
  return coordinate_joint_motion(j, q);
}

std::vector<OsimCoupler> parse_couplers(const Context& c, const XmlNode& model) {
  std::vector<OsimCoupler> out;
  const XmlNode* set = model.child("ConstraintSet");
  const XmlNode* objects = set ? set->child("objects") : nullptr;
  if (!objects) return out;
  for (const XmlNode& k : objects->children) {
    if (k.name != "CoordinateCouplerConstraint") continue;
    if (k.child("isEnforced") && !flag(c, k, "isEnforced")) continue;
    if (flag(c, k, "isDisabled")) continue;  // OpenSim 3's spelling
    OsimCoupler cp;
    cp.line = k.line;
    if (const std::string* n = k.attribute("name")) cp.name = *n;
    cp.independent = trimmed(required(c, k, "independent_coordinate_names").text);
    if (cp.independent.empty() || cp.independent.find_first_of(" \t\r\n") != std::string::npos)
      c.fail(k, "a coupler needs exactly one independent coordinate");
    cp.dependent = trimmed(required(c, k, "dependent_coordinate_name").text);
    const XmlNode& f = required(c, k, "coupled_coordinates_function");
    if (f.children.size() != 1) c.fail(f, "must hold exactly one function");
    cp.function = parse_function(c, f.children[0]);
    out.push_back(std::move(cp));
  }
  return out;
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
      jt.coordinates = parse_coordinates(c, j);
      jt.axes = parse_axes(c, j, jt.coordinates);
      if (jt.coordinates.empty())
        for (const OsimAxis& a : jt.axes)
          if (!a.coordinate.empty()) jt.coordinates.push_back({a.coordinate, 0, -INFINITY, INFINITY, false, false, j.line});
      jt.default_motion = default_motion(jt.coordinates, jt.axes);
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
  out.couplers = parse_couplers(c, m);
  if (out.bodies.empty()) c.fail(m, "the model has no bodies");
  return out;
}

OsimModel load_osim(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_osim(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

namespace {

// Every element named `task` anywhere in the document, depth first, as (its name, its weight:
// <weight> in 0 or 1e-9..1e9, 0 when <apply> is false), each handed to `each` with its node.
template <class Each>
void for_each_task(const Context& c, const XmlNode& doc, const char* task, Each&& each) {
  std::vector<const XmlNode*> stack{&doc};
  while (!stack.empty()) {
    const XmlNode& n = *stack.back();
    stack.pop_back();
    for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back(&*it);
    if (n.name != task) continue;
    if (!n.attribute("name")) c.fail(n, "a task has no name");
    double w = 1;
    if (const XmlNode* wn = n.child("weight")) {
      const std::vector<double> v = numbers(c, *wn);
      if (v.size() != 1 || !weight_in_range(v[0]))
        c.fail(*wn, "the weight must be one number: 0 (left out) or from 1e-9 to 1e9");
      w = v[0];
    }
    if (n.child("apply") && !flag(c, n, "apply")) w = 0;
    each(n, *n.attribute("name"), w);
  }
}

}  // namespace

std::vector<std::pair<std::string, double>> parse_osim_marker_weights(const char* text, size_t size,
                                                                      const std::string& file) {
  const Context c{file};
  const XmlNode doc = parse_xml(text, size, file);
  std::vector<std::pair<std::string, double>> out;
  for_each_task(c, doc, "IKMarkerTask", [&](const XmlNode&, const std::string& name, double w) { out.emplace_back(name, w); });
  if (out.empty()) c.fail(doc, "no IKMarkerTask in the file");
  return out;
}

std::vector<OsimCoordinateTask> parse_osim_coordinate_tasks(const char* text, size_t size, const std::string& file) {
  const Context c{file};
  const XmlNode doc = parse_xml(text, size, file);
  std::vector<OsimCoordinateTask> out;
  for_each_task(c, doc, "IKCoordinateTask", [&](const XmlNode& n, const std::string& name, double w) {
    OsimCoordinateTask t;
    t.name = name;
    t.weight = w;
    const std::string type = n.child("value_type") ? trimmed(n.child("value_type")->text) : "default_value";
    if (type == "manual_value") {
      const std::vector<double> v = numbers(c, required(c, n, "value"));
      if (v.size() != 1) c.fail(n, "<value> must hold one number");
      t.default_value = false;
      t.value = v[0];
    } else if (type != "default_value") {
      c.fail(n, "value_type " + type + " is not supported (default_value, manual_value)");
    }
    out.push_back(std::move(t));
  });
  return out;
}

std::vector<OsimCoordinateTask> load_osim_coordinate_tasks(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_osim_coordinate_tasks(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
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
  // Whatever a verb does with the model, its coordinates must make sense (names, couplers).
  (void)osim_coordinate_model(model, scene.skeleton, file);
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
