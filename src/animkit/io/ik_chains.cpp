// The IK chain description file (../shared/bench/ik/chains.json; format in its README).
#include "animkit/io/ik_chains.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/json_input.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit {

namespace {

using json = nlohmann::json;

struct JsonReader {
  std::string file;

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(file, where, what);
  }

  const json& member(const json& obj, const char* key, const std::string& where) const {
    if (!obj.is_object() || !obj.contains(key)) fail(where, std::string("missing \"") + key + "\"");
    return obj[key];
  }
  double number(const json& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(where, "expected a finite number");
    return d;
  }
  Eigen::Vector3d vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3) fail(where, "expected 3 numbers");
    return {number(v[0], where + "[0]"), number(v[1], where + "[1]"), number(v[2], where + "[2]")};
  }
  /// A placement: quat_xyzw when given (exact), else rpy.
  Eigen::Quaterniond rotation(const json& origin, const std::string& where) const {
    if (origin.contains("quat_xyzw")) {
      const json& q = origin["quat_xyzw"];
      if (!q.is_array() || q.size() != 4) fail(where + ".quat_xyzw", "expected 4 numbers");
      Eigen::Quaterniond r(number(q[3], where + ".quat_xyzw[3]"), number(q[0], where + ".quat_xyzw[0]"),
                           number(q[1], where + ".quat_xyzw[1]"), number(q[2], where + ".quat_xyzw[2]"));
      if (std::abs(r.norm() - 1) > 1e-6) fail(where + ".quat_xyzw", "not a unit quaternion");
      return r.normalized();
    }
    if (origin.contains("rpy")) {
      const Eigen::Vector3d rpy = vec3(origin["rpy"], where + ".rpy");
      return ik::quaternion_from_rpy(rpy[0], rpy[1], rpy[2]);
    }
    return Eigen::Quaterniond::Identity();
  }
};

}  // namespace

std::vector<ik::ChainDescription> load_ik_chains(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  const json doc = detail::parse_json_document(bytes.data(), bytes.size(), path);
  JsonReader r{path};
  const json& chains = r.member(doc, "chains", "");
  if (!chains.is_array()) r.fail("chains", "expected an array");
  std::vector<ik::ChainDescription> out;
  for (size_t c = 0; c < chains.size(); ++c) {
    const std::string cw = "chains[" + std::to_string(c) + "]";
    const json& cj = chains[c];
    ik::ChainDescription d;
    const json& name = r.member(cj, "name", cw);
    if (!name.is_string()) r.fail(cw + ".name", "expected a string");
    d.name = name.get<std::string>();
    const json& joints = r.member(cj, "joints", cw);
    if (!joints.is_array() || joints.empty()) r.fail(cw + ".joints", "expected a non-empty array");
    for (size_t i = 0; i < joints.size(); ++i) {
      const std::string jw = cw + ".joints[" + std::to_string(i) + "]";
      const json& jj = joints[i];
      ik::ChainJoint j;
      if (jj.contains("name") && jj["name"].is_string()) j.name = jj["name"].get<std::string>();
      const json& type = r.member(jj, "type", jw);
      if (type == "revolute" || type == "continuous")
        j.prismatic = false;
      else if (type == "prismatic")
        j.prismatic = true;
      else
        r.fail(jw + ".type", "expected \"revolute\", \"continuous\" or \"prismatic\"");
      j.axis = r.vec3(r.member(jj, "axis", jw), jw + ".axis");
      if (!(j.axis.norm() > 1e-12)) r.fail(jw + ".axis", "zero axis");
      j.axis.normalize();
      if (jj.contains("origin")) {
        const json& o = jj["origin"];
        if (o.contains("xyz")) j.origin_xyz = r.vec3(o["xyz"], jw + ".origin.xyz");
        j.origin_rotation = r.rotation(o, jw + ".origin");
      }
      if (jj.contains("lower")) j.lower = r.number(jj["lower"], jw + ".lower");
      if (jj.contains("upper")) j.upper = r.number(jj["upper"], jw + ".upper");
      if (!(j.lower <= j.upper)) r.fail(jw, "lower limit exceeds upper limit");
      d.joints.push_back(std::move(j));
    }
    if (cj.contains("tip")) {
      const json& t = cj["tip"];
      if (t.contains("xyz")) d.tip_xyz = r.vec3(t["xyz"], cw + ".tip.xyz");
      d.tip_rotation = r.rotation(t, cw + ".tip");
    }
    if (cj.contains("dof") && (!cj["dof"].is_number_integer() || cj["dof"].get<size_t>() != d.joints.size()))
      r.fail(cw + ".dof", "does not match the number of joints");
    if (cj.contains("seed_mid")) {
      const json& s = cj["seed_mid"];
      if (!s.is_array() || s.size() != d.joints.size()) r.fail(cw + ".seed_mid", "expected one number per joint");
      for (size_t i = 0; i < s.size(); ++i)
        d.seed_mid.push_back(r.number(s[i], cw + ".seed_mid[" + std::to_string(i) + "]"));
    }
    if (cj.contains("targets_file") && cj["targets_file"].is_string())
      d.targets_file = cj["targets_file"].get<std::string>();
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace animkit
