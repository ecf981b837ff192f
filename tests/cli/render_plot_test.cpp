// The render and plot verbs end to end: outputs, exit codes and error messages.
#include <gtest/gtest.h>

#include "animkit/render/image.h"
#include "../test_support.h"

namespace animkit::render {
namespace {

using test::run_cli;
using test::shell_quote;

struct Demo {
  test::TempDir dir;
  std::string glb;
  Demo() {
    EXPECT_EQ(run_cli("demo --out " + shell_quote(dir.path().string())).exit_code, 0);
    glb = shell_quote(dir.file("character.glb"));
  }
};

TEST(CliRender, PngGifAndMp4) {
  Demo d;
  auto r = run_cli("render " + d.glb + " --time 0.5 --size 96x72 --bones --wireframe --out " +
                   shell_quote(d.dir.file("a.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  const Image img = load_png(d.dir.file("a.png"));
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 72);
  r = run_cli("render " + d.glb + " --fps 8 --duration 0.5 --size 64x48 --out " + shell_quote(d.dir.file("a.gif")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 frames"), std::string::npos) << r.out;
  r = run_cli("render " + d.glb + " --fps 10 --size 65x49 --skinning rigid --out " + shell_quote(d.dir.file("a.mp4")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("10 frames"), std::string::npos) << r.out;
  r = run_cli("render " + d.glb +
              " --camera 2,1.5,3/0,0.9,0 --skinning dqs --no-ground --no-caption --size 64x48 --out " +
              shell_quote(d.dir.file("b.png")));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST(CliRender, BadInputIsAClearError) {
  Demo d;
  struct Case {
    std::string args, message;
    int code;
  } cases[] = {
      {"--out " + shell_quote(d.dir.file("x.jpg")), "unknown extension \".jpg\"", 1},
      {"--out " + shell_quote(d.dir.file("no/such/dir/x.png")), "cannot write", 1},
      {"--out " + shell_quote(d.dir.file("no/such/dir/x.gif")), "cannot write", 1},
      {"--size 0x0 --out " + shell_quote(d.dir.file("x.png")), "out of range", 1},
      {"--size 20000x20000 --out " + shell_quote(d.dir.file("x.png")), "out of range", 1},
      {"--size big --out " + shell_quote(d.dir.file("x.png")), "WIDTHxHEIGHT", 1},
      {"--fps 10 --out " + shell_quote(d.dir.file("x.png")), "a .png is one image", 1},
      {"--camera 1,2,3 --out " + shell_quote(d.dir.file("x.png")), "--camera", 1},
      {"--clip Nope --out " + shell_quote(d.dir.file("x.png")), "Nope", 1},
      {"--skinning quadratic --out " + shell_quote(d.dir.file("x.png")), "skinning", 2},
      {"--time 1 --fps 3 --out " + shell_quote(d.dir.file("x.gif")), "excludes", 2},
  };
  for (const Case& c : cases) {
    const auto r = run_cli("render " + d.glb + " " + c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  // Nothing but the demo's own files is left behind.
  for (const std::string& f : d.dir.list()) EXPECT_TRUE(f.rfind("character", 0) == 0) << f;
}

TEST(CliRender, MissingFfmpegIsAClearError) {
  Demo d;
  const auto no = test::run_command("ANIMKIT_FFMPEG=/nonexistent/ffmpeg " + shell_quote(test::cli_path()) + " render " +
                                    d.glb + " --out " + shell_quote(d.dir.file("y.gif")));
  EXPECT_EQ(no.exit_code, 1);
  EXPECT_NE(no.err.find("ffmpeg"), std::string::npos) << no.err;
}

TEST(CliPlot, KnotsAndClipTracks) {
  Demo d;
  auto r = run_cli("plot --out " + shell_quote(d.dir.file("curves.svg")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(test::read_text(d.dir.file("curves.svg")).find("Natural cubic"), std::string::npos);
  r = run_cli("plot --knots 0:0,1:1,3:0 --tangents 0,1,0 --out " + shell_quote(d.dir.file("curves.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("plot " + d.glb + " --clip Walk --joint Hips --out " + shell_quote(d.dir.file("hips.svg")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(test::read_text(d.dir.file("hips.svg")).find("Hips"), std::string::npos);
  r = run_cli("plot " + d.glb + " --joint Nobody --out " + shell_quote(d.dir.file("n.svg")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no node named \"Nobody\""), std::string::npos) << r.err;
  r = run_cli("plot --knots 0:0,1:x --out " + shell_quote(d.dir.file("n.svg")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--knots"), std::string::npos) << r.err;
  r = run_cli("plot --knots 0:0,1:1 --tangents 1,2,3 --out " + shell_quote(d.dir.file("n.svg")));
  EXPECT_EQ(r.exit_code, 1);
  r = run_cli("plot --out " + shell_quote(d.dir.file("n.pdf")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown extension"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace animkit::render
