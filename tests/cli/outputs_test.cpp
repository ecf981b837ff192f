// All of a command's outputs appear together or not at all, and exit 0 means every number
// written is finite: each multi-output verb is made to fail on its last output.
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/obj.h"
#include "test_support.h"

namespace animkit::test {
namespace {

// Every file under `dir`, recursively, relative to it.
std::vector<std::string> tree(const TempDir& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir.path()))
    if (!e.is_directory()) out.push_back(fs::relative(e.path(), dir.path()).string());
  std::sort(out.begin(), out.end());
  return out;
}

void write_cube(const std::string& path, double scale) {
  CagePoints V;
  CageFaces F;
  box_cage(Eigen::Vector3d::Constant(-scale), Eigen::Vector3d::Constant(scale), 1, V, F);
  ObjMesh m;
  m.positions = V;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) m.triangles.push_back(static_cast<uint32_t>(F(f, k)));
  save_obj(m, path);
}

TEST(Outputs, SolveWritesNothingWhenItsReportFails) {
  TempDir d;
  const std::string dir = shared_path("data/markers/opensim/arm26/");
  const std::string cmd = "solve " + shell_quote(dir + "arm26_elbow_flex.trc") + " --skeleton " +
                          shell_quote(dir + "arm26.osim") + " --ball-joints --out " + shell_quote(d.file("motion.bvh")) +
                          " --save-markerset " + shell_quote(d.file("set.json"));
  const CommandResult bad = run_cli(cmd + " --report " + shell_quote(d.file("no/such/dir/report.json")));
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_TRUE(contains(bad.err, "report.json")) << bad.err;
  EXPECT_EQ(tree(d), std::vector<std::string>{}) << "a failed solve left files behind";
  const CommandResult good = run_cli(cmd + " --report " + shell_quote(d.file("report.json")));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_EQ(tree(d), (std::vector<std::string>{"motion.bvh", "report.json", "set.json"}));
}

TEST(Outputs, CageWritesNoWeightsWhenItsMeshOutputFails) {
  TempDir d;
  write_cube(d.file("mesh.obj"), 0.5);
  write_cube(d.file("cage.obj"), 1.0);
  write_cube(d.file("moved.obj"), 1.5);
  const std::string base = "cage " + shell_quote(d.file("mesh.obj")) + " --cage " + shell_quote(d.file("cage.obj")) +
                           " --deformed-cage " + shell_quote(d.file("moved.obj")) + " --weights-out " +
                           shell_quote(d.file("w.bin"));
  const CommandResult bad = run_cli(base + " --out " + shell_quote(d.file("missing/out.obj")));
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_EQ(tree(d), (std::vector<std::string>{"cage.obj", "mesh.obj", "moved.obj"}));
  // Thousands of threads asked for: the job runs (on as many as can be started) and is right.
  const CommandResult many = run_cli(base + " --out " + shell_quote(d.file("out.obj")) + " --threads 100000");
  ASSERT_EQ(many.exit_code, 0) << many.err;
  const ObjMesh out = load_obj(d.file("out.obj"));
  EXPECT_NEAR(out.positions.cwiseAbs().maxCoeff(), 0.75, 1e-9);  // the cube scaled by 1.5
}

TEST(Outputs, DemoWritesNothingWhenItsGifFails) {
  TempDir d;
  // An "ffmpeg" that fails: the GIF cannot be made, so the .glb and .obj files must not appear.
  const std::string fake = d.file("fake-ffmpeg");
  write_text(fake, "#!/bin/sh\ncat >/dev/null\nexit 3\n");
  fs::permissions(fake, fs::perms::owner_all);
  const CommandResult r = run_command("ANIMKIT_FFMPEG=" + shell_quote(fake) + " " + shell_quote(cli_path()) +
                                      " demo --out " + shell_quote(d.file("out")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "character.gif")) << r.err;
  std::vector<std::string> left = tree(d);
  EXPECT_EQ(left, std::vector<std::string>{"fake-ffmpeg"});
}

TEST(Outputs, PoseWritesNoObjWhenTheJsonCannotBeWritten) {
  TempDir d;
  // Translations that are finite floats but whose products overflow: the JSON would hold inf.
  nlohmann::json j = read_json(gltf_asset("SimpleSkin.gltf"));
  j["nodes"][0]["scale"] = {3e38, 3e38, 3e38};
  j["nodes"][1]["scale"] = {3e38, 3e38, 3e38};
  j["nodes"][2]["scale"] = {3e38, 3e38, 3e38};
  write_json(d.file("big.gltf"), j);
  const CommandResult r =
      run_cli("pose " + shell_quote(d.file("big.gltf")) + " --time 0 --json --out " + shell_quote(d.file("posed.obj")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "big.gltf")) << r.err;
  EXPECT_TRUE(contains(r.err, "not finite")) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(tree(d), std::vector<std::string>{"big.gltf"});
}

TEST(Outputs, NonFiniteAndHugeOptionsAreUsageErrors) {
  TempDir d;
  const std::string bvh = shell_quote(shared_path("data/bvh/cmu/01_01.bvh"));
  for (const std::string& opt : {"--scale nan", "--scale inf", "--fps nan", "--scale 1e400"}) {
    const CommandResult r = run_cli("convert " + bvh + " " + shell_quote(d.file("o.bvh")) + " " + opt);
    EXPECT_EQ(r.exit_code, 2) << opt << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "animkit: error:")) << r.err;
  }
  const CommandResult fps = run_cli("convert " + bvh + " " + shell_quote(d.file("o.bvh")) + " --fps 1e7");
  EXPECT_EQ(fps.exit_code, 1) << fps.err;
  EXPECT_TRUE(contains(fps.err, "--fps")) << fps.err;
  const CommandResult t = run_cli("pose " + shell_quote(gltf_asset("SimpleSkin.gltf")) + " --time 1e39 --loop --json");
  EXPECT_EQ(t.exit_code, 1) << t.err;
  EXPECT_TRUE(contains(t.err, "--time")) << t.err;
  const CommandResult ik = run_cli("ik " + bvh + " --target LeftHand=1e160,0,0 --json");
  EXPECT_EQ(ik.exit_code, 1) << ik.out;
  EXPECT_TRUE(contains(ik.err, "--target")) << ik.err;
  EXPECT_EQ(ik.out, "");
  EXPECT_EQ(tree(d), std::vector<std::string>{});
}

TEST(Outputs, CliParseErrorsCarryThePrefix) {
  const CommandResult r = run_cli("pose --no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("animkit: error:", 0), 0u) << r.err;
}

}  // namespace
}  // namespace animkit::test
