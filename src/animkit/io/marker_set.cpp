#include "animkit/io/marker_set.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <unordered_set>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/json_input.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit {

int MarkerSet::find(const std::string& name) const {
  for (size_t i = 0; i < markers.size(); ++i)
    if (markers[i].name == name) return static_cast<int>(i);
  return -1;
}

MarkerSet parse_marker_set(const std::string& text, const Skeleton& skeleton, const std::string& file) {
  const nlohmann::json j = detail::parse_json_document(text, file);
  if (!j.is_object() || !j.contains("markers") || !j["markers"].is_array())
    throw InputError(file, "markers", "expected an object with a \"markers\" array");
  MarkerSet set;
  std::unordered_set<std::string> seen;
  const auto& arr = j["markers"];
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string where = "markers[" + std::to_string(i) + "]";
    const auto& m = arr[i];
    if (!m.is_object() || !m.contains("name") || !m["name"].is_string() || !m.contains("joint") ||
        !m["joint"].is_string())
      throw InputError(file, where, "needs string fields \"name\" and \"joint\"");
    MarkerSpec s;
    s.name = m["name"].get<std::string>();
    s.joint_name = m["joint"].get<std::string>();
    if (!seen.insert(s.name).second) throw InputError(file, where + ".name", "duplicate marker \"" + s.name + "\"");
    s.joint = skeleton.find(s.joint_name);
    if (s.joint < 0) throw InputError(file, where + ".joint", "the skeleton has no joint \"" + s.joint_name + "\"");
    for (const char* key : {"offset", "guess"}) {
      if (!m.contains(key) || m[key].is_null()) continue;
      const auto& o = m[key];
      if (!o.is_array() || o.size() != 3 || !o[0].is_number() || !o[1].is_number() || !o[2].is_number())
        throw InputError(file, where + "." + key, "must be three numbers");
      Eigen::Vector3d v(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
      if (!v.allFinite()) throw InputError(file, where + "." + key, "must be finite");
      // Squared residuals must stay finite: no marker sits a billion kilometres from its joint.
      if (v.cwiseAbs().maxCoeff() > 1e12)
        throw InputError(file, where + "." + key, "is beyond animkit's limit of 1e12 skeleton units");
      (std::string(key) == "offset" ? s.offset : s.guess) = v;
    }
    if (m.contains("weight")) {
      // 0 leaves a marker out; beyond a factor of 1e9 either way a weight makes the others vanish.
      if (!m["weight"].is_number() || !weight_in_range(m["weight"].get<double>()))
        throw InputError(file, where + ".weight", "must be 0 (left out) or a number from 1e-9 to 1e9");
      s.weight = m["weight"].get<double>();
    }
    set.markers.push_back(std::move(s));
  }
  if (set.markers.empty()) throw InputError(file, "markers", "is empty");
  return set;
}

MarkerSet load_marker_set(const std::string& path, const Skeleton& skeleton) {
  const auto bytes = read_file_bytes(path);
  return parse_marker_set(std::string(bytes.begin(), bytes.end()), skeleton, path);
}

std::string format_marker_set(const MarkerSet& set) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const MarkerSpec& m : set.markers) {
    nlohmann::ordered_json o = {{"name", m.name}, {"joint", m.joint_name}};
    if (m.offset) {
      // Six decimals in skeleton units: far below marker noise.
      auto r = [](double v) { return std::round(v * 1e6) / 1e6; };
      o["offset"] = {r(m.offset->x()), r(m.offset->y()), r(m.offset->z())};
    }
    if (m.guess && !m.offset) o["guess"] = {m.guess->x(), m.guess->y(), m.guess->z()};
    o["weight"] = m.weight;
    arr.push_back(o);
  }
  return nlohmann::ordered_json({{"markers", arr}}).dump(2) + "\n";
}

std::vector<int> bind_markers(const MarkerSet& set, const MarkerTrajectories& t, const std::string& file) {
  std::vector<int> column(set.markers.size(), -1);
  int bound = 0;
  std::vector<std::string> missing, unused;
  std::unordered_map<std::string, int> in_take, in_set;
  for (size_t k = 0; k < t.names.size(); ++k) in_take.emplace(t.names[k], static_cast<int>(k));
  for (size_t i = 0; i < set.markers.size(); ++i) in_set.emplace(set.markers[i].name, static_cast<int>(i));
  for (size_t i = 0; i < set.markers.size(); ++i) {
    const auto it = in_take.find(set.markers[i].name);
    column[i] = it == in_take.end() ? -1 : it->second;
    if (column[i] >= 0)
      ++bound;
    else
      missing.push_back(set.markers[i].name);
  }
  if (bound == 0) throw InputError(file, "markers", "the marker set names none of the file's markers");
  if (!missing.empty())
    warn(file + ": the file has no marker(s) " + name_list(missing) + " of the marker set; they are ignored");
  for (const std::string& n : t.names)
    if (!in_set.count(n)) unused.push_back(n);
  if (!unused.empty()) warn(file + ": marker(s) " + name_list(unused) + " are not in the marker set and are ignored");
  return column;
}

MarkerSet marker_set_from_osim(const OsimModel& model, const Skeleton& skeleton, const std::string& file) {
  MarkerSet set;
  for (const OsimMarkerPlacement& p : osim_marker_placements(model, skeleton, file)) {
    MarkerSpec m;
    m.name = p.name;
    m.joint = p.joint;
    m.joint_name = skeleton.names[p.joint];
    m.offset = p.offset;
    set.markers.push_back(std::move(m));
  }
  return set;
}

std::vector<std::string> apply_marker_weights(MarkerSet& set,
                                              const std::vector<std::pair<std::string, double>>& weights) {
  std::vector<std::string> unknown;
  double sum = 0;
  int positive = 0;
  for (const auto& [name, w] : weights)
    if (set.find(name) >= 0 && w > 0) sum += w, ++positive;
  const double scale = positive ? positive / sum : 1.0;
  for (const auto& [name, w] : weights) {
    const int i = set.find(name);
    if (i < 0)
      unknown.push_back(name);
    else
      set.markers[i].weight = w * scale;
  }
  return unknown;
}

}  // namespace animkit
