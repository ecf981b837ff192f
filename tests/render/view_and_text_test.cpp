// The automatic camera's presets and --follow, a marker take drawn alone, and text through the
// TrueType font (descenders, more than ASCII).
#include <gtest/gtest.h>

#include "animkit/io/load.h"
#include "animkit/render/clip_video.h"
#include "animkit/render/font.h"
#include "animkit/render/image.h"
#include "animkit/render/renderer.h"
#include "animkit/scene/procedural_character.h"
#include "test_support.h"

namespace animkit {
namespace {

using render::Image;
using test::shell_quote;
using test::TempDir;

render::ClipVideoOptions small() {
  render::ClipVideoOptions o;
  o.width = 160;
  o.height = 120;
  o.caption = false;
  o.ground = false;
  return o;
}

// The background alone at the options' size (a vertical gradient, whatever the camera).
Image nothing(const render::ClipVideoOptions& o) {
  render::Renderer r;
  render::RenderSettings st;
  st.width = o.width;
  st.height = o.height;
  st.draw_ground = false;
  return r.render(render::FrameContent{}, st);
}

TEST(ViewPresets, FrontSeesTheShouldersSideSeesTheProfile) {
  const Scene s = make_procedural_character();
  render::ClipVideoOptions front = small(), side = small();
  front.framing.azimuth_degrees = 0;
  front.framing.elevation_degrees = 5;
  side.framing.azimuth_degrees = 90;
  side.framing.elevation_degrees = 5;
  const Image bg = nothing(front);
  const render::PixelBox f = render::foreground_box(render::render_still(s, nullptr, front), bg, 12);
  const render::PixelBox d = render::foreground_box(render::render_still(s, nullptr, side), bg, 12);
  ASSERT_FALSE(f.empty());
  ASSERT_FALSE(d.empty());
  // Framed to the same box, a person is wider seen from the front than from the side.
  EXPECT_GT(f.count, d.count * 1.15) << f.count << " vs " << d.count;
}

// CMU 01_01 jumps forward over several metres: a fixed camera frames the whole path, so the
// figure is small and moves across the picture; following the root keeps it large and centred.
TEST(FollowCamera, ATravellingCharacterStaysFramedAndLarge) {
  const Scene s = load_scene(test::shared_path("data/bvh/cmu/01_01.bvh"));
  const Clip& clip = s.clips[0];
  render::ClipVideoOptions fixed = small(), follow = small();
  follow.follow = "root";
  const Image bg = nothing(fixed);
  std::vector<float> times = {clip.start_time() + 0.5f, clip.end_time() - 0.5f};
  std::vector<render::PixelBox> a, b;
  render::render_clip_frames(s, &clip, times, fixed, [&](const Image& im, int, int) { a.push_back(render::foreground_box(im, bg, 12)); });
  render::render_clip_frames(s, &clip, times, follow, [&](const Image& im, int, int) { b.push_back(render::foreground_box(im, bg, 12)); });
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  auto cx = [](const render::PixelBox& p) { return 0.5 * (p.x0 + p.x1); };
  const double drift_fixed = std::abs(cx(a[1]) - cx(a[0])), drift_follow = std::abs(cx(b[1]) - cx(b[0]));
  EXPECT_LT(drift_follow, 0.5 * drift_fixed) << drift_follow << " vs " << drift_fixed;
  EXPECT_GT(b[0].y1 - b[0].y0, 1.3 * (a[0].y1 - a[0].y0)) << "larger when followed";
  EXPECT_THROW(
      {
        render::ClipVideoOptions bad = small();
        bad.follow = "Hand";
        render::render_still(s, &clip, bad);
      },
      InputError);
}

TEST(MarkerTake, IsDrawnAloneWithOptionalLabels) {
  TempDir dir;
  const std::string take = shell_quote(test::shared_path("data/markers/cmu_01_01/01_01.c3d"));
  const test::CommandResult r =
      test::run_cli("render " + take + " --size 160x120 --no-caption --out " + shell_quote(dir.file("m.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test::CommandResult l =
      test::run_cli("render " + take + " --size 160x120 --no-caption --labels --out " + shell_quote(dir.file("l.png")));
  ASSERT_EQ(l.exit_code, 0) << l.err;
  const Image m = render::load_png(dir.file("m.png")), lab = render::load_png(dir.file("l.png"));
  long blue = 0;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const render::Rgb c = m.pixel(x, y);
      blue += c.b > c.r + 40;
    }
  EXPECT_GT(blue, 40) << "the markers are drawn";
  EXPECT_GT(render::compare_images(m, lab, 30).fraction_over_tolerance, 0.002) << "the labels add ink";
  EXPECT_EQ(test::run_cli("render " + take + " --follow root --out " + shell_quote(dir.file("x.png"))).exit_code, 1);
}

TEST(TrueTypeText, HasDescendersAndMoreThanAscii) {
  ASSERT_TRUE(render::truetype_font_loaded()) << "fonts-dejavu-core is installed by scripts/setup-deps.sh";
  EXPECT_GT(render::text_height(1), render::kGlyphHeight);
  auto lowest_ink = [](const std::string& text) {
    Image im(120, 40, {255, 255, 255});
    render::draw_text(im, 2, 2, text, {0, 0, 0}, 2);
    int lowest = -1;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        if (im.pixel(x, y).r < 128) lowest = y;
    return lowest;
  };
  EXPECT_GT(lowest_ink("agp"), lowest_ink("aaa") + 3) << "g and p reach below the baseline";
  EXPECT_GT(render::text_width("Müller 20 °C", 1), render::text_width("M", 1) * 5);
  EXPECT_GE(lowest_ink("é"), 0) << "a non-ASCII letter is drawn";
}

}  // namespace
}  // namespace animkit
