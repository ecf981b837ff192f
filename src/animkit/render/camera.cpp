#include "animkit/render/camera.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "animkit/core/error.h"

namespace animkit::render {

void Bounds3::add(const Vec3& p) {
  if (!p.allFinite()) return;
  lo = lo.cwiseMin(p);
  hi = hi.cwiseMax(p);
}

void Bounds3::add(const Points& points) {
  for (Eigen::Index r = 0; r < points.rows(); ++r) add(Vec3(points.row(r).transpose()));
}

void Bounds3::add(const Bounds3& b) {
  if (b.empty()) return;
  add(b.lo);
  add(b.hi);
}

Mat4 view_matrix(const Camera& c) {
  const Vec3 f = (c.target - c.eye).normalized();
  const Vec3 s = f.cross(c.up).normalized();
  const Vec3 u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(c.eye);
  m(1, 3) = -u.dot(c.eye);
  m(2, 3) = f.dot(c.eye);
  return m;
}

Mat4 projection_matrix(const Camera& c, float aspect) {
  const float t = 1.0f / std::tan(0.5f * c.fov_y_degrees * float(M_PI) / 180.0f);
  const float n = c.near_plane, f = c.far_plane;
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

Eigen::Vector3f project_to_pixel(const Camera& camera, int width, int height, const Vec3& p) {
  const Eigen::Vector4f clip = projection_matrix(camera, float(width) / float(height)) * view_matrix(camera) *
                               Eigen::Vector4f(p.x(), p.y(), p.z(), 1);
  const Eigen::Vector3f ndc = clip.head<3>() / clip.w();
  return {(ndc.x() * 0.5f + 0.5f) * width, (0.5f - ndc.y() * 0.5f) * height,
          clip.w() > 0 ? ndc.z() * 0.5f + 0.5f : -1.0f};
}

Camera frame_bounds(const Bounds3& box_in, float aspect, const FramingOptions& o) {
  Bounds3 box = box_in;
  if (box.empty()) box.add(Vec3(0, 0, 0));
  // A flat or point-like box (one frame of a single joint) still gets a sensible view.
  const float size = std::max(box.size().norm(), 1e-3f);
  for (int k = 0; k < 3; ++k)
    if (box.hi[k] - box.lo[k] < 0.05f * size) box.lo[k] -= 0.025f * size, box.hi[k] += 0.025f * size;

  const float az = o.azimuth_degrees * float(M_PI) / 180, el = o.elevation_degrees * float(M_PI) / 180;
  const Vec3 back(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));  // target → eye
  const Vec3 target = box.center();
  const Vec3 right = Vec3::UnitY().cross(back).normalized();
  const Vec3 up = back.cross(right);
  const float ty = std::tan(0.5f * o.fov_y_degrees * float(M_PI) / 180) / o.margin;
  const float tx = ty * aspect;
  // For each corner c (camera-frame offsets x, y and depth z towards the eye), the eye distance
  // d must satisfy |x| <= tx (d − z) and |y| <= ty (d − z).
  float d = 0, reach = 0;
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? box.hi.x() : box.lo.x(), (i & 2) ? box.hi.y() : box.lo.y(),
                 (i & 4) ? box.hi.z() : box.lo.z());
    const Vec3 r = c - target;
    const float x = r.dot(right), y = r.dot(up), z = r.dot(back);
    d = std::max({d, z + std::abs(x) / tx, z + std::abs(y) / ty});
    reach = std::max(reach, r.norm());
  }
  Camera cam;
  cam.fov_y_degrees = o.fov_y_degrees;
  cam.target = target;
  cam.eye = target + d * back;
  cam.up = Vec3::UnitY();
  cam.near_plane = std::max(1e-3f * d, d - 4 * reach);
  cam.far_plane = d + 8 * reach;  // room for the floor beyond the box
  return cam;
}

Ground ground_for_bounds(const Bounds3& box) {
  Ground g;
  if (box.empty()) return g;
  const Vec3 size = box.size();
  g.scene_size = std::max(size.norm(), 1e-3f);
  g.height = box.lo.y();
  g.center = Vec3(box.center().x(), g.height, box.center().z());
  g.radius = std::max(1.5f * std::max(size.x(), size.z()), 1.2f * g.scene_size);
  // Grid lines about a fifth of the figure's height apart, rounded to 1, 2 or 5 × 10^k.
  const float raw = std::max(size.maxCoeff(), 1e-3f) / 5;
  const float p = std::pow(10.0f, std::floor(std::log10(raw)));
  const float m = raw / p;
  g.grid_spacing = p * (m < 1.5f ? 1 : m < 3.5f ? 2 : m < 7.5f ? 5 : 10);
  return g;
}

namespace {
Vec3 parse_vec3(const std::string& text, const std::string& where, const std::string& whole) {
  std::stringstream ss(text);
  Vec3 v;
  char comma1 = 0, comma2 = 0;
  if (!(ss >> v.x() >> comma1 >> v.y() >> comma2 >> v.z()) || comma1 != ',' || comma2 != ',' ||
      !(ss >> std::ws).eof() || !v.allFinite())
    throw InputError("", where, "expected EX,EY,EZ/TX,TY,TZ[/UX,UY,UZ] (eye/target/up), got \"" + whole + "\"");
  return v;
}
}  // namespace

Camera parse_camera(const std::string& text, const std::string& where) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, '/');) parts.push_back(part);
  if (parts.size() != 2 && parts.size() != 3)
    throw InputError("", where, "expected EX,EY,EZ/TX,TY,TZ[/UX,UY,UZ] (eye/target/up), got \"" + text + "\"");
  Camera cam;
  cam.eye = parse_vec3(parts[0], where, text);
  cam.target = parse_vec3(parts[1], where, text);
  if (parts.size() == 3) cam.up = parse_vec3(parts[2], where, text);
  const Vec3 f = cam.target - cam.eye;
  if (!(f.norm() > 0)) throw InputError("", where, "the eye and the target are the same point");
  if (!(cam.up.norm() > 0) || f.normalized().cross(cam.up.normalized()).norm() < 1e-4f)
    throw InputError("", where, "the up vector is zero or parallel to the viewing direction");
  const float d = f.norm();
  // A depth range of 2500:1 around the target distance keeps 24-bit depth precise enough.
  cam.near_plane = 0.02f * d;
  cam.far_plane = 50 * d;
  return cam;
}

FramingOptions view_preset(const std::string& name, const std::string& where) {
  FramingOptions f;
  if (name == "front") {
    f.azimuth_degrees = 0;
    f.elevation_degrees = 5;
  } else if (name == "side") {
    f.azimuth_degrees = 90;
    f.elevation_degrees = 5;
  } else if (name == "top") {
    f.azimuth_degrees = 0;
    f.elevation_degrees = 89;
  } else if (name != "three-quarter") {
    throw InputError("", where, "\"" + name.substr(0, 40) + "\" is not a view (front, side, top or three-quarter)");
  }
  return f;
}

}  // namespace animkit::render
