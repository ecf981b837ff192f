// Every frame of every shared BVH against the independent three.js-based reference
// (tools/reference/bvh_pose.mjs): joint world positions within 1e-6 of the skeleton's height.
#include <gtest/gtest.h>

#include <filesystem>

#include "../test_support.h"
#include "animkit/core/error.h"
#include "animkit/io/bvh.h"
#include "animkit/scene/pose.h"

using namespace animkit;

TEST(BvhReference, EveryFrameOfEverySharedFileAgrees) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const ScopedWarningHandler quiet([](const std::string&) {});  // Boxing_Toes' frame-count warning
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::shared_path("data/bvh")))
    if (e.path().extension() == ".bvh") files.push_back(e.path().string());
  files.push_back(test::shared_path("data/gltf/blender/blender_arm.bvh"));
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 11u);
  for (const std::string& file : files) {
    const BvhData b = load_bvh(file);
    const Scene s = bvh_to_scene(b, "clip");
    int code = 0;
    const std::string out =
        test::command_stdout("node " + test::shell_quote(test::source_path("tools/reference/bvh_pose.mjs")) + " " +
                                 test::shell_quote(file) + " --all-frames 2>/dev/null",
                             &code);
    ASSERT_EQ(code, 0) << file;
    const nlohmann::json ref = nlohmann::json::parse(out);
    ASSERT_EQ(static_cast<int>(ref.size()), b.frame_count()) << file;
    PoseWorkspace ws;
    PosedScene posed;
    PoseOptions o;
    o.meshes = false;
    double height = 0, worst = 0;
    int worst_frame = -1;
    std::string worst_joint;
    for (int f = 0; f < b.frame_count(); ++f) {
      pose_scene(s, &s.clips[0], static_cast<float>(f * s.clips[0].sample_period), o, ws, posed);
      const auto& nodes = ref[f]["nodes"];
      ASSERT_EQ(nodes.size(), s.nodes.size()) << file;
      for (size_t j = 0; j < nodes.size(); ++j) {
        const auto& w = nodes[j]["world"];
        const Eigen::Vector3d r(w[12].get<double>(), w[13].get<double>(), w[14].get<double>());
        const Eigen::Vector3d a = posed.node_world[j].block<3, 1>(0, 3).cast<double>();
        if (f == 0) height = std::max(height, r.cwiseAbs().maxCoeff());
        const double d = (a - r).norm();
        if (d > worst) {
          worst = d;
          worst_frame = f;
          worst_joint = s.nodes[j].name;
        }
      }
    }
    EXPECT_LE(worst, 1e-6 * height) << file << ": worst at frame " << worst_frame << ", joint " << worst_joint << " ("
                                    << worst / height << " of the height " << height << ")";
  }
}
