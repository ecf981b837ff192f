#pragma once
// A look-at pinhole camera, its matrices, and automatic framing: a camera (and ground) chosen
// from the box the whole animation sweeps, so every frame of a clip stays in view and the
// camera does not move between frames.
#include <cmath>
#include <string>

#include "animkit/core/transform.h"
#include "animkit/deform/mesh_data.h"

namespace animkit::render {

/// Axis-aligned box in world space.
struct Bounds3 {
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  bool empty() const { return !(lo.x() <= hi.x()); }
  void add(const Vec3& p);
  void add(const Points& points);  ///< skips non-finite rows
  void add(const Bounds3& b);
  Vec3 center() const { return 0.5f * (lo + hi); }
  Vec3 size() const { return empty() ? Vec3::Zero() : Vec3(hi - lo); }
};

struct Camera {
  Vec3 eye = Vec3(0, 1, 4), target = Vec3(0, 1, 0), up = Vec3::UnitY();
  float fov_y_degrees = 30;  ///< vertical field of view
  float near_plane = 0.05f, far_plane = 100;
};

/// World → camera (OpenGL convention: the camera looks down −Z).
Mat4 view_matrix(const Camera& camera);
/// Camera → clip space for width / height = aspect.
Mat4 projection_matrix(const Camera& camera, float aspect);
/// Pixel coordinates (x right, y down, origin top-left) of a world point in a width × height
/// image; z is the depth in [0, 1] (outside when the point is behind the camera).
Eigen::Vector3f project_to_pixel(const Camera& camera, int width, int height, const Vec3& p);

/// The ground plane under the animation: its height (the lowest point reached), the centre
/// and radius of the floor drawn, and the spacing of its grid lines (a 1, 2 or 5 × 10^k).
struct Ground {
  float height = 0;
  Vec3 center = Vec3::Zero();
  float radius = 5;
  float grid_spacing = 0.5f;
  float scene_size = 2;  ///< diagonal of the framed box: sizes joints, markers, contact shading
};

struct FramingOptions {
  float azimuth_degrees = 30;    ///< around +Y, from the +Z side (where glTF characters face) towards +X
  float elevation_degrees = 12;  ///< above the horizontal
  float fov_y_degrees = 30;
  float margin = 1.08f;  ///< > 1 leaves a border around the box
};

/// The framing of a named view: "front" (from +Z, 5° up), "side" (from +X, 5° up), "top" (89°
/// up) or "three-quarter" (the default: 30° around, 12° up). InputError(where) otherwise.
FramingOptions view_preset(const std::string& name, const std::string& where = "--view");

/// A camera looking at `box` from the given direction, as close as it can be while every
/// corner of the box lies inside the view (aspect = width / height).
Camera frame_bounds(const Bounds3& box, float aspect, const FramingOptions& options = {});

/// The ground for a box: at its lowest y, grid spacing about a tenth of its size.
Ground ground_for_bounds(const Bounds3& box);

/// Parses "EX,EY,EZ/TX,TY,TZ[/UX,UY,UZ]" (eye / target / up, up defaulting to +Y). Throws
/// InputError naming `where` for malformed text, eye == target or up parallel to the view.
Camera parse_camera(const std::string& text, const std::string& where = "--camera");

}  // namespace animkit::render
