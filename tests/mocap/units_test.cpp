// The markers' frame from the data when nobody gives it: CMU 01_01 (Z-up C3D, a skeleton in
// 1/0.45 inch) and OpenSim's walk (Y-up TRC, metres).
#include "animkit/mocap/units.h"

#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/core/error.h"
#include "animkit/io/c3d.h"
#include "animkit/io/load.h"
#include "animkit/io/marker_set.h"
#include "animkit/mocap/solve_take.h"

namespace animkit::mocap {
namespace {

constexpr double kCmuUnit = 0.0254 / 0.45;

std::string joined(const test::WarningCapture& w) {
  std::string all;
  for (const std::string& m : w.messages()) all += m + "\n";
  return all;
}

MarkerTrajectories cmu_markers() { return load_c3d(test::shared_path("data/markers/cmu_01_01/01_01.c3d")).markers; }

TEST(Units, UpAxisFromTheFileElseFromTheMarkers) {
  MarkerTrajectories m = cmu_markers();
  ASSERT_EQ(m.up_axis, 'z');  // the C3D says
  m.up_axis = 0;
  EXPECT_EQ(estimate_up_axis(m), 'z');
  const MarkerTrajectories walk =
      load_markers(test::shared_path("data/markers/opensim/gait2354_walk/subject01_walk1.trc"));
  EXPECT_EQ(walk.up_axis, 0);  // a TRC does not say
  EXPECT_EQ(estimate_up_axis(walk), 'y');
}

TEST(Units, SkeletonUnitFromTheMarkersHeight) {
  const SkeletonSource asf = load_skeleton_source(test::shared_path("data/markers/cmu_01_01/01.asf"));
  EXPECT_NEAR(asf.metres_per_unit, kCmuUnit, 1e-12);  // declared by :units
  const double estimate = estimate_metres_per_unit(asf.scene.skeleton, cmu_markers(), 'z');
  EXPECT_NEAR(estimate / kCmuUnit, 1.0, 0.15);
  // The same skeleton in metres (its bones 0.0564 times as long) snaps to the metre.
  Skeleton metres = asf.scene.skeleton;
  for (Transform& t : metres.rest) t.translation *= static_cast<float>(kCmuUnit);
  EXPECT_EQ(estimate_metres_per_unit(metres, cmu_markers(), 'z'), 1.0);
  // OpenSim's models declare metres (the estimate would not do: gait2354 has no head).
  EXPECT_EQ(load_skeleton_source(test::shared_path("data/markers/opensim/gait2354_walk/subject01_simbody.osim"))
                .metres_per_unit,
            1.0);
}

// A unit nobody gives is estimated, said, and refined by the calibration of a names-only set;
// one that the markers contradict is warned about; a fit no skeleton makes is an error.
TEST(Units, SolveEstimatesWarnsAndRefuses) {
  const SkeletonSource asf = load_skeleton_source(test::shared_path("data/markers/cmu_01_01/01.asf"));
  SolveTakeInput in;
  in.scene = asf.scene;
  in.set = load_marker_set(test::source_path("data/markersets/cmu41_asf_names.json"), in.scene.skeleton);
  in.markers = cmu_markers();
  in.markers.positions.conservativeResize(1200, Eigen::NoChange);  // 10 s
  in.markers.valid.conservativeResize(1200, Eigen::NoChange);
  in.markers_file = "01_01.c3d";
  in.joints = skeleton_joint_freedoms(asf);
  SolveTakeOptions o;
  o.threads = 1;
  test::WarningCapture warnings;
  const SolveTakeResult r = solve_take(in, o);  // declared_metres_per_unit 0: as if a BVH
  EXPECT_EQ(r.report.units_from, "estimated");
  EXPECT_EQ(r.report.marker_up, "z");
  EXPECT_EQ(r.report.up_from, "the marker file");
  EXPECT_NEAR(r.report.metres_per_unit / kCmuUnit, 1.0, 0.10);
  EXPECT_NE(joined(warnings).find("the skeleton's unit is not given"), std::string::npos) << joined(warnings);
  EXPECT_NE(joined(warnings).find("refines the skeleton's unit"), std::string::npos) << joined(warnings);
  EXPECT_LT(r.report.mean_rms_error_m, 0.02);

  // Given as millimetres: the skeleton 26 mm tall, warned; the fit is no skeleton's, refused.
  test::WarningCapture mm_warnings;
  o.metres_per_unit = 0.001;
  o.marker_up = 'y';  // and on its back
  test::expect_input_error([&] { solve_take(in, o); },
                           {"01_01.c3d", "do not fit the skeleton", "0.001 m (given)", "up axis y (given)"});
  EXPECT_NE(joined(mm_warnings).find("disagrees with the markers' height"), std::string::npos);
}

}  // namespace
}  // namespace animkit::mocap
