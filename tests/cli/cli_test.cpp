// The animkit command line, run as a process: exit codes, --help, the info/pose JSON contract,
// OBJ output, error messages (file: place: problem) and no output on failure, demo.
#include <gtest/gtest.h>

#include <sstream>

#include "../test_support.h"

namespace animkit {
namespace {

using json = nlohmann::json;
using test::contains;
using test::run_cli;
using test::shell_quote;
using test::TempDir;

std::string asset(const std::string& rel) { return shell_quote(test::gltf_asset(rel)); }

size_t count_lines_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) n += line.rfind(prefix, 0) == 0;
  return n;
}

// --- Usage -------------------------------------------------------------------------------

TEST(CliUsage, HelpOnEveryVerbExitsZero) {
  const test::CommandResult top = run_cli("--help");
  EXPECT_EQ(top.exit_code, 0) << top.err;
  for (const char* verb : {"info", "pose", "demo", "convert"}) {
    EXPECT_TRUE(contains(top.out, verb)) << "top-level help lists " << verb << ":\n" << top.out;
    const test::CommandResult r = run_cli(std::string(verb) + " --help");
    EXPECT_EQ(r.exit_code, 0) << verb << ": " << r.err;
    EXPECT_TRUE(contains(r.out, "--help")) << verb << ":\n" << r.out;
  }
  EXPECT_TRUE(contains(run_cli("pose --help").out, "--time"));
  EXPECT_TRUE(contains(run_cli("pose --help").out, "--clip"));
  EXPECT_TRUE(contains(run_cli("info --help").out, "--json"));
  EXPECT_TRUE(contains(run_cli("demo --help").out, "--out"));
  EXPECT_EQ(run_cli("--version").exit_code, 0);
}

TEST(CliUsage, UsageErrorsExitTwo) {
  EXPECT_EQ(run_cli("").exit_code, 2);                                          // no verb
  EXPECT_EQ(run_cli("explode").exit_code, 2);                                   // unknown verb
  EXPECT_EQ(run_cli("info --frobnicate " + asset("Fox.glb")).exit_code, 2);     // unknown option
  EXPECT_EQ(run_cli("info").exit_code, 2);                                      // missing FILE
  EXPECT_EQ(run_cli("pose " + asset("Fox.glb") + " --time abc").exit_code, 2);  // not a number
  const test::CommandResult r = run_cli("explode");
  EXPECT_FALSE(r.err.empty()) << "usage errors say something on stderr";
  EXPECT_TRUE(r.out.empty() || !contains(r.out, "error")) << r.out;
}

// --- info --------------------------------------------------------------------------------

TEST(CliInfo, JsonHasTheCounts) {
  const test::CommandResult r = run_cli("info --json " + asset("CesiumMan.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["node_count"], 22);
  EXPECT_EQ(j["joint_count"], 19);
  ASSERT_EQ(j["nodes"].size(), 22u);
  EXPECT_EQ(j["nodes"][0]["name"], "Z_UP");
  EXPECT_EQ(j["nodes"][0]["parent"], -1);
  ASSERT_EQ(j["skins"].size(), 1u);
  EXPECT_EQ(j["skins"][0]["joints"], 19);
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_NEAR(j["clips"][0]["start"].get<double>(), 0.0417, 1e-3);
  EXPECT_NEAR(j["clips"][0]["end"].get<double>(), 2.0, 1e-3);
  EXPECT_NEAR(j["clips"][0]["duration"].get<double>(), 1.958, 1e-3);
  EXPECT_EQ(j["clips"][0]["channels"], 57);
  ASSERT_EQ(j["meshes"].size(), 1u);
  EXPECT_EQ(j["meshes"][0]["vertices"], 3273);
  EXPECT_EQ(j["meshes"][0]["triangles"], 4672);
  EXPECT_EQ(j["meshes"][0]["skinned"], true);
  EXPECT_EQ(j["meshes"][0]["morph_targets"], 0);
}

TEST(CliInfo, JsonForMorphAndMultiClipFiles) {
  json j = json::parse(run_cli("info --json " + asset("Fox.glb")).out);
  ASSERT_EQ(j["clips"].size(), 3u);
  EXPECT_EQ(j["clips"][0]["name"], "Survey");
  EXPECT_EQ(j["clips"][1]["name"], "Walk");
  EXPECT_EQ(j["clips"][2]["name"], "Run");
  j = json::parse(run_cli("info --json " + asset("MorphPrimitivesTest/MorphPrimitivesTest.gltf")).out);
  EXPECT_EQ(j["meshes"][0]["primitives"], 2);
  EXPECT_EQ(j["meshes"][0]["morph_targets"], 1);
  EXPECT_EQ(j["meshes"][0]["skinned"], false);
  EXPECT_TRUE(j["clips"].empty());
}

TEST(CliInfo, TextOutputMentionsTheCounts) {
  const test::CommandResult r = run_cli("info " + asset("BrainStem.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "34159 vertices")) << r.out;
  EXPECT_TRUE(contains(r.out, "59 primitive")) << r.out;
}

// --- pose --------------------------------------------------------------------------------

TEST(CliPose, JsonFollowsTheContract) {
  const test::CommandResult r = run_cli("pose " + asset("Fox.glb") + " --clip Walk --time 0.3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["clip"], "Walk");
  EXPECT_DOUBLE_EQ(j["time"].get<double>(), 0.3);
  ASSERT_TRUE(j["nodes"].is_array());
  ASSERT_EQ(j["nodes"].size(), 26u);
  for (const json& n : j["nodes"]) {
    ASSERT_TRUE(n.contains("name") && n["name"].is_string());
    ASSERT_TRUE(n["parent"].is_number_integer());
    EXPECT_GE(n["parent"].get<int>(), -1);
    EXPECT_LT(n["parent"].get<int>(), 26);
    ASSERT_EQ(n["world"].size(), 16u);
    for (const json& x : n["world"]) ASSERT_TRUE(x.is_number());
    EXPECT_DOUBLE_EQ(n["world"][15].get<double>(), 1.0);  // affine, column-major
    EXPECT_DOUBLE_EQ(n["world"][3].get<double>(), 0.0);
  }
  ASSERT_EQ(j["meshes"].size(), 1u);
  const json& m = j["meshes"][0];
  EXPECT_TRUE(m["node"].is_number_integer());
  EXPECT_EQ(m["mesh"], 0);
  ASSERT_EQ(m["primitives"].size(), 1u);
  EXPECT_EQ(m["primitives"][0]["positions"].size(), 3u * 1728);
  // By index gives the same.
  const json k = json::parse(run_cli("pose " + asset("Fox.glb") + " --clip 1 --time 0.3 --json").out);
  EXPECT_EQ(k["nodes"], j["nodes"]);
  EXPECT_EQ(k["meshes"], j["meshes"]);
}

TEST(CliPose, StaticFileHasNullClip) {
  const test::CommandResult r =
      run_cli("pose " + asset("MorphPrimitivesTest/MorphPrimitivesTest.gltf") + " --time 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["clip"].is_null());
  ASSERT_EQ(j["meshes"][0]["primitives"].size(), 2u);
  EXPECT_EQ(j["meshes"][0]["primitives"][0]["positions"].size() + j["meshes"][0]["primitives"][1]["positions"].size(),
            90u);
}

TEST(CliPose, DefaultClipIsTheFirstAndLoopWraps) {
  const json a = json::parse(run_cli("pose " + asset("CesiumMan.glb") + " --time 0.5 --json").out);
  EXPECT_EQ(a["clip"], "animation_0");
  const json b = json::parse(run_cli("pose " + asset("CesiumMan.glb") + " --time 2.458333 --loop --json").out);
  // 2.458333 wraps to 0.5 in [0.0417, 2.0]: same pose within float rounding.
  double worst = 0;
  for (size_t i = 0; i < a["nodes"].size(); ++i)
    for (int e = 0; e < 16; ++e)
      worst =
          std::max(worst, std::abs(a["nodes"][i]["world"][e].get<double>() - b["nodes"][i]["world"][e].get<double>()));
  EXPECT_LT(worst, 1e-4);
  const json c = json::parse(run_cli("pose " + asset("CesiumMan.glb") + " --time 2.458333 --json").out);
  double diff = 0;
  for (size_t i = 0; i < a["nodes"].size(); ++i)
    for (int e = 0; e < 16; ++e)
      diff =
          std::max(diff, std::abs(a["nodes"][i]["world"][e].get<double>() - c["nodes"][i]["world"][e].get<double>()));
  EXPECT_GT(diff, 1e-3) << "without --loop the time clamps to the last key";
}

TEST(CliPose, OutWritesAnObjWithTheRightVertexCount) {
  TempDir dir;
  const std::string out = dir.file("posed.obj");
  const test::CommandResult r = run_cli("pose " + asset("CesiumMan.glb") + " --time 1 --out " + shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(dir.list(), std::vector<std::string>{"posed.obj"});
  const std::string obj = test::read_text(out);
  EXPECT_EQ(count_lines_starting(obj, "v "), 3273u);
  EXPECT_EQ(count_lines_starting(obj, "vn "), 3273u);
  EXPECT_EQ(count_lines_starting(obj, "f "), 4672u);
  // Same numbers as --json (OBJ prints 9 significant digits).
  const json j = json::parse(run_cli("pose " + asset("CesiumMan.glb") + " --time 1 --json").out);
  std::istringstream in(obj);
  std::string line;
  while (std::getline(in, line) && line.rfind("v ", 0) != 0) {
  }
  float x, y, z;
  ASSERT_EQ(std::sscanf(line.c_str(), "v %f %f %f", &x, &y, &z), 3);
  const json& p = j["meshes"][0]["primitives"][0]["positions"];
  EXPECT_NEAR(x, p[0].get<double>(), 1e-6);
  EXPECT_NEAR(y, p[1].get<double>(), 1e-6);
  EXPECT_NEAR(z, p[2].get<double>(), 1e-6);
}

// --skinning on every verb that poses a mesh: pose, render, ik (--out .obj) and demo.
TEST(CliSkinning, EveryVerbThatPosesAMeshTakesIt) {
  TempDir dir;
  const std::string cesium = asset("CesiumMan.glb");
  auto positions = [&](const std::string& method) {
    const test::CommandResult r = run_cli("pose " + cesium + " --time 1 --json --skinning " + method);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out)["meshes"][0]["primitives"][0]["positions"].get<std::vector<double>>();
  };
  const std::vector<double> lbs = positions("lbs"), dqs = positions("dqs"), rigid = positions("rigid");
  ASSERT_EQ(lbs.size(), dqs.size());
  double dqs_vs_lbs = 0, rigid_vs_lbs = 0;
  for (size_t i = 0; i < lbs.size(); ++i) {
    ASSERT_TRUE(std::isfinite(dqs[i]) && std::isfinite(rigid[i]));
    dqs_vs_lbs = std::max(dqs_vs_lbs, std::abs(dqs[i] - lbs[i]));
    rigid_vs_lbs = std::max(rigid_vs_lbs, std::abs(rigid[i] - lbs[i]));
  }
  EXPECT_GT(dqs_vs_lbs, 1e-4);  // the methods differ where joints blend
  EXPECT_GT(rigid_vs_lbs, 1e-4);
  const test::CommandResult ik =
      run_cli("ik " + cesium + " --target Skeleton_arm_joint_L__3_=0.45,1.0,0.2 --skinning dqs --out " +
              shell_quote(dir.file("ik.obj")));
  EXPECT_EQ(ik.exit_code, 0) << ik.err;
  EXPECT_EQ(count_lines_starting(test::read_text(dir.file("ik.obj")), "v "), 3273u);
  const test::CommandResult demo = run_cli("demo --out " + shell_quote(dir.file("demo")) + " --skinning dqs --json");
  EXPECT_EQ(demo.exit_code, 0) << demo.err;
  for (const std::string& verb :
       {"pose " + cesium + " --time 0", "render " + cesium + " --out " + shell_quote(dir.file("x.png")),
        "ik " + cesium + " --target a=1,2,3", "demo --out " + shell_quote(dir.file("d2"))})
    EXPECT_EQ(run_cli(verb + " --skinning blend").exit_code, 2) << verb;
}

// --- Errors ------------------------------------------------------------------------------

// Errors exit 1 with "animkit: error: FILE: PLACE: PROBLEM" on stderr and leave the output
// directory as it was (no output, no temporary files).
void expect_failure(const std::string& args, const TempDir& dir, std::initializer_list<std::string> fragments) {
  const auto before = dir.list();
  const test::CommandResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 1) << args << "\nstderr: " << r.err;
  EXPECT_EQ(r.err.rfind("animkit: error: ", 0), 0u) << r.err;
  for (const std::string& f : fragments) EXPECT_TRUE(contains(r.err, f)) << "expected \"" << f << "\" in: " << r.err;
  EXPECT_EQ(dir.list(), before) << args;
}

TEST(CliErrors, BadGlbWritesNoOutput) {
  TempDir dir;
  const auto bytes = test::read_bytes(test::gltf_asset("CesiumMan.glb"));
  const std::string bad = dir.file("bad.glb");
  test::write_bytes(bad, std::vector<unsigned char>(bytes.begin(), bytes.begin() + bytes.size() / 2));
  const std::string out = dir.file("out.obj");
  expect_failure("pose " + shell_quote(bad) + " --time 0 --out " + shell_quote(out), dir,
                 {bad + ": byte 8: ", "truncated"});
  EXPECT_FALSE(test::fs::exists(out));
  expect_failure("info " + shell_quote(bad), dir, {bad + ": byte 8: "});
}

TEST(CliErrors, CorruptJsonAccessorNamesThePlace) {
  TempDir dir;
  json j = test::read_json(test::gltf_asset("SimpleSkin.gltf"));
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  const std::string bad = dir.file("bad.gltf");
  test::write_json(bad, j);
  expect_failure("pose " + shell_quote(bad) + " --time 0 --json --out " + shell_quote(dir.file("o.obj")), dir,
                 {bad + ": meshes[0].primitives[0].attributes.POSITION: ", "accessor index 99"});
}

TEST(CliErrors, UnknownClipAndMissingFile) {
  TempDir dir;
  const std::string out = dir.file("o.obj");
  expect_failure("pose " + asset("Fox.glb") + " --clip Dance --time 0 --out " + shell_quote(out), dir,
                 {"Fox.glb: --clip Dance: ", "Survey"});
  expect_failure("pose " + asset("Fox.glb") + " --clip 3 --time 0", dir, {"--clip 3"});
  expect_failure("info " + shell_quote(dir.file("missing.glb")), dir, {dir.file("missing.glb") + ": ", "cannot open"});
}

TEST(CliErrors, UnwritableOutput) {
  TempDir dir;
  const std::string out = dir.file("no/such/dir/o.obj");
  expect_failure("pose " + asset("AnimatedTriangle.gltf") + " --time 0 --out " + shell_quote(out), dir, {out});
  expect_failure("pose " + asset("AnimatedTriangle.gltf") + " --time 0 --out " + shell_quote(dir.file("o.png")), dir,
                 {"--out"});
}

TEST(CliErrors, WarningsGoToStderrOnce) {
  const std::string file = test::gltf_asset("malformed/AnimatedTriangle_legacy_target_id.gltf");
  const test::CommandResult r = run_cli("info " + shell_quote(file));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines_starting(r.err, "warning: "), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, file)) << r.err;
  EXPECT_FALSE(contains(r.out, "warning")) << "stdout stays clean:\n" << r.out;
}

// --- demo --------------------------------------------------------------------------------

TEST(CliDemo, WritesTheGlbFourObjsAndAGif) {
  TempDir dir;
  const std::string out = (dir.path() / "demo").string();  // created if missing
  const test::CommandResult r = run_cli("demo --out " + shell_quote(out) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> files;
  for (const auto& e : test::fs::directory_iterator(out)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"character.gif", "character.glb", "character_t0.00.obj",
                                             "character_t0.25.obj", "character_t0.50.obj", "character_t0.75.obj"}));
  const json j = json::parse(r.out);
  EXPECT_EQ(j["obj"].size(), 4u);
  EXPECT_GE(j["joints"].get<int>(), 15);
  EXPECT_EQ(j["clip"], "Walk");
  // Each OBJ has the character's vertex count, and the poses differ.
  const size_t nv = j["vertices"].get<size_t>();
  std::string previous;
  for (const std::string& f : files) {
    if (f == "character.glb" || f == "character.gif") continue;
    const std::string obj = test::read_text(out + "/" + f);
    EXPECT_EQ(count_lines_starting(obj, "v "), nv) << f;
    EXPECT_EQ(count_lines_starting(obj, "f "), j["triangles"].get<size_t>()) << f;
    EXPECT_NE(obj, previous) << f;
    previous = obj;
  }
  // The .glb is readable back by the CLI itself.
  const json info = json::parse(run_cli("info --json " + shell_quote(out + "/character.glb")).out);
  EXPECT_EQ(info["meshes"][0]["vertices"], j["vertices"]);
  EXPECT_EQ(info["clips"][0]["name"], "Walk");
}

TEST(CliDemo, TextOutputWithoutJson) {
  TempDir dir;
  const test::CommandResult r = run_cli("demo --out " + shell_quote(dir.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines_starting(r.out, "wrote "), 6u) << r.out;  // .glb, four .obj, .gif
}

}  // namespace
}  // namespace animkit
