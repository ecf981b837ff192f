// Track::validate: every malformed track is rejected with a message saying where and what.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../test_support.h"
#include "animkit/clips/clip.h"

namespace animkit {
namespace {

using test::expect_input_error;

Track good_track() {
  Track t;
  t.target = 0;
  t.path = TrackPath::Translation;
  t.interpolation = Interpolation::Linear;
  t.width = 3;
  t.times = {0, 0.5f, 1};
  t.values = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  return t;
}

TEST(TrackValidate, GoodTracksPass) {
  EXPECT_NO_THROW(good_track().validate("f.gltf", "animations[0].samplers[0]"));
  Track cubic = good_track();
  cubic.interpolation = Interpolation::CubicSpline;
  cubic.values.assign(27, 0.0f);
  EXPECT_NO_THROW(cubic.validate("f.gltf", "s"));
  Track single = good_track();
  single.times = {3};
  single.values = {1, 2, 3};
  EXPECT_NO_THROW(single.validate("", "s"));
}

TEST(TrackValidate, NonIncreasingTimes) {
  Track t = good_track();
  t.times = {0, 0.5f, 0.5f};
  expect_input_error([&] { t.validate("walk.glb", "animations[1].samplers[2]"); },
                     {"walk.glb", "animations[1].samplers[2]", "not strictly increasing", "key 2"});
  t.times = {0, 1, 0.25f};
  expect_input_error([&] { t.validate("walk.glb", "w"); }, {"not strictly increasing at key 2", "1.0", "0.25"});
}

TEST(TrackValidate, NonFiniteTimes) {
  Track t = good_track();
  t.times[1] = std::numeric_limits<float>::quiet_NaN();
  expect_input_error([&] { t.validate("a.gltf", "animations[0].samplers[0]"); },
                     {"a.gltf: animations[0].samplers[0]: ", "key time 1 is not finite"});
  t.times[1] = std::numeric_limits<float>::infinity();
  expect_input_error([&] { t.validate("a.gltf", "x"); }, {"key time 1 is not finite"});
  t = good_track();
  t.times[0] = -std::numeric_limits<float>::infinity();
  expect_input_error([&] { t.validate("a.gltf", "x"); }, {"key time 0 is not finite"});
}

TEST(TrackValidate, WrongValueCount) {
  Track t = good_track();
  t.values.pop_back();
  expect_input_error([&] { t.validate("b.glb", "animations[0].samplers[3]"); },
                     {"b.glb", "animations[0].samplers[3]", "expected 9 output values for 3 keys, got 8"});
  t = good_track();
  t.interpolation = Interpolation::CubicSpline;  // needs in-tangent, value, out-tangent per key
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"expected 27 output values for 3 keys, got 9"});
  t = good_track();
  t.path = TrackPath::Rotation;
  t.width = 4;
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"expected 12 output values for 3 keys, got 9"});
  t = good_track();
  t.width = 0;
  t.values.clear();
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"translation track has 0 components, not 3"});
  t = good_track();
  t.path = TrackPath::Weights;
  t.width = 0;
  t.values.clear();
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"output values"});
  // A rotation needs four numbers a key, a translation or scale three (the samplers rely on it).
  t = good_track();
  t.path = TrackPath::Rotation;
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"rotation track has 3 components, not 4"});
  t = good_track();
  t.path = TrackPath::Scale;
  t.width = 5;
  t.values.assign(15, 1.0f);
  expect_input_error([&] { t.validate("b.glb", "s"); }, {"scale track has 5 components, not 3"});
}

TEST(TrackValidate, NoKeysAndTooFewCubicKeys) {
  Track t = good_track();
  t.times.clear();
  t.values.clear();
  expect_input_error([&] { t.validate("c.gltf", "s"); }, {"c.gltf: s: ", "no keys"});
  t = good_track();
  t.interpolation = Interpolation::CubicSpline;
  t.times = {0};
  t.values.assign(9, 0.0f);
  expect_input_error([&] { t.validate("c.gltf", "s"); }, {"CUBICSPLINE needs at least 2 keys"});
}

TEST(TrackValidate, NonFiniteValues) {
  Track t = good_track();
  t.values[4] = std::numeric_limits<float>::quiet_NaN();
  expect_input_error([&] { t.validate("d.gltf", "s"); }, {"d.gltf", "output value 4 is not finite"});
}

TEST(TrackValidate, InMemoryTrackHasNoFilePrefix) {
  Track t = good_track();
  t.times = {1, 0, 2};
  const std::string msg = expect_input_error([&] { t.validate("", "track 3"); }, {"track 3: "});
  EXPECT_EQ(msg.rfind("track 3: ", 0), 0u) << msg;
}

TEST(Names, InterpolationAndPathStrings) {
  EXPECT_STREQ(to_string(Interpolation::Step), "STEP");
  EXPECT_STREQ(to_string(Interpolation::Linear), "LINEAR");
  EXPECT_STREQ(to_string(Interpolation::CubicSpline), "CUBICSPLINE");
  EXPECT_STREQ(to_string(TrackPath::Translation), "translation");
  EXPECT_STREQ(to_string(TrackPath::Rotation), "rotation");
  EXPECT_STREQ(to_string(TrackPath::Scale), "scale");
  EXPECT_STREQ(to_string(TrackPath::Weights), "weights");
}

}  // namespace
}  // namespace animkit
