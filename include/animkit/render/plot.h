#pragma once
// Line plots of curves, as SVG (vector) or PNG (rasterised here, with the built-in font):
// a Figure of panels, each with polylines, key dots and tangent/handle segments in data
// coordinates. Two builders: the same knots through every interpolant of the curves module,
// and the tracks of one joint in a clip over time.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "animkit/render/image.h"
#include "animkit/scene/scene.h"

namespace animkit::render {

using Point2 = Eigen::Vector2d;

struct Series {
  std::string label;
  Rgb color;
  std::vector<Point2> points;
  double width = 2;
  bool dashed = false;
};

struct Dots {
  std::string label;
  Rgb color;
  std::vector<Point2> points;
  double radius = 3.5;
  bool square = false;
};

struct Segments {
  std::string label;
  Rgb color;
  std::vector<std::pair<Point2, Point2>> segments;
  double width = 1.5;
};

struct Panel {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Segments> segments;
  std::vector<Dots> dots;
  bool legend = true;
};

struct Figure {
  std::string title;
  int columns = 2;
  int panel_width = 440, panel_height = 270;  ///< SVG user units (pixels at PNG scale 1)
  std::vector<Panel> panels;
};

/// Figure size in SVG units.
std::pair<int, int> figure_size(const Figure& figure);
std::string to_svg(const Figure& figure);
/// The figure as an image, `scale` pixels per SVG unit (the font scales in whole steps).
Image rasterize(const Figure& figure, int scale = 2);
/// Writes .svg or .png by extension (through write_file_atomic); InputError otherwise.
void save_figure(const Figure& figure, const std::string& path);

/// The knots (times, values; n >= 2, times increasing) interpolated by linear, natural cubic,
/// Hermite (with `hermite_tangents`, one per knot), Catmull-Rom and Bézier (auto-clamped
/// handles: Catmull-Rom slopes, flat at local extrema) curves, one panel each with the
/// tangents (handles for Bézier) drawn, and a panel overlaying all five.
Figure interpolant_figure(const Eigen::VectorXd& times, const Eigen::VectorXd& values,
                          const Eigen::VectorXd& hermite_tangents, int samples = 400);

struct TrackPlotOptions {
  int samples = 400;                 ///< points per curve (the SVG's size does not grow with the keys)
  std::optional<double> start, end;  ///< the time range plotted (default: the clip's)
  /// Rotations as Euler angles in degrees, continuous across the range, in `euler_order`
  /// (empty: the node's BVH channel order when it came from a BVH, else ZXY); false: the
  /// quaternion components x, y, z, w.
  bool euler = true;
  std::string euler_order;
  /// Keys are drawn as dots while a panel shows at most this many (denser tracks are the curve).
  int max_key_dots = 120;
};

/// Every track of `clip` driving the node `node` (translation, rotation, scale, morph weights),
/// sampled over the range, keys as dots (sparse tracks) and CUBICSPLINE tangents drawn. Throws
/// InputError if no track drives the node, or for an empty range or a bad Euler order.
Figure track_figure(const Scene& scene, const Clip& clip, int node, const TrackPlotOptions& options = {});

}  // namespace animkit::render
