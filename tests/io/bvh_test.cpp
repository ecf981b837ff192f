// BVH reader/writer: channel orders, round trips, real files, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "animkit/core/error.h"
#include "animkit/core/euler.h"
#include "animkit/io/bvh.h"
#include "animkit/scene/pose.h"
#include "../test_support.h"

using namespace animkit;

namespace {

const std::string kBvhDir = std::string(ANIMKIT_SHARED_DIR) + "/data/bvh/";

BvhData parse(const std::string& text) { return parse_bvh(text.data(), text.size(), "test.bvh"); }

std::string one_joint(const std::string& channels, const std::string& frame) {
  return "HIERARCHY\nROOT A\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 " + channels +
         "\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n" + frame + "\n";
}

// World matrices of every node at time t of the scene's only clip.
std::vector<Mat4> pose_nodes(const Scene& s, float t) {
  PoseWorkspace ws;
  PosedScene out;
  PoseOptions o;
  o.meshes = false;
  pose_scene(s, s.clips.empty() ? nullptr : &s.clips[0], t, o, ws, out);
  return out.node_world;
}

Eigen::Matrix3d axis_rotation(char axis, double deg) {
  const int a = axis == 'X' ? 0 : axis == 'Y' ? 1 : 2;
  return Eigen::AngleAxisd(deg * std::numbers::pi / 180, Eigen::Vector3d::Unit(a)).toRotationMatrix();
}

std::string expect_error(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

}  // namespace

// Each of the six orders, with a distinct angle per axis: R = R_first · R_second · R_third.
TEST(Bvh, ChannelOrderIsAppliedAsListed) {
  const char* orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  for (const char* ord : orders) {
    std::string channels, frame;
    const double angles[3] = {90, -90, 30};
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 3; ++k) {
      channels += std::string(1, ord[k]) + "rotation ";
      frame += std::to_string(angles[k]) + " ";
      R = R * axis_rotation(ord[k], angles[k]);
    }
    const Scene s = bvh_to_scene(parse(one_joint(channels, frame)), "t");
    const std::vector<Mat4> w = pose_nodes(s, 0);
    ASSERT_EQ(w.size(), 2u);
    EXPECT_TRUE((w[0].block<3, 3>(0, 0).cast<double>().isApprox(R, 1e-6))) << ord;
    const Eigen::Vector3d tip = w[1].block<3, 1>(0, 3).cast<double>();
    EXPECT_NEAR((tip - R * Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-6) << ord;
  }
}

TEST(Bvh, SingleAxisQuarterTurns) {
  // 90° about X takes the end site (0,1,0) to (0,0,1); about Z to (−1,0,0); about Y it stays.
  struct Case {
    const char* ch;
    Eigen::Vector3d tip;
  } cases[] = {
      {"Xrotation Yrotation Zrotation", {0, 0, 1}},
      {"Zrotation Xrotation Yrotation", {0, 0, 1}},
  };
  for (const auto& c : cases) {
    const Scene s = bvh_to_scene(parse(one_joint(c.ch, c.ch[0] == 'X' ? "90 0 0" : "0 90 0")), "t");
    EXPECT_NEAR((pose_nodes(s, 0)[1].block<3, 1>(0, 3).cast<double>() - c.tip).norm(), 0, 1e-6) << c.ch;
  }
  const Scene z = bvh_to_scene(parse(one_joint("Zrotation Xrotation Yrotation", "90 0 0")), "t");
  EXPECT_NEAR((pose_nodes(z, 0)[1].block<3, 1>(0, 3).cast<double>() - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-6);
  const Scene y = bvh_to_scene(parse(one_joint("Yrotation Xrotation Zrotation", "90 0 0")), "t");
  EXPECT_NEAR((pose_nodes(y, 0)[1].block<3, 1>(0, 3).cast<double>() - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-6);
}

TEST(Bvh, PositionChannelsReplaceTheOffset) {
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n JOINT C\n {\n  OFFSET 5 5 5\n"
      "  CHANNELS 6 Zrotation Xposition Yposition Zposition Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  "
      "}\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.5\n1 2 3 0 10 20 30 0 0\n";
  const Scene s = bvh_to_scene(parse(text), "t");
  const auto w = pose_nodes(s, 0);
  EXPECT_NEAR((w[1].block<3, 1>(0, 3) - Vec3(11, 22, 33)).norm(), 0, 1e-5);  // root (1,2,3) + C's (10,20,30)
}

TEST(Bvh, SamplesBetweenFramesBySlerp) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n "
      "}\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n0 80 0\n";
  const Scene s = bvh_to_scene(parse(text), "t");
  const Mat4 w = pose_nodes(s, 0.025f)[0];  // a quarter of the way: 20° about X (slerp), not an Euler lerp artefact
  const Eigen::Matrix3d want = axis_rotation('X', 20);
  EXPECT_TRUE((w.block<3, 3>(0, 0).cast<double>().isApprox(want, 1e-5)));
}

TEST(Bvh, WriterRoundTripIsByteForByte) {
  const BvhData a = load_bvh(kBvhDir + "cmu/01_01.bvh");
  const std::string once = format_bvh(a);
  const std::string twice = format_bvh(parse(once));
  EXPECT_EQ(once, twice);
}

TEST(Bvh, RealFilesKeepHierarchyOffsetsChannelsAndValues) {
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kBvhDir)) {
    if (entry.path().extension() != ".bvh") continue;
    const BvhData a = load_bvh(entry.path().string());
    const BvhData b = parse(format_bvh(a));
    ASSERT_EQ(a.joints.size(), b.joints.size()) << entry.path();
    for (size_t j = 0; j < a.joints.size(); ++j) {
      EXPECT_EQ(a.joints[j].name, b.joints[j].name);
      EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
      EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
      EXPECT_LE((a.joints[j].offset - b.joints[j].offset).cwiseAbs().maxCoeff(), 5.000001e-7);
    }
    ASSERT_EQ(a.frames.size(), b.frames.size());
    double worst = 0;
    for (size_t i = 0; i < a.frames.size(); ++i) worst = std::max(worst, std::abs(a.frames[i] - b.frames[i]));
    EXPECT_LE(worst, 5.000001e-7) << entry.path();  // printed with 6 decimals
    EXPECT_NEAR(a.frame_time, b.frame_time, 5e-7);
  }
}

TEST(Bvh, RealFileCounts) {
  const BvhData cmu = load_bvh(kBvhDir + "cmu/01_01.bvh");
  int joints = 0, ends = 0;
  for (const auto& j : cmu.joints) (j.end_site ? ends : joints)++;
  EXPECT_EQ(joints, 31);
  EXPECT_EQ(ends, 7);
  EXPECT_EQ(cmu.channel_count, 96);
  EXPECT_EQ(cmu.frame_count(), 2752);
  const BvhData mixamo = load_bvh(kBvhDir + "bvh-python/test_freebvh.bvh");
  EXPECT_EQ(mixamo.channel_count, 168);
  EXPECT_EQ(mixamo.frame_count(), 69);
  EXPECT_EQ(mixamo.joints[0].name.find("mixamorig:"), 0u);
  const BvhData bandai = load_bvh(kBvhDir + "bandai-namco/dataset-1_walk_normal_001.bvh");
  EXPECT_EQ(bandai.channel_count, 132);
  const BvhData sinus = load_bvh(kBvhDir + "fairmotion/sinusoidal.bvh");  // leaf JOINT without End Site
  EXPECT_EQ(sinus.joints.size(), 4u);
  EXPECT_EQ(sinus.frame_count(), 120);
}

TEST(Bvh, ExtraFrameLinesAreReadWithAWarning) {
  int warnings = 0;
  BvhData b;
  {
    const ScopedWarningHandler count([&](const std::string&) { ++warnings; });
    b = load_bvh(kBvhDir + "assimp/Boxing_Toes.bvh");  // header says 3069, 3070 lines follow
  }
  EXPECT_EQ(b.frame_count(), 3070);
  EXPECT_EQ(warnings, 1);
}

TEST(Bvh, BadInputNamesTheLine) {
  const std::string good = one_joint("Xrotation Yrotation Zrotation", "1 2 3");
  // Missing closing brace of the root: MOTION arrives while the joint is open.
  std::string no_brace = good;
  no_brace.erase(no_brace.rfind("}\nMOTION"), 2);
  EXPECT_NE(expect_error(no_brace).find("line 10"), std::string::npos);
  EXPECT_NE(expect_error(one_joint("Xrotation Yrotation Zrotation", "1 2")).find("line 14: frame 0 has 2 numbers"),
            std::string::npos);
  EXPECT_NE(expect_error(one_joint("Xrotation Yrotation Zrotation", "1 2 3 4")).find("has 4 numbers"),
            std::string::npos);
  EXPECT_NE(expect_error(one_joint("Xrotation Yrotation Zrotation", "1 abc 3")).find("\"abc\" is not a finite number"),
            std::string::npos);
  EXPECT_NE(expect_error(one_joint("Xrotation Yrotation Wrotation", "1 2 3")).find("line 5: unknown channel"),
            std::string::npos);
  std::string neg = good;
  neg.replace(neg.find("Frames: 1"), 9, "Frames: -3");
  EXPECT_NE(expect_error(neg).find("Frames: -3"), std::string::npos);
  std::string huge = good;  // a count beyond any integer type must be an error, not undefined behaviour
  huge.replace(huge.find("Frames: 1"), 9, "Frames: 1e30");
  EXPECT_NE(expect_error(huge).find("implausibly large"), std::string::npos);
  std::string more = good;
  more.replace(more.find("Frames: 1"), 9, "Frames: 2");
  EXPECT_NE(expect_error(more).find("truncated"), std::string::npos);
  const std::string dup =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n JOINT A\n {\n  OFFSET 0 1 0\n"
      "  CHANNELS 3 Xrotation Yrotation Zrotation\n }\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
  EXPECT_NE(expect_error(dup).find("line 6: duplicate joint name \"A\""), std::string::npos);
  // Cut mid-frame: the last line is short.
  std::string cut = good + "4 5";
  cut.replace(cut.find("Frames: 1"), 9, "Frames: 2");
  EXPECT_NE(expect_error(cut).find("cut mid-frame"), std::string::npos);
  EXPECT_NE(expect_error("").find("empty"), std::string::npos);
  EXPECT_NE(expect_error("HIERARCHY\nROOT A\n{\n OFFSET 0 0\n").find("line"), std::string::npos);
}

TEST(Bvh, TolerantOfTabsCrlfAndBlankLines) {
  std::string text = one_joint("Xrotation Yrotation Zrotation", "1\t2\t3") + "\n\n";
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const BvhData b = parse(crlf);
  EXPECT_EQ(b.frame_count(), 1);
  EXPECT_DOUBLE_EQ(b.frames[1], 2.0);
}

TEST(Bvh, EulerDecompositionRoundTripsAndStaysContinuous) {
  for (const char* ord : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    for (int f = 0; f < 400; ++f) {
      // A rotation sweeping far past ±180° on its first axis.
      const Eigen::Vector3d a(0.05 * f, 0.4 * std::sin(0.03 * f), 0.02 * f);
      const Eigen::Quaterniond q = quaternion_from_euler(a, parse_euler_order(ord));
      const Eigen::Vector3d e = euler_from_quaternion_near(q, parse_euler_order(ord), prev);
      EXPECT_TRUE(
          quaternion_from_euler(e, parse_euler_order(ord)).toRotationMatrix().isApprox(q.toRotationMatrix(), 1e-9))
          << ord;
      if (f > 0) EXPECT_LT((e - prev).cwiseAbs().maxCoeff(), 0.2) << ord << " frame " << f;
      prev = e;
    }
  }
}

TEST(Bvh, SceneToBvhPosesIdentically) {
  const BvhData a = load_bvh(kBvhDir + "bvh-python/test_mocapbank.bvh");
  const Scene s = bvh_to_scene(a, "clip");
  for (const char* order : {"ZXY", "XYZ"}) {
    BvhExportOptions o;
    o.euler_order = order;
    const Scene back = bvh_to_scene(parse(format_bvh(scene_to_bvh(s, &s.clips[0], o))), "clip");
    for (int f : {0, 17, 200, a.frame_count() - 1}) {
      const float t = static_cast<float>(f * a.frame_time);
      const auto w0 = pose_nodes(s, t), w1 = pose_nodes(back, t);
      ASSERT_EQ(w0.size(), w1.size());
      for (size_t j = 0; j < w0.size(); ++j)
        EXPECT_LT((w0[j].block<3, 1>(0, 3) - w1[j].block<3, 1>(0, 3)).norm(), 1e-3)
            << order << " frame " << f << " joint " << j;
    }
  }
}

#include "animkit/io/gltf.h"

// glTF → BVH: the written file poses like the glTF at every frame (joints matched by name).
TEST(Bvh, GltfToBvhPosesIdentically) {
  struct Case {
    const char* file;
    int clip;
  } cases[] = {{"CesiumMan.glb", 0}, {"Fox.glb", 1}, {"RiggedFigure.glb", 0}};
  for (const auto& c : cases) {
    const Scene g = load_gltf(std::string(ANIMKIT_SHARED_DIR) + "/data/gltf/" + c.file);
    const Clip& clip = g.clips[c.clip];
    for (const char* order : {"ZXY", "XYZ"}) {
      BvhExportOptions o;
      o.euler_order = order;
      const BvhData b = scene_to_bvh(g, &clip, o);
      const Scene back = bvh_to_scene(parse(format_bvh(b)), "clip");
      double size = 0, worst = 0;
      for (int f = 0; f < b.frame_count(); f += 3) {
        PoseWorkspace ws;
        PosedScene pg;
        PoseOptions po;
        po.meshes = false;
        pose_scene(g, &clip, static_cast<float>(clip.start_time() + f * b.frame_time), po, ws, pg);
        const auto wb = pose_nodes(back, static_cast<float>(f * b.frame_time));
        for (size_t i = 0; i < back.nodes.size(); ++i) {
          if (b.joints[i].end_site) continue;
          int gi = -1;
          for (size_t k = 0; k < g.nodes.size(); ++k)
            if (g.nodes[k].name == back.nodes[i].name) gi = static_cast<int>(k);
          ASSERT_GE(gi, 0) << back.nodes[i].name;
          const Vec3 pgw = pg.node_world[gi].block<3, 1>(0, 3);
          size = std::max(size, static_cast<double>(pgw.norm()));
          worst = std::max(worst, static_cast<double>((pgw - wb[i].block<3, 1>(0, 3)).norm()));
        }
      }
      EXPECT_LT(worst, 1e-4 * std::max(size, 1.0)) << c.file << " " << order;
    }
  }
}

// Found by the fuzzer: a finite but huge value overflowed the number formatter.
TEST(Bvh, HugeFiniteValuesFormatButAreNotReadBack) {
  // The writer copes with any double (~300 digits before the point, found by the fuzzer); the
  // reader refuses values beyond single precision, the precision motion is kept in.
  BvhData b = parse(one_joint("Xrotation Yrotation Zrotation", "1 2 3"));
  b.frames[0] = 1e300;
  b.frames[1] = -1.7e308;
  const std::string text = format_bvh(b);
  EXPECT_GT(text.size(), 600u);  // two numbers of ~300 digits each
  animkit::test::expect_input_error([&] { parse(text); }, {"line ", "beyond single precision"});
  b.frames[0] = 3e38f;
  b.frames[1] = -3e38f;
  const BvhData back = parse(format_bvh(b));
  EXPECT_NEAR(back.frames[0], 3e38f, 1e32);
  EXPECT_NEAR(back.frames[1], -3e38f, 1e32);
}
