#include "animkit/render/plot.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <sstream>

#include "animkit/clips/clip.h"
#include "animkit/core/error.h"
#include "animkit/core/euler.h"
#include "animkit/core/file_io.h"
#include "animkit/curves/bezier.h"
#include "animkit/curves/cubic_spline.h"
#include "animkit/curves/hermite_spline.h"
#include "animkit/curves/piecewise.h"
#include "animkit/curves/tangents.h"
#include "animkit/render/font.h"

namespace animkit::render {

namespace {

// ---------------------------------------------------------------------------------------
// Layout: a figure becomes a list of primitives in SVG units, which both the SVG writer and
// the rasteriser draw, so the two outputs agree.

struct Prim {
  enum Kind { Polyline, Circle, Square, Text, Rect } kind = Polyline;
  std::vector<Point2> pts;  // polyline points; circle/square/text: pts[0]; rect: corners 0 and 1
  Rgb color;
  double width = 1, radius = 0, opacity = 1;
  std::string text;
  int anchor = -1;  // text: -1 start, 0 middle, 1 end
  bool bold = false, dashed = false;
};

Prim line(std::vector<Point2> pts, Rgb color, double width) {
  Prim p;
  p.pts = std::move(pts), p.color = color, p.width = width;
  return p;
}
Prim rect(const Point2& a, const Point2& b, Rgb color, double opacity = 1) {
  Prim p;
  p.kind = Prim::Rect, p.pts = {a, b}, p.color = color, p.opacity = opacity;
  return p;
}
Prim disc(const Point2& c, double radius, Rgb color, bool square = false) {
  Prim p;
  p.kind = square ? Prim::Square : Prim::Circle, p.pts = {c}, p.color = color, p.radius = radius;
  return p;
}
Prim text(const Point2& at, std::string s, Rgb color, int anchor = -1, bool bold = false) {
  Prim p;
  p.kind = Prim::Text, p.pts = {at}, p.text = std::move(s), p.color = color, p.anchor = anchor, p.bold = bold;
  return p;
}

constexpr int kTitleHeight = 34;
constexpr double kLeft = 58, kRight = 14, kTop = 30, kBottom = 38;
const Rgb kInk{40, 44, 52}, kGridInk{226, 229, 234}, kAxisInk{150, 155, 165}, kPaper{255, 255, 255};

std::string number(double v) {
  if (std::abs(v) < 1e-12) v = 0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::vector<double> nice_ticks(double lo, double hi, int target = 5) {
  const double range = hi - lo;
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  const double step = p * (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10);
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

void layout_panel(const Panel& panel, double x0, double y0, double w, double h, std::vector<Prim>& out) {
  // Data range over everything drawn, padded by 5%.
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
  auto grow = [&](const Point2& p) {
    if (!p.allFinite()) return;
    xlo = std::min(xlo, p.x()), xhi = std::max(xhi, p.x()), ylo = std::min(ylo, p.y()), yhi = std::max(yhi, p.y());
  };
  for (const Series& s : panel.series)
    for (const Point2& p : s.points) grow(p);
  for (const Dots& d : panel.dots)
    for (const Point2& p : d.points) grow(p);
  for (const Segments& s : panel.segments)
    for (const auto& [a, b] : s.segments) grow(a), grow(b);
  if (!(xlo <= xhi)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  if (xhi - xlo < 1e-12) xlo -= 0.5, xhi += 0.5;
  if (yhi - ylo < 1e-12) ylo -= 0.5, yhi += 0.5;
  const double px = 0.02 * (xhi - xlo), py = 0.06 * (yhi - ylo);
  xlo -= px, xhi += px, ylo -= py, yhi += py;

  const double L = x0 + kLeft, R = x0 + w - kRight, T = y0 + kTop, B = y0 + h - kBottom;
  auto map = [&](const Point2& p) {
    return Point2(L + (p.x() - xlo) / (xhi - xlo) * (R - L), B - (p.y() - ylo) / (yhi - ylo) * (B - T));
  };
  // Frame, grid and ticks.
  out.push_back(rect(Point2(L, T), Point2(R, B), {250, 251, 252}));
  for (double v : nice_ticks(xlo, xhi)) {
    const double X = map(Point2(v, ylo)).x();
    out.push_back(line({Point2(X, T), Point2(X, B)}, kGridInk, 1));
    out.push_back(text(Point2(X, B + 11), number(v), kInk, 0));
  }
  for (double v : nice_ticks(ylo, yhi)) {
    const double Y = map(Point2(xlo, v)).y();
    out.push_back(line({Point2(L, Y), Point2(R, Y)}, kGridInk, 1));
    out.push_back(text(Point2(L - 6, Y), number(v), kInk, 1));
  }
  if (ylo < 0 && yhi > 0) out.push_back(line({map(Point2(xlo, 0)), map(Point2(xhi, 0))}, kAxisInk, 1));
  out.push_back(line({Point2(L, T), Point2(R, T), Point2(R, B), Point2(L, B), Point2(L, T)}, kAxisInk, 1));
  out.push_back(text(Point2(L, y0 + 14), panel.title, kInk, -1, true));
  if (!panel.y_label.empty()) {
    out.push_back(text(Point2(R, y0 + 14), panel.y_label, {110, 115, 125}, 1));
  }
  if (!panel.x_label.empty()) {
    out.push_back(text(Point2(0.5 * (L + R), B + 27), panel.x_label, {110, 115, 125}, 0));
  }
  // Content: tangents under the curves (they touch them), then the curves, dots on top.
  for (const Segments& s : panel.segments)
    for (const auto& [a, b] : s.segments) out.push_back(line({map(a), map(b)}, s.color, s.width));
  for (const Series& s : panel.series) {
    Prim p = line({}, s.color, s.width);
    p.dashed = s.dashed;
    for (const Point2& q : s.points)
      if (q.allFinite()) p.pts.push_back(map(q));
    out.push_back(p);
  }
  for (const Dots& d : panel.dots)
    for (const Point2& q : d.points) {
      out.push_back(disc(map(q), d.radius + 1.5, kPaper, d.square));
      out.push_back(disc(map(q), d.radius, d.color, d.square));
    }
  // Legend, top-left inside the plot.
  if (panel.legend) {
    std::vector<std::pair<std::string, Rgb>> items;
    std::vector<int> kinds;  // 0 line, 1 dot, 2 segment
    for (const Series& s : panel.series)
      if (!s.label.empty()) items.push_back({s.label, s.color}), kinds.push_back(0);
    for (const Segments& s : panel.segments)
      if (!s.label.empty()) items.push_back({s.label, s.color}), kinds.push_back(2);
    for (const Dots& d : panel.dots)
      if (!d.label.empty()) items.push_back({d.label, d.color}), kinds.push_back(1);
    if (!items.empty()) {
      size_t longest = 0;
      for (const auto& it : items) longest = std::max(longest, it.first.size());
      const double bw = 30 + 6.2 * longest, bh = 6 + 13.0 * items.size();
      out.push_back(rect(Point2(L + 6, T + 6), Point2(L + 6 + bw, T + 6 + bh), kPaper, 0.85));
      for (size_t i = 0; i < items.size(); ++i) {
        const double y = T + 6 + 9.5 + 13.0 * i;
        if (kinds[i] == 1)
          out.push_back(disc(Point2(L + 19, y), 3, items[i].second));
        else
          out.push_back(line({Point2(L + 11, y), Point2(L + 27, y)}, items[i].second, kinds[i] == 0 ? 2.0 : 1.5));
        out.push_back(text(Point2(L + 32, y), items[i].first, kInk));
      }
    }
  }
}

std::vector<Prim> layout(const Figure& f) {
  std::vector<Prim> out;
  const auto [W, H] = figure_size(f);
  out.push_back(rect(Point2(0, 0), Point2(W, H), kPaper));
  const int top = f.title.empty() ? 0 : kTitleHeight;
  if (!f.title.empty()) {
    out.push_back(text(Point2(14, 18), f.title, kInk, -1, true));
  }
  const int cols = std::max(1, f.columns);
  for (size_t i = 0; i < f.panels.size(); ++i)
    layout_panel(f.panels[i], double(i % cols) * f.panel_width, top + double(i / cols) * f.panel_height, f.panel_width,
                 f.panel_height, out);
  return out;
}

/// Splits a polyline into dash pieces (6 on, 4 off, in SVG units) for the rasteriser.
std::vector<std::vector<Point2>> dashes(const std::vector<Point2>& pts) {
  std::vector<std::vector<Point2>> out;
  const double on = 6, off = 4;
  double phase = 0;
  bool drawing = true;
  std::vector<Point2> cur;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    Point2 a = pts[i];
    const Point2 b = pts[i + 1];
    double left = (b - a).norm();
    if (drawing && cur.empty()) cur.push_back(a);
    while (left > 0) {
      const double span = (drawing ? on : off) - phase;
      if (span > left) {
        phase += left;
        if (drawing) cur.push_back(b);
        break;
      }
      const Point2 m = a + (b - a).normalized() * span;
      left -= span;
      a = m;
      phase = 0;
      if (drawing) {
        cur.push_back(m);
        out.push_back(cur);
        cur.clear();
      } else {
        cur = {m};
      }
      drawing = !drawing;
    }
  }
  if (drawing && cur.size() > 1) out.push_back(cur);
  return out;
}

double segment_distance(const Point2& p, const Point2& a, const Point2& b) {
  const Point2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

/// Anti-aliased polyline: coverage is the max over its segments (no dark beads at joints).
void raster_polyline(Image& img, const std::vector<Point2>& pts_units, double scale, double width, Rgb color,
                     double opacity) {
  if (pts_units.size() < 2) return;
  std::vector<Point2> pts;
  for (const Point2& p : pts_units) pts.push_back(p * scale);
  const double hw = 0.5 * std::max(width * scale, 1.0);
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Point2& p : pts)
    x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
  const int bx0 = std::max(0, int(std::floor(x0 - hw - 1))), by0 = std::max(0, int(std::floor(y0 - hw - 1)));
  const int bx1 = std::min(img.width - 1, int(std::ceil(x1 + hw + 1))),
            by1 = std::min(img.height - 1, int(std::ceil(y1 + hw + 1)));
  if (bx1 < bx0 || by1 < by0) return;
  const int bw = bx1 - bx0 + 1;
  std::vector<float> cov(static_cast<size_t>(bw) * (by1 - by0 + 1), 0.0f);
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const Point2 &a = pts[i], &b = pts[i + 1];
    const int sx0 = std::max(bx0, int(std::floor(std::min(a.x(), b.x()) - hw - 1)));
    const int sx1 = std::min(bx1, int(std::ceil(std::max(a.x(), b.x()) + hw + 1)));
    const int sy0 = std::max(by0, int(std::floor(std::min(a.y(), b.y()) - hw - 1)));
    const int sy1 = std::min(by1, int(std::ceil(std::max(a.y(), b.y()) + hw + 1)));
    for (int y = sy0; y <= sy1; ++y)
      for (int x = sx0; x <= sx1; ++x) {
        const double c = std::clamp(hw + 0.5 - segment_distance(Point2(x + 0.5, y + 0.5), a, b), 0.0, 1.0);
        float& slot = cov[static_cast<size_t>(y - by0) * bw + (x - bx0)];
        slot = std::max(slot, static_cast<float>(c));
      }
  }
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const float c = cov[static_cast<size_t>(y - by0) * bw + (x - bx0)];
      if (c > 0) img.blend(x, y, color, static_cast<float>(c * opacity));
    }
}

void raster_disc(Image& img, const Point2& c_units, double scale, double r_units, Rgb color, bool square) {
  const Point2 c = c_units * scale;
  const double r = r_units * scale;
  for (int y = int(std::floor(c.y() - r - 1)); y <= int(std::ceil(c.y() + r + 1)); ++y)
    for (int x = int(std::floor(c.x() - r - 1)); x <= int(std::ceil(c.x() + r + 1)); ++x) {
      const Point2 p(x + 0.5, y + 0.5);
      const double d = square ? std::max(std::abs(p.x() - c.x()), std::abs(p.y() - c.y())) : (p - c).norm();
      img.blend(x, y, color, static_cast<float>(std::clamp(r + 0.5 - d, 0.0, 1.0)));
    }
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string css(Rgb c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

}  // namespace

std::pair<int, int> figure_size(const Figure& f) {
  const int cols = std::max(1, f.columns);
  const int rows = static_cast<int>((f.panels.size() + cols - 1) / cols);
  return {cols * f.panel_width, (f.title.empty() ? 0 : kTitleHeight) + std::max(rows, 1) * f.panel_height};
}

std::string to_svg(const Figure& f) {
  const auto [W, H] = figure_size(f);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
    << ' ' << H << "\" font-family=\"DejaVu Sans Mono, Menlo, Consolas, monospace\" font-size=\"11\">\n";
  s.setf(std::ios::fixed);
  s.precision(2);
  for (const Prim& p : layout(f)) {
    switch (p.kind) {
      case Prim::Rect:
        s << "<rect x=\"" << p.pts[0].x() << "\" y=\"" << p.pts[0].y() << "\" width=\"" << p.pts[1].x() - p.pts[0].x()
          << "\" height=\"" << p.pts[1].y() - p.pts[0].y() << "\" fill=\"" << css(p.color) << '"';
        if (p.opacity < 1) s << " fill-opacity=\"" << p.opacity << '"';
        s << "/>\n";
        break;
      case Prim::Polyline:
        if (p.pts.size() < 2) break;
        s << "<polyline fill=\"none\" stroke=\"" << css(p.color) << "\" stroke-width=\"" << p.width
          << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"" << (p.dashed ? " stroke-dasharray=\"6 4\"" : "")
          << " points=\"";
        for (const Point2& q : p.pts) s << q.x() << ',' << q.y() << ' ';
        s << "\"/>\n";
        break;
      case Prim::Circle:
        s << "<circle cx=\"" << p.pts[0].x() << "\" cy=\"" << p.pts[0].y() << "\" r=\"" << p.radius << "\" fill=\""
          << css(p.color) << "\"/>\n";
        break;
      case Prim::Square:
        s << "<rect x=\"" << p.pts[0].x() - p.radius << "\" y=\"" << p.pts[0].y() - p.radius << "\" width=\""
          << 2 * p.radius << "\" height=\"" << 2 * p.radius << "\" fill=\"" << css(p.color) << "\"/>\n";
        break;
      case Prim::Text:
        s << "<text x=\"" << p.pts[0].x() << "\" y=\"" << p.pts[0].y() << "\" dominant-baseline=\"middle\" fill=\""
          << css(p.color) << '"'
          << (p.anchor == 0  ? " text-anchor=\"middle\""
              : p.anchor > 0 ? " text-anchor=\"end\""
                             : "")
          << (p.bold ? " font-weight=\"bold\" font-size=\"12\"" : "") << '>' << xml_escape(p.text) << "</text>\n";
        break;
    }
  }
  s << "</svg>\n";
  return s.str();
}

Image rasterize(const Figure& f, int scale) {
  scale = std::clamp(scale, 1, 8);
  const auto [W, H] = figure_size(f);
  Image img(W * scale, H * scale, kPaper);
  for (const Prim& p : layout(f)) {
    switch (p.kind) {
      case Prim::Rect:
        for (int y = int(p.pts[0].y() * scale); y < int(p.pts[1].y() * scale); ++y)
          for (int x = int(p.pts[0].x() * scale); x < int(p.pts[1].x() * scale); ++x)
            img.blend(x, y, p.color, float(p.opacity));
        break;
      case Prim::Polyline:
        if (p.dashed)
          for (const auto& piece : dashes(p.pts)) raster_polyline(img, piece, scale, p.width, p.color, p.opacity);
        else
          raster_polyline(img, p.pts, scale, p.width, p.color, p.opacity);
        break;
      case Prim::Circle:
      case Prim::Square: raster_disc(img, p.pts[0], scale, p.radius, p.color, p.kind == Prim::Square); break;
      case Prim::Text: {
        const int fs = std::max(1, scale * (p.bold ? 6 : 5) / 4);  // 7-pixel glyphs ≈ 9-10 SVG units tall
        const int w = text_width(p.text, fs);
        int x = int(std::lround(p.pts[0].x() * scale));
        if (p.anchor == 0)
          x -= w / 2;
        else if (p.anchor > 0)
          x -= w;
        const int y = int(std::lround(p.pts[0].y() * scale)) - text_height(fs) / 2;
        draw_text(img, x, y, p.text, p.color, fs);
        if (p.bold) draw_text(img, x + 1, y, p.text, p.color, fs);
        break;
      }
    }
  }
  return img;
}

void save_figure(const Figure& figure, const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext == ".svg") {
    const std::string svg = to_svg(figure);
    write_file_atomic(path, [&](std::ostream& out) { out << svg; });
  } else if (ext == ".png") {
    save_png(rasterize(figure), path);
  } else {
    throw InputError(path, "--out", "unknown extension \"" + ext + "\": plots are written as .svg or .png");
  }
}

// ---------------------------------------------------------------------------------------
// Builders.

namespace {

const Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {148, 103, 189}, {255, 127, 14}, {23, 190, 207}};
const Rgb kTangentInk{120, 125, 135};

std::vector<Point2> sample(const Eigen::VectorXd& grid, const Eigen::MatrixXd& values) {
  std::vector<Point2> pts;
  for (Eigen::Index i = 0; i < grid.size(); ++i) pts.emplace_back(grid[i], values(i, 0));
  return pts;
}

/// Short segments through each knot along its slope, a quarter of the shorter neighbouring
/// interval to each side.
Segments tangent_segments(const Eigen::VectorXd& t, const Eigen::VectorXd& v, const Eigen::VectorXd& m,
                          const std::string& label) {
  Segments s{label, kTangentInk, {}, 1.5};
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    double h = INFINITY;
    if (i > 0) h = std::min(h, t[i] - t[i - 1]);
    if (i + 1 < t.size()) h = std::min(h, t[i + 1] - t[i]);
    const double d = 0.3 * h;
    s.segments.push_back({Point2(t[i] - d, v[i] - m[i] * d), Point2(t[i] + d, v[i] + m[i] * d)});
  }
  return s;
}

}  // namespace

Figure interpolant_figure(const Eigen::VectorXd& t, const Eigen::VectorXd& v, const Eigen::VectorXd& hermite_m,
                          int samples) {
  curves::validate_knots({t.data(), static_cast<size_t>(t.size())}, 2, "plotted curve");
  if (v.size() != t.size()) throw InputError("", "values", "one value per knot is needed");
  if (hermite_m.size() != t.size()) throw InputError("", "tangents", "one Hermite tangent per knot is needed");
  samples = std::clamp(samples, 16, 20000);
  const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(samples, t[0], t[t.size() - 1]);
  const std::span<const double> g(grid.data(), static_cast<size_t>(grid.size()));
  const Eigen::MatrixXd values = v;
  Eigen::MatrixXd out;

  Figure f;
  f.title = "One set of knots, five interpolants (tangents drawn grey; Bezier: handles)";
  f.columns = 3;
  Dots knots{"knots", kInk, {}, 3.5};
  for (Eigen::Index i = 0; i < t.size(); ++i) knots.points.emplace_back(t[i], v[i]);

  Panel overlay;
  overlay.title = "All five", overlay.x_label = "time", overlay.y_label = "value";
  auto add = [&](const std::string& name, Rgb color, const Eigen::MatrixXd& sampled, std::vector<Segments> extra) {
    Panel p;
    p.title = name, p.x_label = "time", p.y_label = "value";
    p.series.push_back({name, color, sample(grid, sampled), 2.0});
    p.segments = std::move(extra);
    p.dots.push_back(knots);
    p.legend = false;
    f.panels.push_back(p);
    overlay.series.push_back({name, color, sample(grid, sampled), 1.6});
  };

  curves::LinearCurve(t, values).evaluate(g, out);
  add("Linear", kPalette[0], out, {});

  const curves::HermiteSpline natural = curves::natural_cubic_spline(t, values);
  natural.evaluate(g, out);
  add("Natural cubic", kPalette[1], out, {tangent_segments(t, v, natural.out_tangents().col(0), "slopes")});

  const curves::HermiteSpline hermite(t, values, Eigen::MatrixXd(hermite_m));
  hermite.evaluate(g, out);
  add("Hermite (given tangents)", kPalette[2], out, {tangent_segments(t, v, hermite_m, "tangents")});

  const curves::HermiteSpline cr = curves::catmull_rom_spline(t, values);
  cr.evaluate(g, out);
  add("Catmull-Rom", kPalette[3], out, {tangent_segments(t, v, cr.out_tangents().col(0), "tangents")});

  // Bézier with auto-clamped handles (as animation editors default to): Catmull-Rom slopes,
  // flat where a key is a local extremum so the curve does not overshoot it.
  Eigen::VectorXd m = cr.out_tangents().col(0);
  for (Eigen::Index i = 1; i + 1 < t.size(); ++i)
    if ((v[i] >= v[i - 1] && v[i] >= v[i + 1]) || (v[i] <= v[i - 1] && v[i] <= v[i + 1])) m[i] = 0;
  Eigen::MatrixXd bez(grid.size(), 1);
  Segments handles{"handles", kTangentInk, {}, 1.2};
  Dots handle_points{"", kTangentInk, {}, 2.5, true};
  std::vector<Eigen::Matrix<double, 4, 1>> controls;
  for (Eigen::Index i = 0; i + 1 < t.size(); ++i) {
    Eigen::Matrix<double, 1, 1> p0{v[i]}, m0{m[i]}, p1{v[i + 1]}, m1{m[i + 1]};
    const double h = t[i + 1] - t[i];
    const Eigen::Matrix<double, 4, 1> B = curves::hermite_to_bezier(p0, m0, p1, m1, h);
    controls.push_back(B);
    // Control points sit at thirds of the interval in time (the curve's time is linear in u).
    const Point2 b0(t[i], B(0)), b1(t[i] + h / 3, B(1)), b2(t[i + 1] - h / 3, B(2)), b3(t[i + 1], B(3));
    handles.segments.push_back({b0, b1});
    handles.segments.push_back({b2, b3});
    handle_points.points.push_back(b1);
    handle_points.points.push_back(b2);
  }
  for (Eigen::Index k = 0; k < grid.size(); ++k) {
    const Eigen::Index i = curves::find_segment({t.data(), static_cast<size_t>(t.size())}, grid[k]);
    const double u = std::clamp((grid[k] - t[i]) / (t[i + 1] - t[i]), 0.0, 1.0);
    bez(k, 0) = curves::bezier_point(controls[i], u)(0);
  }
  add("Bezier (auto-clamped handles)", kPalette[4], bez, {handles});
  f.panels.back().dots.push_back(handle_points);
  overlay.dots.push_back(knots);
  overlay.dots.back().label.clear();
  f.panels.push_back(overlay);
  return f;
}

Figure track_figure(const Scene& scene, const Clip& clip, int node, const TrackPlotOptions& o) {
  if (node < 0 || node >= int(scene.nodes.size())) throw InputError(scene.source, "--joint", "no such node");
  const int joint = node < int(scene.joint_of_node.size()) ? scene.joint_of_node[node] : -1;
  const int samples = std::clamp(o.samples, 16, 20000);
  // The rotation order: asked for, else the BVH's own (its channels), else ZXY.
  std::string order = o.euler_order;
  if (order.empty()) {
    std::istringstream channels(scene.nodes[node].bvh_channels);
    for (std::string c; channels >> c;)
      if (c.size() == 9 && c.compare(1, 8, "rotation") == 0) order += c[0];
    if (order.size() != 3) order = "ZXY";
  }
  const EulerAxes axes = parse_euler_order(order);
  Figure f;
  f.title = "Clip \"" + clip.name + "\", node \"" + scene.nodes[node].name + "\": tracks over time";
  f.columns = 1;
  f.panel_width = 760;
  f.panel_height = 250;
  const double t0 = o.start.value_or(clip.start_time()), t1 = o.end.value_or(clip.end_time());
  if (!(t1 >= t0) || !std::isfinite(t0) || !std::isfinite(t1))
    throw InputError(scene.source, "--start/--end", "the range is empty or not finite");
  for (const Track& tr : clip.tracks) {
    if (tr.target != joint || tr.times.empty()) continue;
    static const char* names[4][4] = {{"x", "y", "z", ""}, {"x", "y", "z", "w"}, {"x", "y", "z", ""}, {"", "", "", ""}};
    const int path = static_cast<int>(tr.path);
    const bool euler = tr.path == TrackPath::Rotation && o.euler;
    const bool cubic = tr.interpolation == Interpolation::CubicSpline;
    const int stride = cubic ? 3 * tr.width : tr.width;
    int keys_in_range = 0;
    for (float kt : tr.times) keys_in_range += kt >= t0 && kt <= t1;
    Panel p;
    p.title = std::string(to_string(tr.path)) + " (" + to_string(tr.interpolation) + ", " +
              std::to_string(keys_in_range) + " keys" + (keys_in_range != tr.key_count() ? " in range" : "") + ")";
    if (tr.path == TrackPath::Rotation)
      p.title += euler ? ", Euler angles " + order + " (degrees)" : ", quaternion components";
    p.x_label = "time (s)";
    const int curves = euler ? 3 : tr.width;
    std::vector<float> value(tr.width);
    std::vector<Series> series(curves);
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    int hint = 0;
    for (int k = 0; k < samples; ++k) {
      const double t = samples == 1 ? t0 : t0 + (t1 - t0) * double(k) / double(samples - 1);
      sample_track(tr, static_cast<float>(t), hint, value.data());
      if (euler) {
        const Eigen::Quaterniond q(value[3], value[0], value[1], value[2]);
        prev = euler_from_quaternion_near(q.normalized(), axes, prev);
        for (int c = 0; c < 3; ++c) series[c].points.emplace_back(t, prev[c] * 180 / std::numbers::pi);
      } else {
        for (int c = 0; c < tr.width; ++c) series[c].points.emplace_back(t, value[c]);
      }
    }
    const bool dots = keys_in_range <= o.max_key_dots;
    // Keys of a rotation shown as Euler angles: each key's angles on the curve's branch.
    std::vector<Eigen::Vector3d> key_euler;
    if (euler && dots) {
      Eigen::Vector3d near = Eigen::Vector3d::Zero();
      if (!series[0].points.empty())
        near = Eigen::Vector3d(series[0].points[0].y(), series[1].points[0].y(), series[2].points[0].y()) *
               (std::numbers::pi / 180);
      for (int k = 0; k < tr.key_count(); ++k) {
        const float* q = &tr.values[static_cast<size_t>(k) * stride + (cubic ? tr.width : 0)];
        near = euler_from_quaternion_near(Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized(), axes, near);
        key_euler.push_back(near * (180 / std::numbers::pi));
      }
    }
    for (int c = 0; c < curves; ++c) {
      series[c].label = euler ? std::string(1, order[c]) : path < 3 && c < 4 ? names[path][c] : "weight " + std::to_string(c);
      series[c].color = kPalette[c % 6];
      if (!dots) continue;  // a dense track is its curve; thousands of dots would hide it
      Dots keys{"", kPalette[c % 6], {}, 3};
      Segments tangents{"", kTangentInk, {}, 1.3};
      for (int k = 0; k < tr.key_count(); ++k) {
        const double kt = tr.times[k];
        if (kt < t0 || kt > t1) continue;
        const double kv = euler ? key_euler[k][c] : tr.values[static_cast<size_t>(k) * stride + (cubic ? tr.width : 0) + c];
        keys.points.emplace_back(kt, kv);
        if (cubic && !euler) {  // tangents of quaternion components have no Euler counterpart
          double h = INFINITY;
          if (k > 0) h = std::min<double>(h, tr.times[k] - tr.times[k - 1]);
          if (k + 1 < tr.key_count()) h = std::min<double>(h, tr.times[k + 1] - tr.times[k]);
          if (!std::isfinite(h)) h = 0.1;
          const double d = 0.3 * h;
          const double in = tr.values[static_cast<size_t>(k) * stride + c];
          const double out = tr.values[static_cast<size_t>(k) * stride + 2 * tr.width + c];
          tangents.segments.push_back({Point2(kt - d, kv - in * d), Point2(kt, kv)});
          tangents.segments.push_back({Point2(kt, kv), Point2(kt + d, kv + out * d)});
        }
      }
      if (cubic && c == 0) tangents.label = "tangents";
      p.segments.push_back(tangents);
      p.dots.push_back(keys);
    }
    p.series = std::move(series);
    f.panels.push_back(std::move(p));
  }
  if (f.panels.empty())
    throw InputError(scene.source, "--joint",
                     "no track of clip \"" + clip.name + "\" animates \"" + scene.nodes[node].name + "\"");
  return f;
}

}  // namespace animkit::render
