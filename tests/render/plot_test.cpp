// Curve plots: the interpolants pass through the knots, both outputs are produced, and a
// clip's tracks are plotted for a joint.
#include <gtest/gtest.h>

#include "animkit/render/plot.h"
#include "animkit/scene/procedural_character.h"
#include "animkit/io/load.h"
#include "test_support.h"

namespace animkit::render {
namespace {

Figure knots_figure() {
  Eigen::VectorXd t(4), v(4), m(4);
  t << 0, 1, 2.5, 3;
  v << 0, 2, -1, 0.5;
  m << 1, 0, 0, -1;
  return interpolant_figure(t, v, m, 301);
}

TEST(Plot, FiveInterpolantsPassThroughTheKnotsWithTangents) {
  const Figure f = knots_figure();
  ASSERT_EQ(f.panels.size(), 6u);  // five methods + the overlay
  const char* names[] = {"Linear", "Natural cubic", "Hermite", "Catmull-Rom", "Bezier"};
  for (int i = 0; i < 5; ++i) {
    const Panel& p = f.panels[i];
    EXPECT_NE(p.title.find(names[i]), std::string::npos) << p.title;
    ASSERT_EQ(p.series.size(), 1u);
    // Every curve starts and ends on the end knots.
    EXPECT_NEAR(p.series[0].points.front().y(), 0.0, 1e-9);
    EXPECT_NEAR(p.series[0].points.back().y(), 0.5, 1e-9);
    // Sample 100 is t = 1, a knot: every interpolant goes through it.
    EXPECT_NEAR(p.series[0].points[100].x(), 1.0, 1e-9);
    EXPECT_NEAR(p.series[0].points[100].y(), 2.0, 1e-9) << names[i];
    if (i > 0) EXPECT_FALSE(p.segments.empty()) << names[i] << ": tangents or handles are drawn";
  }
  // Hermite tangents as given: the segment through the second knot is flat.
  const auto& seg = f.panels[2].segments[0].segments[1];
  EXPECT_NEAR(seg.first.y(), 2.0, 1e-12);
  EXPECT_NEAR(seg.second.y(), 2.0, 1e-12);
  // Auto-clamped Bézier: never above the highest knot (no overshoot at the extremum).
  for (const Point2& p : f.panels[4].series[0].points) EXPECT_LE(p.y(), 2.0 + 1e-9);
}

TEST(Plot, SvgAndPngAreWrittenAndDeterministic) {
  test::TempDir dir;
  const Figure f = knots_figure();
  save_figure(f, dir.file("c.svg"));
  save_figure(f, dir.file("c.png"));
  const std::string svg = test::read_text(dir.file("c.svg"));
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("Catmull-Rom"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const Image png = load_png(dir.file("c.png"));
  const auto [w, h] = figure_size(f);
  EXPECT_EQ(png.width, 2 * w);
  EXPECT_EQ(png.height, 2 * h);
  EXPECT_TRUE(rasterize(f) == png);
  test::expect_input_error([&] { save_figure(f, dir.file("c.pdf")); }, {"unknown extension"});
}

TEST(Plot, BadKnotsAreErrors) {
  Eigen::VectorXd t(3), v(3), m(2);
  t << 0, 2, 1;
  v << 0, 1, 2;
  m << 0, 0;
  test::expect_input_error([&] { interpolant_figure(t, v, Eigen::VectorXd::Zero(3)); }, {"increasing"});
  t << 0, 1, 2;
  test::expect_input_error([&] { interpolant_figure(t, v, m); }, {"tangent"});
}

TEST(Plot, ClipTracksOfAJoint) {
  const Scene s = make_procedural_character();
  int hips = -1;
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == "Hips") hips = static_cast<int>(i);
  ASSERT_GE(hips, 0);
  const Figure f = track_figure(s, s.clips[0], hips);
  ASSERT_GE(f.panels.size(), 2u);  // translation and rotation
  for (const Panel& p : f.panels) {
    EXPECT_FALSE(p.dots.empty());
    EXPECT_GE(p.series.size(), 3u);
  }
  // Rotations as Euler angles in degrees by default (the order named), quaternions on request.
  bool euler_panel = false;
  for (const Panel& p : f.panels) euler_panel |= p.title.find("Euler angles ZXY (degrees)") != std::string::npos;
  EXPECT_TRUE(euler_panel);
  TrackPlotOptions q;
  q.euler = false;
  const Figure fq = track_figure(s, s.clips[0], hips, q);
  EXPECT_EQ(fq.panels[1].series.size() == 4 || fq.panels[0].series.size() == 4, true) << "a quaternion panel";
  // A range: only its keys are dots, the curve spans it.
  TrackPlotOptions r;
  r.start = 0.2;
  r.end = 0.4;
  const Figure fr = track_figure(s, s.clips[0], hips, r);
  for (const Panel& p : fr.panels)
    for (const Dots& d : p.dots)
      for (const Point2& k : d.points) EXPECT_TRUE(k.x() >= 0.2 - 1e-6 && k.x() <= 0.4 + 1e-6) << k.x();
  EXPECT_NEAR(fr.panels[0].series[0].points.front().x(), 0.2, 1e-9);
  EXPECT_NEAR(fr.panels[0].series[0].points.back().x(), 0.4, 1e-6);
  // A node nothing animates is a clear error.
  Clip still;
  still.name = "Still";
  test::expect_input_error([&] { track_figure(s, still, hips); }, {"no track", "Still", "Hips"});
}

// A dense track (CMU 01_01: 2752 keys at 120 Hz) is drawn as its curve: no dot per key, and an
// SVG whose size follows the samples, not the keys.
TEST(Plot, DenseTracksAreCurvesOfBoundedSize) {
  const Scene s = load_scene(test::shared_path("data/bvh/cmu/01_01.bvh"));
  int hips = -1;
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == "Hips") hips = static_cast<int>(i);
  ASSERT_GE(hips, 0);
  const Figure f = track_figure(s, s.clips[0], hips);
  for (const Panel& p : f.panels) EXPECT_TRUE(p.dots.empty()) << p.title;
  // The BVH's own rotation order names the Euler panel.
  bool zyx = false;
  for (const Panel& p : f.panels) zyx |= p.title.find("Euler angles ZYX (degrees)") != std::string::npos;
  EXPECT_TRUE(zyx);
  TrackPlotOptions few;
  few.start = 0;
  few.end = 0.05;  // 7 keys
  const size_t dense = to_svg(f).size(), sparse = to_svg(track_figure(s, s.clips[0], hips, few)).size();
  EXPECT_LT(dense, 2 * sparse) << dense << " bytes for 2752 keys, " << sparse << " for 7";
}

}  // namespace
}  // namespace animkit::render
