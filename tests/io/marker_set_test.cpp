// Marker-set JSON: offsets, placement guesses and weights parsed against a skeleton, errors
// naming the JSON path, and the written form read back.
#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/io/marker_set.h"

namespace animkit {
namespace {

Skeleton two_joints() {
  Skeleton sk;
  const int hips = sk.add_joint("Hips", -1);
  sk.add_joint("Spine", hips, Transform{Vec3(0, 1, 0), Quat::Identity(), Vec3::Ones()});
  return sk;
}

TEST(MarkerSet, ParsesOffsetsGuessesAndWeights) {
  const Skeleton sk = two_joints();
  const MarkerSet s = parse_marker_set(R"({"markers": [
      {"name": "A", "joint": "Hips", "offset": [0.1, 0.2, 0.3]},
      {"name": "B", "joint": "Spine", "guess": [1, 2, 3], "weight": 0.5},
      {"name": "C", "joint": "Spine"}]})",
                                       sk, "set.json");
  ASSERT_EQ(s.markers.size(), 3u);
  EXPECT_EQ(s.markers[0].joint, 0);
  EXPECT_TRUE(s.markers[0].offset->isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_FALSE(s.markers[0].guess);
  EXPECT_EQ(s.markers[1].joint, 1);
  EXPECT_FALSE(s.markers[1].offset);
  EXPECT_EQ(*s.markers[1].guess, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(s.markers[1].weight, 0.5);
  EXPECT_FALSE(s.markers[2].offset || s.markers[2].guess);
  EXPECT_DOUBLE_EQ(s.markers[2].weight, 1.0);
  EXPECT_EQ(s.find("C"), 2);
  // Written and read back: the same set (guesses kept for markers still to calibrate).
  const MarkerSet r = parse_marker_set(format_marker_set(s), sk, "round-trip");
  ASSERT_EQ(r.markers.size(), 3u);
  EXPECT_TRUE(r.markers[0].offset->isApprox(*s.markers[0].offset));
  EXPECT_EQ(*r.markers[1].guess, *s.markers[1].guess);
  EXPECT_DOUBLE_EQ(r.markers[1].weight, 0.5);
}

TEST(MarkerSet, MistakesAreNamedByJsonPath) {
  const Skeleton sk = two_joints();
  auto parse = [&](const std::string& markers) { parse_marker_set(R"({"markers": )" + markers + "}", sk, "set.json"); };
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Knee"}])"); },
                           {"set.json", "markers[0].joint", "no joint \"Knee\""});
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Hips"}, {"name": "A", "joint": "Hips"}])"); },
                           {"markers[1].name", "duplicate"});
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Hips", "guess": [1, 2]}])"); },
                           {"markers[0].guess", "three numbers"});
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Hips", "offset": [1, "x", 2]}])"); },
                           {"markers[0].offset", "three numbers"});
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Hips", "weight": -1}])"); },
                           {"markers[0].weight", "from 1e-9 to 1e9"});
  // A weight so small (or so large) beside the others that theirs vanish.
  test::expect_input_error([&] { parse(R"([{"name": "A", "joint": "Hips", "weight": 1e-320}])"); },
                           {"markers[0].weight", "0 (left out)"});
  test::expect_input_error([&] { parse(R"([{"joint": "Hips"}])"); }, {"markers[0]", "\"name\""});
  test::expect_input_error([&] { parse("[]"); }, {"markers", "empty"});
}

}  // namespace
}  // namespace animkit
