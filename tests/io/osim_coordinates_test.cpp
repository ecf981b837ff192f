// OpenSim models in their own coordinates: the transform-axis functions, the coordinate model
// read from real models, OpenSim motions (.mot) posing them — checked against OpenSim's own
// solved marker positions — and bad models and motions named.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>

#include "../test_support.h"
#include "animkit/clips/clip.h"
#include "animkit/core/error.h"
#include "animkit/io/load.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"
#include "animkit/io/trc.h"
#include "animkit/scene/pose.h"
#include "animkit/skeleton/coordinate_model.h"

using namespace animkit;

namespace {

std::string opensim(const std::string& rel) { return test::shared_path("data/markers/opensim/" + rel); }

// World transforms of every joint at q, in double.
std::vector<Eigen::Isometry3d> world_at(const CoordinateModel& cm, const Skeleton& sk, const Eigen::VectorXd& q) {
  std::vector<Eigen::Isometry3d> local, world(sk.size());
  cm.local_transforms(q, local);
  for (int j = 0; j < sk.size(); ++j) world[j] = sk.parents[j] < 0 ? local[j] : world[sk.parents[j]] * local[j];
  return world;
}

// The scene's node (= joint) world matrices at time t of its first clip.
std::vector<Mat4> posed_world(const Scene& s, float t, PoseWorkspace& ws) {
  PoseOptions po;
  po.meshes = false;
  PosedScene posed;
  pose_scene(s, &s.clips[0], t, po, ws, posed);
  return posed.node_world;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Forsythe, Malcolm & Moler's end conditions make the spline exact on cubics: through knots of
// any cubic it is that cubic, between the knots too. Outside, OpenSim extends it linearly.
TEST(CoordinateFunction, SimmSplineReproducesACubicAndExtendsLinearly) {
  auto p = [](double x) { return 0.5 * x * x * x - 2 * x * x + x - 3; };
  auto dp = [](double x) { return 1.5 * x * x - 4 * x + 1; };
  const std::vector<double> xs{-2, -1.3, -0.2, 0.4, 1.9, 2.5, 4};
  std::vector<double> ys;
  for (double x : xs) ys.push_back(p(x));
  const CoordinateFunction f = CoordinateFunction::simm_spline(xs, ys);
  for (double x = -2; x <= 4; x += 0.037) {
    EXPECT_NEAR(f.value(x), p(x), 1e-10) << x;
    EXPECT_NEAR(f.derivative(x), dp(x), 1e-9) << x;
  }
  EXPECT_NEAR(f.value(-3), p(-2) - dp(-2), 1e-9);
  EXPECT_NEAR(f.value(5.5), p(4) + 1.5 * dp(4), 1e-9);
  EXPECT_NEAR(f.derivative(7), dp(4), 1e-9);
  // Two knots: a line; three: through them.
  const CoordinateFunction line = CoordinateFunction::simm_spline({0, 2}, {1, 5});
  EXPECT_DOUBLE_EQ(line.value(0.5), 2);
  EXPECT_DOUBLE_EQ(line.value(-1), -1);
  const CoordinateFunction three = CoordinateFunction::simm_spline({0, 1, 3}, {0, 1, 0});
  EXPECT_NEAR(three.value(1), 1, 1e-12);
  EXPECT_NEAR(three.value(3), 0, 1e-12);
}

TEST(CoordinateFunction, NaturalSplinePiecewiseLinearPolynomialAndScale) {
  const std::vector<double> xs{0, 1, 2.5, 3, 5}, ys{1, -1, 0.5, 2, 0};
  const CoordinateFunction n = CoordinateFunction::natural_spline(xs, ys);
  for (size_t k = 0; k < xs.size(); ++k) EXPECT_NEAR(n.value(xs[k]), ys[k], 1e-12);
  // Natural: no curvature at the ends (the derivative's slope there, by differences).
  const double h = 1e-5;
  EXPECT_NEAR((n.derivative(xs.front() + h) - n.derivative(xs.front())) / h, 0, 1e-3);
  EXPECT_NEAR((n.derivative(xs.back()) - n.derivative(xs.back() - h)) / h, 0, 1e-3);
  // C¹ at the inner knots, derivative agrees with differences.
  for (double x : {1.0, 2.5, 3.0}) EXPECT_NEAR(n.derivative(x - 1e-9), n.derivative(x + 1e-9), 1e-6);
  for (double x = 0.05; x < 5; x += 0.3) EXPECT_NEAR(n.derivative(x), (n.value(x + h) - n.value(x - h)) / (2 * h), 1e-6);

  const CoordinateFunction pl = CoordinateFunction::piecewise_linear(xs, ys);
  EXPECT_DOUBLE_EQ(pl.value(1.75), 0.5 * (-1 + 0.5));
  EXPECT_DOUBLE_EQ(pl.value(6), -1);  // the last segment's slope: (0 − 2) / 2
  CoordinateFunction poly = CoordinateFunction::polynomial({2, -1, 3});  // 2x² − x + 3
  poly.scale = -0.5;
  EXPECT_DOUBLE_EQ(poly.value(2), -0.5 * 9);
  EXPECT_DOUBLE_EQ(poly.derivative(2), -0.5 * 7);
}

// The coordinate model of each real model: the coordinates OpenSim lists, with their ranges
// and flags, and at the defaults exactly the rest pose osim_to_scene builds.
TEST(OsimCoordinates, RealModelsInTheirOwnCoordinates) {
  struct Case {
    const char* file;
    int coordinates, locked;
  };
  for (const Case& c : {Case{"arm26/arm26.osim", 2, 0}, Case{"gait2354_walk/subject01_simbody.osim", 23, 0},
                        Case{"hamner_running/subject02_registered.osim", 37, 8}}) {
    const std::string path = opensim(c.file);
    const OsimModel m = load_osim(path);
    const Scene s = osim_to_scene(m, path);
    const CoordinateModel cm = osim_coordinate_model(m, s.skeleton, path);
    EXPECT_EQ(static_cast<int>(cm.coordinates.size()), c.coordinates) << c.file;
    int locked = 0;
    for (const Coordinate& k : cm.coordinates) locked += k.locked;
    EXPECT_EQ(locked, c.locked) << c.file;
    const std::vector<Eigen::Isometry3d> world = world_at(cm, s.skeleton, cm.defaults());
    const std::vector<Mat4> rest = rest_model_matrices(s.skeleton);
    for (int j = 0; j < s.skeleton.size(); ++j)
      EXPECT_LT((world[j].matrix().cast<float>() - rest[j]).norm(), 1e-5)
          << c.file << " " << s.skeleton.names[j];
  }
  const std::string path = opensim("gait2354_walk/subject01_simbody.osim");
  const OsimModel m = load_osim(path);
  const CoordinateModel cm = osim_coordinate_model(m, osim_to_scene(m, path).skeleton, path);
  const Coordinate& knee = cm.coordinates[cm.find("knee_angle_r")];
  EXPECT_TRUE(knee.rotational);
  EXPECT_NEAR(knee.min, -2.0944, 1e-4);
  EXPECT_NEAR(knee.max, 0.1745, 1e-4);
  EXPECT_FALSE(cm.coordinates[cm.find("pelvis_tx")].rotational);
}

// OpenSim's IK solution of the Hamner running take (subject02_running_ik.mot) poses the model;
// its markers then sit where OpenSim's own solve put them (ik_model_marker_locations.sto,
// written by OpenSim from the same coordinates): 599 frames, 37 markers. The knee's and the
// shoulders' spline-driven translations, the oblique ankle and subtalar axes and the locked
// coordinates all enter.
TEST(OsimCoordinates, HamnerMotionPutsTheMarkersWhereOpenSimDid) {
  const std::string model_path = opensim("hamner_running/subject02_registered.osim");
  const OsimModel m = load_osim(model_path);
  LoadOptions lo;
  lo.motion = opensim("hamner_running/subject02_running_ik.mot");
  const Scene s = load_scene(model_path, lo);
  ASSERT_EQ(s.clips.size(), 1u);
  const CoordinateModel cm = osim_coordinate_model(m, s.skeleton, model_path);
  const StorageTable mot = load_storage(lo.motion);
  const StorageTable where = load_storage(opensim("hamner_running/ik_model_marker_locations.sto"));
  ASSERT_EQ(mot.times.size(), where.times.size());
  const std::vector<OsimMarkerPlacement> placed = osim_marker_placements(m, s.skeleton, model_path);
  std::vector<int> column(placed.size(), -1);
  for (size_t k = 0; k < placed.size(); ++k)
    for (size_t l = 0; l < where.labels.size(); ++l)
      if (where.labels[l] == placed[k].name + "_tx") column[k] = static_cast<int>(l);
  int compared = 0;
  double worst_double = 0, worst_clip = 0;
  PoseWorkspace ws;
  for (size_t r = 0; r < mot.times.size(); ++r) {
    ASSERT_NEAR(mot.times[r], where.times[r], 1e-9);
    Eigen::VectorXd q = cm.defaults();
    for (size_t l = 0; l < mot.labels.size(); ++l) {
      const int c = cm.find(mot.labels[l]);
      q[c] = mot.values(r, l) * (cm.coordinates[c].rotational ? M_PI / 180 : 1.0);
    }
    const std::vector<Eigen::Isometry3d> world = world_at(cm, s.skeleton, q);
    // The clip the loader made, sampled at the row's time, in float.
    const std::vector<Mat4> posed = posed_world(s, static_cast<float>(mot.times[r]), ws);
    for (size_t k = 0; k < placed.size(); ++k) {
      if (column[k] < 0) continue;
      const Eigen::Vector3d theirs = where.values.row(r).segment<3>(column[k]).transpose();
      const Eigen::Vector3d ours = world[placed[k].joint] * placed[k].offset;
      const Eigen::Matrix4d W = posed[placed[k].joint].cast<double>();
      const Eigen::Vector3d from_clip = (W * placed[k].offset.homogeneous()).head<3>();
      worst_double = std::max(worst_double, (ours - theirs).norm());
      worst_clip = std::max(worst_clip, (from_clip - theirs).norm());
      ++compared;
    }
  }
  EXPECT_GT(compared, 599 * 30);
  // Measured 2026-12-18: 0.75 µm and 0.95 µm worst over every frame and marker.
  EXPECT_LT(worst_double, 5e-6);  // the .mot's 8 decimals of a degree
  EXPECT_LT(worst_clip, 1e-5);    // the clip's float keys
}

// The gait2354 walk's OpenSim solution on its model lands the markers OpenSim's IK weighs
// (subject01_Setup_IK.xml) near the captured ones at every frame.
TEST(OsimCoordinates, Gait2354MotionFollowsTheCapturedMarkers) {
  const std::string model_path = opensim("gait2354_walk/subject01_simbody.osim");
  LoadOptions lo;
  lo.motion = opensim("gait2354_walk/subject01_walk1_ik.mot");
  const Scene s = load_scene(model_path, lo);
  const OsimModel m = load_osim(model_path);
  const std::vector<OsimMarkerPlacement> placed = osim_marker_placements(m, s.skeleton, model_path);
  const MarkerTrajectories trc = load_trc(opensim("gait2354_walk/subject01_walk1.trc"));
  const auto weights = load_osim_marker_weights(opensim("gait2354_walk/subject01_Setup_IK.xml"));
  PoseWorkspace ws;
  double worst_rms = 0, mean_rms = 0;
  const StorageTable mot = load_storage(lo.motion);
  for (double t : mot.times) {
    const int f = static_cast<int>(std::lround(t * trc.rate));  // the TRC's frame 1 is at 0 s
    ASSERT_GE(f, 0);
    ASSERT_LT(f, trc.frame_count());
    const std::vector<Mat4> posed = posed_world(s, static_cast<float>(t), ws);
    double sq = 0;
    int n = 0;
    for (const OsimMarkerPlacement& p : placed) {
      const int c = trc.find(p.name);
      bool weighed = false;
      for (const auto& [name, w] : weights) weighed |= name == p.name && w > 0;
      if (!weighed || c < 0 || !trc.valid(f, c)) continue;
      const Eigen::Matrix4d W = posed[p.joint].cast<double>();
      sq += ((W * p.offset.homogeneous()).head<3>() - trc.at(f, c)).squaredNorm();
      ++n;
    }
    ASSERT_GT(n, 20);
    worst_rms = std::max(worst_rms, std::sqrt(sq / n));
    mean_rms += std::sqrt(sq / n) / mot.times.size();
  }
  // Measured 2026-12-18: 21.9 mm mean, 25.7 mm worst frame.
  EXPECT_LT(mean_rms, 0.025);
  EXPECT_LT(worst_rms, 0.03);
}

TEST(Storage, WriteReadRoundTripAndBadTablesNamed) {
  StorageTable t;
  t.name = "Coordinates";
  t.in_degrees = true;
  t.labels = {"a", "b_tx"};
  t.times = {0, 0.01, 0.02};
  t.values.resize(3, 2);
  t.values << 1.0 / 3, -2e-17, 45.25, 1e300, -0.0, 7;
  const std::string text = storage_text(t);
  const StorageTable back = parse_storage(text.data(), text.size(), "t.mot");
  EXPECT_EQ(back.name, t.name);
  EXPECT_TRUE(back.in_degrees);
  EXPECT_EQ(back.labels, t.labels);
  EXPECT_EQ(back.times, t.times);
  EXPECT_EQ(back.values, t.values);

  auto bad = [](const std::string& s) {
    return error_of([&] { parse_storage(s.data(), s.size(), "b.mot"); });
  };
  EXPECT_NE(bad("Coordinates\nversion=1\n").find("no \"endheader\""), std::string::npos);
  EXPECT_NE(bad("x\nendheader\nframe\ta\n0\t1\n").find("line 3: the first column must be \"time\""), std::string::npos);
  EXPECT_NE(bad("x\nendheader\ntime\ta\n0\t1\n1\t2\t3\n").find("line 5: 3 numbers where the labels name 2"),
            std::string::npos);
  EXPECT_NE(bad("x\nendheader\ntime\ta\n0\tnan\n").find("column 2 (a): \"nan\" is not a finite number"),
            std::string::npos);
  EXPECT_NE(bad("x\nendheader\ntime\ta\n0\t1\n0\t2\n").find("does not come after"), std::string::npos);
  EXPECT_NE(bad("x\ninDegrees=maybe\nendheader\ntime\n0\n").find("inDegrees must be yes or no"), std::string::npos);
  EXPECT_NE(bad("x\nendheader\ntime\ta\n").find("no rows"), std::string::npos);
}

// A motion whose columns are not the model's coordinates: every stray and every missing one
// named, in the motion's file.
TEST(OsimCoordinates, MotionColumnsMustBeTheModelsCoordinates) {
  const std::string model_path = opensim("arm26/arm26.osim");
  const OsimModel m = load_osim(model_path);
  const Scene s = osim_to_scene(m, model_path);
  StorageTable t;
  t.in_degrees = true;
  t.labels = {"r_shoulder_elev", "elbow", "knee"};
  t.times = {0, 1};
  t.values = Eigen::MatrixXd::Zero(2, 3);
  const std::string e = error_of([&] { osim_motion_clip(m, s.skeleton, t, "x.mot", model_path); });
  EXPECT_NE(e.find("x.mot"), std::string::npos) << e;
  EXPECT_NE(e.find("not in the model: elbow, knee"), std::string::npos) << e;
  EXPECT_NE(e.find("no column for: r_elbow_flex"), std::string::npos) << e;
  // The loader refuses a motion for a model of another format.
  LoadOptions lo;
  lo.motion = opensim("arm26/arm26_InverseKinematics.mot");
  EXPECT_NE(error_of([&] { load_scene(test::shared_path("data/bvh/cmu/01_01.bvh"), lo); }).find("drives an OpenSim model"),
            std::string::npos);
  // arm26's own solution loads, at its 121 rows.
  const Scene arm = load_scene(model_path, lo);
  ASSERT_EQ(arm.clips.size(), 1u);
  EXPECT_EQ(arm.clips[0].tracks[0].key_count(), 121);
}

// Bad coordinate definitions: named by the file's line.
TEST(OsimCoordinates, BadCoordinatesAreNamedByLine) {
  const std::string head = R"(<OpenSimDocument Version="40000"><Model name="m">
 <BodySet><objects><Body name="a"/><Body name="b"/></objects></BodySet>
 <JointSet><objects>
  <PinJoint name="ga"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/a</socket_child_frame>
   <coordinates><Coordinate name="p"><range>)";
  auto model = [&](const std::string& range, const std::string& b_joint, const std::string& constraints) {
    return head + range + R"(</range></Coordinate></coordinates></PinJoint>
)" + b_joint + R"(
 </objects></JointSet>
 <ConstraintSet><objects>)" +
           constraints + R"(</objects></ConstraintSet>
</Model></OpenSimDocument>
)";
  };
  const std::string pin_b = R"(<PinJoint name="ab"><socket_parent_frame>/bodyset/a</socket_parent_frame>
   <socket_child_frame>/bodyset/b</socket_child_frame><coordinates><Coordinate name="q"/></coordinates></PinJoint>)";
  auto coupler = [](const std::string& dep, const std::string& ind) {
    return "<CoordinateCouplerConstraint name=\"c_" + dep + "\"><independent_coordinate_names>" + ind +
           "</independent_coordinate_names><dependent_coordinate_name>" + dep +
           "</dependent_coordinate_name><coupled_coordinates_function><LinearFunction><coefficients>2 "
           "0</coefficients></LinearFunction></coupled_coordinates_function></CoordinateCouplerConstraint>\n";
  };
  auto error = [](const std::string& text) {
    return error_of([&] {
      const OsimModel m = parse_osim(text.data(), text.size(), "m.osim");
      osim_coordinate_model(m, osim_to_scene(m, "m.osim").skeleton, "m.osim");
    });
  };
  // A good one: q follows p twice over.
  {
    const std::string text = model("-1 1", pin_b, coupler("q", "p"));
    const OsimModel m = parse_osim(text.data(), text.size(), "m.osim");
    const CoordinateModel cm = osim_coordinate_model(m, osim_to_scene(m, "m.osim").skeleton, "m.osim");
    ASSERT_EQ(cm.coordinates.size(), 2u);
    Eigen::VectorXd q(2);
    q << 0.3, 0;
    cm.complete(q);
    EXPECT_DOUBLE_EQ(q[1], 0.6);
    EXPECT_FALSE(cm.coordinates[1].free());
  }
  EXPECT_NE(error(model("1 -1", pin_b, "")).find("line 5"), std::string::npos);
  EXPECT_NE(error(model("1 -1", pin_b, "")).find("the range's min is above its max"), std::string::npos);
  EXPECT_NE(error(model("-1 1", pin_b, coupler("q", "p") + coupler("p", "q"))).find("form a cycle"), std::string::npos);
  EXPECT_NE(error(model("-1 1", pin_b, coupler("q", "zz"))).find("\"zz\", which the model lacks"), std::string::npos);
  EXPECT_NE(error(model("-1 1", R"(<EllipsoidJoint name="ab"><socket_parent_frame>/bodyset/a</socket_parent_frame>
   <socket_child_frame>/bodyset/b</socket_child_frame></EllipsoidJoint>)",
                        ""))
                .find("joint type EllipsoidJoint is not supported"),
            std::string::npos);
  const std::string custom = R"(<CustomJoint name="ab"><socket_parent_frame>/bodyset/a</socket_parent_frame>
   <socket_child_frame>/bodyset/b</socket_child_frame><coordinates><Coordinate name="q"/></coordinates>
   <SpatialTransform><TransformAxis name="rotation1"><coordinates>w</coordinates><axis>1 0 0</axis>
   </TransformAxis></SpatialTransform></CustomJoint>)";
  EXPECT_NE(error(model("-1 1", custom, "")).find("coordinate \"w\" is not one of the joint's"), std::string::npos);
  std::string gcv = custom;
  gcv.replace(gcv.find("<coordinates>w"), 14, "<coordinates>q");
  gcv.replace(gcv.find("</TransformAxis>"), 16, "<GCVSpline><x>0 1</x></GCVSpline></TransformAxis>");
  EXPECT_NE(error(model("-1 1", gcv, "")).find("function type GCVSpline is not supported"), std::string::npos);
}
