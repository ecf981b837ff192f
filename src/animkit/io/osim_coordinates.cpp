// The OpenSim model in its own coordinates, and motions (.mot) in them as clips.
#include <cmath>
#include <map>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"

namespace animkit {
namespace {

std::string at_line(int line) { return "line " + std::to_string(line); }

}  // namespace

CoordinateModel osim_coordinate_model(const OsimModel& model, const Skeleton& sk, const std::string& file) {
  std::map<std::string, const OsimJoint*> joint_of;
  for (const OsimJoint& j : model.joints) joint_of[j.child_body] = &j;
  CoordinateModel out;
  out.joints.resize(sk.size());
  std::map<std::string, int> index;
  // Coordinates in skeleton order, each joint's in the file's order.
  for (int s = 0; s < sk.size(); ++s) {
    const OsimJoint& j = *joint_of.at(sk.names[s]);
    for (const OsimCoordinate& c : j.coordinates) {
      if (!index.emplace(c.name, static_cast<int>(out.coordinates.size())).second)
        throw InputError(file, at_line(c.line), "coordinate " + c.name + " is named twice in the model");
      Coordinate co;
      co.name = c.name;
      co.joint = s;
      co.default_value = c.default_value;
      co.min = c.min, co.max = c.max;
      co.clamped = c.clamped, co.locked = c.locked;
      co.rotational = false;
      out.coordinates.push_back(std::move(co));
    }
  }
  std::vector<char> drives(out.coordinates.size(), 0);
  for (int s = 0; s < sk.size(); ++s) {
    const OsimJoint& j = *joint_of.at(sk.names[s]);
    CoordinateJoint& cj = out.joints[s];
    // The skeleton joint's frame is M: local = (parent's M in its body)⁻¹ · F · X_FM.
    Eigen::Isometry3d parent_m = Eigen::Isometry3d::Identity();
    if (j.parent_body != "ground") parent_m = joint_of.at(j.parent_body)->child_offset;
    cj.before = parent_m.inverse() * j.parent_offset;
    for (const OsimAxis& a : j.axes) {
      CoordinateAxis ax;
      ax.rotation = a.rotation;
      ax.axis = a.axis;
      ax.function = a.function;
      if (!a.coordinate.empty()) {
        ax.coordinate = index.at(a.coordinate);  // the parser checked it is the joint's
        drives[ax.coordinate] = 1;
        // A coordinate that turns an axis is an angle (degrees in a .mot); one that only
        // slides, a length.
        if (a.rotation) out.coordinates[ax.coordinate].rotational = true;
      }
      cj.axes.push_back(std::move(ax));
    }
  }
  for (size_t c = 0; c < out.coordinates.size(); ++c)  // one that drives nothing: an angle, OpenSim's default
    if (!drives[c]) out.coordinates[c].rotational = true;
  // Couplers: each dependent coordinate driven by its independent one, in an order that
  // evaluates every independent coordinate first.
  for (const OsimCoupler& cp : model.couplers) {
    const auto d = index.find(cp.dependent), i = index.find(cp.independent);
    if (d == index.end() || i == index.end())
      throw InputError(file, at_line(cp.line),
                       "coupler " + cp.name + " names coordinate " +
                           quoted_token(d == index.end() ? cp.dependent : cp.independent) + ", which the model lacks");
    Coordinate& dep = out.coordinates[d->second];
    if (dep.independent >= 0)
      throw InputError(file, at_line(cp.line), "coordinate " + cp.dependent + " is coupled twice");
    if (d->second == i->second)
      throw InputError(file, at_line(cp.line), "coupler " + cp.name + " couples " + cp.dependent + " to itself");
    dep.independent = i->second;
    dep.coupling = cp.function;
  }
  std::vector<int> state(out.coordinates.size(), 0);  // 0 unvisited, 1 on the path, 2 done
  for (size_t start = 0; start < out.coordinates.size(); ++start) {
    std::vector<int> path;
    int k = static_cast<int>(start);
    while (k >= 0 && state[k] == 0) state[k] = 1, path.push_back(k), k = out.coordinates[k].independent;
    if (k >= 0 && state[k] == 1) {
      std::vector<std::string> names;
      for (int p : path) names.push_back(out.coordinates[p].name);
      int line = 0;
      for (const OsimCoupler& cp : model.couplers)
        if (cp.dependent == out.coordinates[path.front()].name) line = cp.line;
      throw InputError(file, at_line(line), "the coordinate couplers form a cycle: " + name_list(names));
    }
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      state[*it] = 2;
      if (out.coordinates[*it].independent >= 0) out.coupling_order.push_back(*it);
    }
  }
  return out;
}

Clip osim_motion_clip(const OsimModel& model, const Skeleton& sk, const StorageTable& motion,
                      const std::string& motion_file, const std::string& model_file) {
  const CoordinateModel cm = osim_coordinate_model(model, sk, model_file);
  std::vector<int> column_of(cm.coordinates.size(), -1);
  std::vector<std::string> unknown, missing;
  for (size_t k = 0; k < motion.labels.size(); ++k) {
    const int c = cm.find(motion.labels[k]);
    if (c < 0) unknown.push_back(motion.labels[k]);
    else column_of[c] = static_cast<int>(k);
  }
  for (size_t c = 0; c < cm.coordinates.size(); ++c)
    if (column_of[c] < 0 && cm.coordinates[c].free()) missing.push_back(cm.coordinates[c].name);
  if (!unknown.empty() || !missing.empty()) {
    std::string what = "the columns do not match " + model_file + "'s coordinates:";
    if (!unknown.empty()) what += " not in the model: " + name_list(unknown) + ";";
    if (!missing.empty()) what += " no column for: " + name_list(missing) + ";";
    what.pop_back();
    throw InputError(motion_file, "the column labels", what);
  }
  Clip clip;
  const size_t slash = motion_file.find_last_of("/\\");
  clip.name = motion_file.substr(slash == std::string::npos ? 0 : slash + 1);
  if (const size_t dot = clip.name.rfind('.'); dot != std::string::npos && dot > 0) clip.name.resize(dot);
  const int nj = sk.size();
  const size_t nt = motion.times.size();
  std::vector<Track> translation(nj), rotation(nj);
  for (int j = 0; j < nj; ++j) {
    translation[j].target = rotation[j].target = j;
    translation[j].path = TrackPath::Translation;
    rotation[j].path = TrackPath::Rotation;
    rotation[j].width = 4;
    for (Track* t : {&translation[j], &rotation[j]}) {
      t->interpolation = Interpolation::Linear;
      t->times.reserve(nt);
      t->values.reserve(nt * t->width);
    }
  }
  const double to_radians = motion.in_degrees ? M_PI / 180 : 1.0;
  Eigen::VectorXd q = cm.defaults();
  std::vector<Eigen::Isometry3d> locals;
  for (size_t r = 0; r < nt; ++r) {
    for (size_t c = 0; c < cm.coordinates.size(); ++c)
      if (column_of[c] >= 0)
        q[c] = motion.values(static_cast<Eigen::Index>(r), column_of[c]) * (cm.coordinates[c].rotational ? to_radians : 1.0);
    cm.local_transforms(q, locals);
    const float t = static_cast<float>(motion.times[r]);
    if (r > 0 && !(t > translation[0].times.back()))
      throw InputError(motion_file, "row " + std::to_string(r + 1),
                       "time " + std::to_string(motion.times[r]) + " is too close to the row before's for a clip's float times");
    for (int j = 0; j < nj; ++j) {
      const Eigen::Vector3d p = locals[j].translation();
      Eigen::Quaterniond rq(locals[j].linear());
      rq.normalize();
      if (!rotation[j].values.empty()) {  // the same hemisphere as the key before: no long way round
        const size_t b = rotation[j].values.size() - 4;
        const double dot = rq.x() * rotation[j].values[b] + rq.y() * rotation[j].values[b + 1] +
                           rq.z() * rotation[j].values[b + 2] + rq.w() * rotation[j].values[b + 3];
        if (dot < 0) rq.coeffs() = -rq.coeffs();
      }
      if (!p.allFinite() || !rq.coeffs().allFinite())
        throw InputError(motion_file, "row " + std::to_string(r + 1), "the model's pose is not finite there");
      translation[j].times.push_back(t);
      rotation[j].times.push_back(t);
      for (int k = 0; k < 3; ++k) translation[j].values.push_back(static_cast<float>(p[k]));
      for (int k = 0; k < 4; ++k) rotation[j].values.push_back(static_cast<float>(rq.coeffs()[k]));
    }
  }
  for (int j = 0; j < nj; ++j) {
    clip.tracks.push_back(std::move(translation[j]));
    clip.tracks.push_back(std::move(rotation[j]));
  }
  return clip;
}

}  // namespace animkit
