#include "animkit/core/markers.h"

#include <algorithm>
#include <cctype>

namespace animkit {

int MarkerTrajectories::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

int MarkerTrajectories::missing(int marker) const {
  int n = 0;
  for (int f = 0; f < frame_count(); ++f) n += !valid(f, marker);
  return n;
}

double metres_per_unit(const std::string& units) {
  std::string u;
  for (char c : units)
    if (!std::isspace(static_cast<unsigned char>(c)))
      u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (u == "mm" || u == "millimeters" || u == "millimetres") return 0.001;
  if (u == "cm" || u == "centimeters" || u == "centimetres") return 0.01;
  if (u == "m" || u == "meters" || u == "metres") return 1.0;
  if (u == "in" || u == "inch" || u == "inches") return 0.0254;
  return 0;
}

MarkerTrajectories to_scene_frame(const MarkerTrajectories& m, double metres_per_unit, char up) {
  MarkerTrajectories out = m;
  const double s = 1.0 / metres_per_unit;
  for (int f = 0; f < m.frame_count(); ++f)
    for (int i = 0; i < m.marker_count(); ++i) {
      Eigen::Vector3d p = m.at(f, i);
      if (up == 'z') p = Eigen::Vector3d(p.x(), p.z(), -p.y());
      out.positions.block<1, 3>(f, 3 * i) = (s * p).transpose();
    }
  out.up_axis = 'y';
  return out;
}

}  // namespace animkit
