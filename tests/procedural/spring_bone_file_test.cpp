// VRMC_springBone in files: read, written back unchanged, written when a verb adds springs;
// every malformed part an error naming the JSON path, exit 1 and nothing written.
#include <gtest/gtest.h>

#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "test_support.h"

namespace animkit::test {
namespace {

// SimpleSkin (node 0 the mesh, node 1 → node 2 the joints) with `ext` as its VRMC_springBone.
std::string simple_skin_with(TempDir& d, const nlohmann::json& ext, const std::string& name = "s.gltf") {
  nlohmann::json j = nlohmann::json::parse(read_text(gltf_asset("SimpleSkin.gltf")));
  j["extensions"]["VRMC_springBone"] = ext;
  j["extensionsUsed"] = {"VRMC_springBone"};
  const std::string path = d.file(name);
  write_json(path, j);
  return path;
}

nlohmann::json good_extension() {
  return {
      {"specVersion", "1.0"},
      {"colliders", {{{"node", 0}, {"shape", {{"sphere", {{"offset", {0, 0.5, 0}}, {"radius", 0.2}}}}}}}},
      {"colliderGroups", {{{"name", "body"}, {"colliders", {0}}}}},
      {"springs",
       {{{"name", "tail"},
         {"joints", {{{"node", 1}, {"stiffness", 0.7}, {"dragForce", 0.3}, {"gravityDir", {1, 0, 0}}}, {{"node", 2}}}},
         {"colliderGroups", {0}},
         {"center", 1}}}}};
}

TEST(SpringBoneFile, ReadWithTheSpecificationsDefaults) {
  TempDir d;
  const Scene s = load_scene(simple_skin_with(d, good_extension()));
  ASSERT_EQ(s.springs.springs.size(), 1u);
  const Spring& sp = s.springs.springs[0];
  EXPECT_EQ(sp.name, "tail");
  EXPECT_EQ(sp.center, 1);
  ASSERT_EQ(sp.joints.size(), 2u);
  EXPECT_EQ(sp.joints[0].node, 1);
  EXPECT_FLOAT_EQ(sp.joints[0].stiffness, 0.7f);
  EXPECT_FLOAT_EQ(sp.joints[0].drag_force, 0.3f);
  EXPECT_EQ(sp.joints[0].gravity_dir, Vec3(1, 0, 0));
  EXPECT_EQ(sp.joints[1].stiffness, 1.0f);  // defaults
  EXPECT_EQ(sp.joints[1].drag_force, 0.5f);
  EXPECT_EQ(sp.joints[1].gravity_power, 0.0f);
  EXPECT_EQ(sp.joints[1].gravity_dir, Vec3(0, -1, 0));
  ASSERT_EQ(s.springs.colliders.size(), 1u);
  EXPECT_EQ(s.springs.colliders[0].offset, Vec3(0, 0.5f, 0));
  EXPECT_FLOAT_EQ(s.springs.colliders[0].radius, 0.2f);
  EXPECT_EQ(s.springs.groups[0].colliders, std::vector<int>{0});
}

TEST(SpringBoneFile, WrittenBackAsItWasAndWrittenWhenChanged) {
  TempDir d;
  const nlohmann::json ext = good_extension();
  const std::string in = simple_skin_with(d, ext), out = d.file("out.gltf");
  // A verb that does not touch the springs (convert) keeps the extension's JSON as it was.
  ASSERT_EQ(run_cli("convert " + shell_quote(in) + " " + shell_quote(out)).exit_code, 0);
  const nlohmann::json written = nlohmann::json::parse(read_text(out));
  EXPECT_EQ(written["extensions"]["VRMC_springBone"], ext);
  // `springs add` writes every parameter of the new spring, and the file reads back the same.
  const std::string added = d.file("added.glb");
  const CommandResult r =
      run_cli("springs add " + shell_quote(gltf_asset("Fox.glb")) +
              " --chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --stiffness 0.25 --drag 0.75"
              " --gravity-power 2 --gravity-dir 0,0,-1 --hit-radius 1.5 --center b_Hip_01"
              " --sphere b_Hip_01:4:0,1,2 --capsule b_LeftLeg01_015:3:0,0,0:0,10,0 --name tail --out " +
              shell_quote(added));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Scene fox = load_scene(added);
  ASSERT_EQ(fox.springs.springs.size(), 1u);
  const Spring& sp = fox.springs.springs[0];
  EXPECT_EQ(sp.name, "tail");
  ASSERT_EQ(sp.joints.size(), 3u);
  EXPECT_EQ(fox.nodes[sp.joints[2].node].name, "b_Tail03_014");
  EXPECT_EQ(fox.nodes[sp.center].name, "b_Hip_01");
  for (const SpringJoint& j : sp.joints) {
    EXPECT_FLOAT_EQ(j.stiffness, 0.25f);
    EXPECT_FLOAT_EQ(j.drag_force, 0.75f);
    EXPECT_FLOAT_EQ(j.gravity_power, 2);
    EXPECT_EQ(j.gravity_dir, Vec3(0, 0, -1));
    EXPECT_FLOAT_EQ(j.hit_radius, 1.5f);
  }
  ASSERT_EQ(fox.springs.colliders.size(), 2u);
  EXPECT_EQ(fox.springs.colliders[1].shape, SpringCollider::Shape::Capsule);
  EXPECT_EQ(fox.springs.colliders[1].tail, Vec3(0, 10, 0));
  EXPECT_EQ(fox.springs.colliders[0].offset, Vec3(0, 1, 2));
  // The Fox keeps everything else; the file is valid glTF.
  const Scene orig = load_scene(gltf_asset("Fox.glb"));
  EXPECT_EQ(fox.clips.size(), orig.clips.size());
  EXPECT_EQ(fox.meshes.size(), orig.meshes.size());
  EXPECT_EQ(fox.images.size(), orig.images.size());
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const nlohmann::json v = nlohmann::json::parse(
      command_stdout("node " + shell_quote(source_path("tools/reference/validate.mjs")) + " " + shell_quote(added)));
  EXPECT_EQ(v["numErrors"], 0) << v.dump();
  // simulate's output too.
  const std::string baked = d.file("baked.glb");
  ASSERT_EQ(run_cli("simulate " + shell_quote(added) + " --clip Run --out " + shell_quote(baked)).exit_code, 0);
  const nlohmann::json vb = nlohmann::json::parse(
      command_stdout("node " + shell_quote(source_path("tools/reference/validate.mjs")) + " " + shell_quote(baked)));
  EXPECT_EQ(vb["numErrors"], 0) << vb.dump();
  EXPECT_EQ(load_scene(baked).springs, fox.springs);  // the springs stay in the file
}

TEST(SpringBoneFile, PoseAndRenderSimulateOnTheFly) {
  TempDir d;
  const std::string sprung = d.file("sprung.glb"), baked = d.file("baked.glb");
  ASSERT_EQ(run_cli("springs add " + shell_quote(gltf_asset("Fox.glb")) +
                    " --chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --gravity-power 20 --out " + shell_quote(sprung))
                .exit_code,
            0);
  ASSERT_EQ(run_cli("simulate " + shell_quote(sprung) + " --clip Run --out " + shell_quote(baked)).exit_code, 0);
  auto tip = [&](const std::string& file, const std::string& extra) {
    const CommandResult r = run_cli("pose " + shell_quote(file) + " --clip Run --time 0.5 --json " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const auto& n : j["nodes"])
      if (n["name"] == "b_Tail03_014") return Vec3(n["world"][12], n["world"][13], n["world"][14]);
    return Vec3(NAN, NAN, NAN);
  };
  const double size = bbox_diagonal(rest_pose(load_scene(sprung)));
  // pose simulates (60 Hz from the clip's start): what simulate baked, at one of its keys.
  EXPECT_LT((tip(sprung, "") - tip(baked, "--no-springs")).norm(), 1e-4 * size);
  // --no-springs: the clip as it is, the tail elsewhere.
  EXPECT_GT((tip(sprung, "") - tip(sprung, "--no-springs")).norm(), 0.05 * size);
  // Past the clip's end the body does what pose does without springs: holds its last pose, or
  // with --loop replays the clip (the springs change only the spring bones).
  for (const std::string loop : {"", " --loop"}) {
    auto hips = [&](const std::string& extra) {
      const nlohmann::json j = nlohmann::json::parse(
          run_cli("pose " + shell_quote(sprung) + " --clip Run --time 3 --json" + loop + extra).out);
      for (const auto& n : j["nodes"])
        if (n["name"] == "b_Hip_01") return Vec3(n["world"][12], n["world"][13], n["world"][14]);
      return Vec3(NAN, NAN, NAN);
    };
    EXPECT_LT((hips("") - hips(" --no-springs")).norm(), 1e-5 * size) << loop;
  }
  // A render of the file runs the simulation too (and --no-springs skips it).
  for (const std::string flag : {"", " --no-springs"})
    EXPECT_EQ(run_cli("render " + shell_quote(sprung) + " --clip Run --time 0.5 --size 64x48 --out " +
                      shell_quote(d.file("f.png")) + flag)
                  .exit_code,
              0);
  // info lists the spring.
  const nlohmann::json info = nlohmann::json::parse(run_cli("info " + shell_quote(sprung) + " --json").out);
  ASSERT_EQ(info["springs"].size(), 1u);
  EXPECT_EQ(info["springs"][0]["joints"], nlohmann::json({"b_Tail01_012", "b_Tail02_013", "b_Tail03_014"}));
}

TEST(SpringBoneFile, MalformedSpringsAreErrorsNamingTheJsonPath) {
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::vector<std::string> fragments;
  };
  const std::string base = "extensions.VRMC_springBone.";
  const std::vector<Case> cases = {
      {[](nlohmann::json& e) {
         e["springs"][0]["joints"] = {{{"node", 2}}, {{"node", 1}}};
       },
       {base + "springs[0].joints[1].node", "not below"}},
      {[](nlohmann::json& e) {
         e["springs"][0]["joints"] = {{{"node", 0}}, {{"node", 2}}};
       },
       {base + "springs[0].joints[1].node", "not below"}},
      {[](nlohmann::json& e) { e["springs"][0]["joints"][1]["node"] = 9; },
       {base + "springs[0].joints[1].node", "index"}},
      {[](nlohmann::json& e) { e["springs"][0]["joints"][0]["stiffness"] = -1; },
       {base + "springs[0].joints[0].stiffness", "range"}},
      {[](nlohmann::json& e) { e["springs"][0]["joints"][0]["dragForce"] = 1.5; },
       {base + "springs[0].joints[0].dragForce", "range"}},
      {[](nlohmann::json& e) { e["springs"][0]["joints"][0]["hitRadius"] = "big"; },
       {base + "springs[0].joints[0].hitRadius", "number"}},
      {[](nlohmann::json& e) {
         e["springs"][0]["joints"][0]["gravityDir"] = {0, 1};
       },
       {base + "springs[0].joints[0].gravityDir", "3 numbers"}},
      {[](nlohmann::json& e) { e["colliders"][0]["shape"]["sphere"]["radius"] = 0; },
       {base + "colliders[0].shape.sphere.radius", "greater than 0"}},
      {[](nlohmann::json& e) { e["colliders"][0]["shape"]["sphere"]["radius"] = -2; },
       {base + "colliders[0].shape.sphere.radius", "range"}},
      {[](nlohmann::json& e) { e["colliders"][0]["shape"] = nlohmann::json::object(); },
       {base + "colliders[0].shape", "exactly one"}},
      {[](nlohmann::json& e) { e["colliderGroups"][0]["colliders"] = {3}; },
       {base + "colliderGroups[0].colliders[0]", "collider"}},
      {[](nlohmann::json& e) { e["springs"][0]["colliderGroups"] = {1}; }, {base + "springs[0].colliderGroups[0]"}},
      {[](nlohmann::json& e) { e["springs"][0]["center"] = 2; }, {base + "springs[0].center", "ancestors"}},
      {[](nlohmann::json& e) { e["springs"][1] = e["springs"][0]; },
       {base + "springs[1].joints[0].node", "earlier spring"}},
      {[](nlohmann::json& e) { e["springs"][0]["joints"] = 4; }, {base + "springs[0].joints", "array"}},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    TempDir d;
    nlohmann::json ext = good_extension();
    cases[i].edit(ext);
    const std::string in = simple_skin_with(d, ext), out = d.file("out.glb");
    for (const std::string& verb : {std::string("info"), std::string("convert"), std::string("simulate")}) {
      const std::string args = verb == "info"      ? ""
                               : verb == "convert" ? " " + shell_quote(out)
                                                   : " --out " + shell_quote(out);
      const CommandResult r = run_cli(verb + " " + shell_quote(in) + args);
      EXPECT_EQ(r.exit_code, 1) << "case " << i << " " << verb << ": " << r.err;
      EXPECT_TRUE(contains(r.err, "s.gltf")) << r.err;
      for (const std::string& f : cases[i].fragments) EXPECT_TRUE(contains(r.err, f)) << "case " << i << ": " << r.err;
      EXPECT_FALSE(fs::exists(out));
    }
  }
}

TEST(SpringBoneFile, BadVerbInputIsExitOneAndWritesNothing) {
  TempDir d;
  const std::string out = d.file("out.glb"), fox = shell_quote(gltf_asset("Fox.glb"));
  struct Case {
    std::string args;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"springs add " + fox + " --chain b_Tail01_012 b_Tial02_013", {"b_Tial02_013", "b_Tail02_013"}},
      {"springs add " + fox + " --chain b_Tail02_013 b_Tail01_012", {"not below"}},
      {"springs add " + fox + " --chain b_Tail01_012 b_Tail02_013 --sphere b_Hip_01:0", {"radius"}},
      {"springs add " + fox + " --chain b_Tail01_012 b_Tail02_013 --gravity-dir 0,1", {"--gravity-dir"}},
      {"springs add " + fox + " --chain b_Tail01_012 b_Tail02_013 --center b_Head_05", {"center"}},
      {"simulate " + fox, {"no springs"}},
      {"constrain " + fox + " --rotation b_Head_05,b_Neck_04 --rotation b_Neck_04,b_Head_05", {"cycle"}},
      {"constrain " + fox + " --aim b_Head_05,b_Neck_04,+W", {"axis"}},
      {"constrain " + fox + " --rotation b_Head_05,b_Head_05", {"another node"}},
      {"constrain " + fox + " --roll b_Head_05,b_Nekc_04,X", {"b_Nekc_04", "b_Neck_04"}},
      {"constrain " + fox + " --rotation b_Head_05,b_Neck_04,2", {"weight"}},
  };
  for (const Case& c : cases) {
    const CommandResult r = run_cli(c.args + " --out " + shell_quote(out));
    EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;
    for (const std::string& f : c.fragments) EXPECT_TRUE(contains(r.err, f)) << c.args << ": " << r.err;
    EXPECT_FALSE(contains(r.err, "terminate")) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

}  // namespace
}  // namespace animkit::test
