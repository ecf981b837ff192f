// Agreement with the independent three.js-based reference (tools/reference/pose.mjs): every
// node's world matrix and every vertex, for every clip of every animated / skinned / morphed
// asset, at times spread over and slightly beyond each clip's range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../test_support.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

namespace animkit {
namespace {

using json = nlohmann::json;
using test::shell_quote;

// Tolerance: 1e-4 of the bounding-box diagonal (agreement measured so far is ~1e-7).
constexpr double kTolerance = 1e-4;

// Times over [start − 10 %, end + 10 %] at fractions that avoid key times, as float values (the
// reference is given their exact decimal expansion, so both sample the same number). Times
// exactly on an interior STEP key are moved: animkit compares float key times with a float t
// and the reference with a double, which is a documented boundary convention, not a bug.
std::vector<float> sample_times(const Clip* clip) {
  if (!clip) return {0.0f};
  const float s = clip->start_time(), d = clip->duration();
  std::vector<float> times;
  if (!(d > 0)) return {s - 0.5f, s, s + 0.5f};
  for (double f : {-0.1, 0.0, 0.13, 0.29, 0.47, 0.61, 0.83, 1.0, 1.1}) {
    float t = static_cast<float>(s + f * d);
    for (const Track& tr : clip->tracks)
      if (tr.interpolation == Interpolation::Step)
        for (size_t k = 1; k < tr.times.size(); ++k)
          if (t == tr.times[k]) t += 1e-3f * d;
    times.push_back(t);
  }
  return times;
}

std::string times_arg(const std::vector<float>& times) {
  std::string s;
  char buf[64];
  for (float t : times) {
    std::snprintf(buf, sizeof buf, "%s%.17g", s.empty() ? "" : ",", static_cast<double>(t));
    s += buf;
  }
  return s;
}

json run_reference(const std::string& file, int clip, const std::vector<float>& times) {
  test::TempDir tmp;
  const std::string err = tmp.file("stderr");
  std::string cmd = "node " + shell_quote(test::source_path("tools/reference/pose.mjs")) + " " + shell_quote(file);
  if (clip >= 0) cmd += " --clip " + std::to_string(clip);
  cmd += " --times " + times_arg(times) + " 2>" + shell_quote(err);
  int code = -1;
  const std::string out = test::command_stdout(cmd, &code);
  if (code != 0)
    throw std::runtime_error("reference failed (exit " + std::to_string(code) + "): " + cmd + "\n" +
                             test::read_text(err));
  return json::parse(out);
}

struct Worst {
  double value = 0;
  std::string where;
  void update(double v, const std::string& w) {
    if (v > value || std::isnan(v)) value = std::isnan(v) ? INFINITY : v, where = w;
  }
};

// Compares every clip of `file` (or the static pose if it has none) with the reference.
void compare_with_reference(const std::string& file) {
  const Scene s = load_gltf(file);
  double diag = test::bbox_diagonal(test::rest_pose(s));
  if (!(diag > 0)) diag = 1;
  const int nclips = static_cast<int>(s.clips.size());
  for (int ci = nclips ? 0 : -1; ci < nclips; ++ci) {
    const Clip* clip = ci >= 0 ? &s.clips[ci] : nullptr;
    SCOPED_TRACE(clip ? "clip " + std::to_string(ci) + " \"" + clip->name + "\"" : std::string("static pose"));
    const std::vector<float> times = sample_times(clip);
    json ref;
    ASSERT_NO_THROW(ref = run_reference(file, ci, times));
    ASSERT_TRUE(ref.is_array());
    ASSERT_EQ(ref.size(), times.size());
    Worst matrices, positions;
    PoseWorkspace ws;  // one workspace over all times: the cursor is exercised too
    PosedScene posed;
    for (size_t k = 0; k < times.size(); ++k) {
      const json& r = ref[k];
      const std::string at = "t=" + std::to_string(times[k]);
      if (clip)
        EXPECT_EQ(r["clip"], clip->name);
      else
        EXPECT_TRUE(r["clip"].is_null());
      pose_scene(s, clip, times[k], {}, ws, posed);
      const json& nodes = r["nodes"];
      ASSERT_EQ(nodes.size(), s.nodes.size());
      for (size_t i = 0; i < s.nodes.size(); ++i) {
        const json& n = nodes[i];
        if (!n["name"].is_null()) EXPECT_EQ(n["name"].get<std::string>(), s.nodes[i].name) << "node " << i;
        EXPECT_EQ(n["parent"].get<int>(), s.nodes[i].parent) << "node " << i;
        const json& w = n["world"];
        ASSERT_EQ(w.size(), 16u);
        double lin_scale = 1;
        for (int c = 0; c < 3; ++c)
          for (int row = 0; row < 3; ++row) lin_scale = std::max(lin_scale, std::abs(w[4 * c + row].get<double>()));
        const float* m = posed.node_world[i].data();  // column-major, as the reference prints
        for (int e = 0; e < 16; ++e) {
          const double ref_e = w[e].get<double>();
          const bool translation = e >= 12 && e <= 14;
          const double err = std::abs(m[e] - ref_e) / (translation ? diag : lin_scale);
          matrices.update(err, at + " node " + std::to_string(i) + " element " + std::to_string(e));
        }
      }
      const json& meshes = r["meshes"];
      ASSERT_EQ(meshes.size(), posed.meshes.size());
      for (size_t mi = 0; mi < posed.meshes.size(); ++mi) {
        const PosedMesh& pm = posed.meshes[mi];
        ASSERT_EQ(meshes[mi]["node"].get<int>(), pm.node);
        ASSERT_EQ(meshes[mi]["mesh"].get<int>(), pm.mesh);
        const json& prims = meshes[mi]["primitives"];
        ASSERT_EQ(prims.size(), pm.primitives.size());
        for (size_t pi = 0; pi < prims.size(); ++pi) {
          const json& p = prims[pi]["positions"];
          const Points& x = pm.primitives[pi].positions;
          ASSERT_EQ(p.size(), static_cast<size_t>(x.size()));
          double e = 0;
          size_t worst_v = 0;
          for (size_t v = 0; v < p.size(); ++v) {
            const double d = std::abs(x.data()[v] - p[v].get<double>());
            if (d > e || std::isnan(d)) e = std::isnan(d) ? INFINITY : d, worst_v = v / 3;
          }
          positions.update(e / diag, at + " mesh instance " + std::to_string(mi) + " primitive " + std::to_string(pi) +
                                         " vertex " + std::to_string(worst_v));
        }
      }
    }
    std::printf("[ measured ] %s %s: matrices %.2g, positions %.2g (of the bbox diagonal %.3g)\n",
                test::fs::path(file).filename().c_str(), clip ? clip->name.c_str() : "(static)", matrices.value,
                positions.value, diag);
    EXPECT_LE(matrices.value, kTolerance) << "worst at " << matrices.where;
    EXPECT_LE(positions.value, kTolerance) << "worst at " << positions.where;
  }
}

class ReferenceAgreement : public ::testing::TestWithParam<const char*> {};

TEST_P(ReferenceAgreement, EveryNodeAndVertexMatchesThreeJs) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  compare_with_reference(test::gltf_asset(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(SharedAssets, ReferenceAgreement,
                         ::testing::Values("AnimatedTriangle.gltf", "BoxAnimated.gltf", "BrainStem.glb",
                                           "CesiumMan.glb", "Fox.glb", "RiggedFigure.glb", "RiggedSimple.gltf",
                                           "SimpleSkin.gltf", "AnimatedMorphCube/AnimatedMorphCube.gltf",
                                           "SimpleMorph/SimpleMorph.gltf",
                                           "MorphPrimitivesTest/MorphPrimitivesTest.gltf",
                                           "blender/blender_arm_cubic.glb", "blender/blender_arm_sampled.glb"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n = n.substr(n.rfind('/') + 1);
                           n = n.substr(0, n.find('.'));
                           return n;
                         });

TEST(ReferenceAgreement, DemoCharacterWrittenByTheCli) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  test::TempDir dir;
  const test::CommandResult r = test::run_cli("demo --out " + shell_quote(dir.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  compare_with_reference(dir.file("character.glb"));
}

// The contract for a missing tool, checked by re-running this binary without node on PATH:
// the test fails and says how to install it, or is skipped when ANIMKIT_SKIP_REFERENCE=1.
TEST(ReferenceTool, MissingNodeFailsWithTheSetupHintOrSkipsWhenAsked) {
  const std::string self = test::fs::read_symlink("/proc/self/exe").string();
  const std::string run = shell_quote(self) + " --gtest_filter=ReferenceAgreement.DemoCharacterWrittenByTheCli";
  test::CommandResult r = test::run_command("env -u ANIMKIT_SKIP_REFERENCE PATH=/nonexistent " + run);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_TRUE(test::contains(r.out, "bash tools/reference/check_setup.sh")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "node")) << r.out;
  r = test::run_command("env PATH=/nonexistent ANIMKIT_SKIP_REFERENCE=1 " + run);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(test::contains(r.out, "SKIPPED")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "ANIMKIT_SKIP_REFERENCE=1")) << r.out;
}

}  // namespace
}  // namespace animkit
