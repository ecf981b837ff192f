// Spring-bone properties that hold without a reference: rest stays rest, a chain carried by its
// center keeps its shape, bone lengths stay, a reset stops a teleport from whipping the chain,
// a step of no time moves nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "animkit/io/load.h"
#include "animkit/procedural/simulate.h"
#include "animkit/scene/procedural_character.h"
#include "animkit/skeleton/skeleton.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using procedural::SpringBoneModel;
using procedural::SpringBoneState;

// root → hips → a chain of `links` nodes hanging along −Y, 0.1 apart; the chain is a spring
// (its last node the tail) with the given joint parameters; `center` the hips or none.
Scene hanging_chain(int links, const SpringJoint& params, bool center) {
  Scene s;
  s.source = "chain";
  auto add = [&](const std::string& name, int parent, const Vec3& t) {
    Node n;
    n.name = name;
    n.parent = parent;
    n.local.translation = t;
    s.nodes.push_back(n);
    return static_cast<int>(s.nodes.size()) - 1;
  };
  const int root = add("root", -1, Vec3::Zero());
  const int hips = add("hips", root, Vec3(0, 1, 0));
  Spring spring;
  int parent = hips;
  for (int k = 0; k < links; ++k) {
    parent = add("link" + std::to_string(k), parent, k == 0 ? Vec3(0, 0, 0) : Vec3(0, -0.1f, 0));
    SpringJoint j = params;
    j.node = parent;
    spring.joints.push_back(j);
  }
  if (center) spring.center = hips;
  s.springs.springs.push_back(spring);
  s.build_skeleton();
  return s;
}

// A clip moving the root along a path (translation only), keys at 30 Hz for 2 s.
Clip root_path(const Scene& s, const std::function<Vec3(float)>& path) {
  Track tr;
  tr.target = s.joint_of_node[0];
  tr.path = TrackPath::Translation;
  tr.width = 3;
  for (int k = 0; k <= 60; ++k) {
    const float t = k / 30.0f;
    const Vec3 p = path(t);
    tr.times.push_back(t);
    tr.values.insert(tr.values.end(), {p.x(), p.y(), p.z()});
  }
  Clip c;
  c.name = "path";
  c.tracks.push_back(tr);
  return c;
}

// The largest angle (radians) between a spring bone's baked rotation and its rest rotation.
double largest_turn(const Scene& s, const SpringBoneModel& m, const Clip& baked) {
  double worst = 0;
  for (const Track& tr : baked.tracks) {
    if (tr.path != TrackPath::Rotation) continue;
    const Quat rest = s.skeleton.rest[tr.target].rotation;
    for (int k = 0; k < tr.key_count(); ++k) {
      const Quat q(tr.values[4 * k + 3], tr.values[4 * k], tr.values[4 * k + 1], tr.values[4 * k + 2]);
      worst = std::max<double>(worst, q.angularDistance(rest));
    }
  }
  (void)m;
  return worst;
}

TEST(SpringBoneProperties, AChainAtRestStaysAtRest) {
  SpringJoint p;
  p.stiffness = 1;
  p.gravity_power = 2;  // along the bones: it pulls them straight, as they are
  const Scene s = hanging_chain(5, p, false);
  const SpringBoneModel m(s);
  ASSERT_EQ(m.bones.size(), 4u);
  procedural::SimulateOptions o;
  o.duration = 2;
  const Clip baked = procedural::bake_springs(s, m, nullptr, o);
  EXPECT_EQ(baked.tracks.size(), 4u);
  EXPECT_EQ(baked.tracks[0].key_count(), 121);
  EXPECT_LT(largest_turn(s, m, baked), 1e-6);
}

TEST(SpringBoneProperties, CarriedByItsCenterTheChainKeepsItsShape) {
  // No stiffness, no gravity: only inertia moves the chain. Carried by pure translation of the
  // root, in its center's space (the hips) it does not move at all; in world space it lags.
  SpringJoint p;
  p.stiffness = 0;
  p.drag_force = 0.1f;
  const auto path = [](float t) { return Vec3(std::sin(3 * t), 0.5f * t * t, std::cos(2 * t) - 1); };
  for (const bool center : {true, false}) {
    const Scene s = hanging_chain(4, p, center);
    const SpringBoneModel m(s);
    const Clip clip = root_path(s, path);
    procedural::SimulateOptions o;
    const Clip baked = procedural::bake_springs(s, m, &clip, o);
    if (center)
      EXPECT_LT(largest_turn(s, m, baked), 1e-5);
    else
      EXPECT_GT(largest_turn(s, m, baked), 0.1);
  }
}

TEST(SpringBoneProperties, BonesKeepTheirLengthsUnderViolentMotion) {
  SpringJoint p;
  p.stiffness = 0.3f;
  p.gravity_power = 5;
  p.gravity_dir = Vec3(1, 0.2f, 0);
  const Scene s = hanging_chain(6, p, false);
  const SpringBoneModel m(s);
  const Clip clip = root_path(s, [](float t) { return Vec3(std::sin(20 * t), std::cos(17 * t), t); });
  const Clip baked = procedural::bake_springs(s, m, &clip, {});
  // Posed by FK, every bone is as long as at rest: the simulation only turns bones.
  std::vector<Transform> locals(s.skeleton.rest);
  std::vector<std::vector<float>> w(s.skeleton.size());
  std::vector<Mat4> lm(locals.size()), world(locals.size());
  SamplingCursor cursor;
  double worst = 0, turned = 0;
  for (float t = 0; t <= 2; t += 1 / 60.0f) {
    std::copy(s.skeleton.rest.begin(), s.skeleton.rest.end(), locals.begin());
    sample_clip(baked, t, Extrapolation::Clamp, cursor, locals, w);
    local_matrices(locals, lm);
    local_to_model(s.skeleton.parents, lm, world);
    for (const auto& b : m.bones) {
      const double len = (world[b.child].col(3) - world[b.joint].col(3)).norm();
      worst = std::max(worst, std::abs(len - 0.1));
    }
    turned = std::max<double>(turned, locals[m.bones[0].joint].rotation.angularDistance(Quat::Identity()));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(turned, 0.3);
}

TEST(SpringBoneProperties, AResetAfterATeleportDoesNotWhipTheChain) {
  SpringJoint p;
  p.stiffness = 0.5f;
  const Scene s = hanging_chain(4, p, false);
  const SpringBoneModel m(s);
  std::vector<Transform> locals(s.skeleton.rest);
  std::vector<Mat4> lm(locals.size()), world(locals.size());
  auto pose = [&](const Vec3& at) {
    locals = s.skeleton.rest;
    locals[s.joint_of_node[0]].translation = at;
    local_matrices(locals, lm);
    local_to_model(s.skeleton.parents, lm, world);
  };
  auto turn = [&] {
    double worst = 0;
    for (const auto& b : m.bones)
      worst = std::max<double>(worst, locals[b.joint].rotation.angularDistance(Quat::Identity()));
    return worst;
  };
  for (const bool with_reset : {false, true}) {
    SpringBoneState state;
    pose(Vec3::Zero());
    procedural::reset(m, state, locals, world);
    procedural::step(m, state, 1 / 60.0, locals, world);
    pose(Vec3(50, 0, 0));  // a jump of the character
    if (with_reset) procedural::reset(m, state, locals, world);
    procedural::step(m, state, 1 / 60.0, locals, world);
    if (with_reset)
      EXPECT_LT(turn(), 1e-6);
    else
      EXPECT_GT(turn(), 1.0);
  }
}

TEST(SpringBoneProperties, AStepOfNoTimeMovesNothing) {
  SpringJoint p;
  p.gravity_power = 3;
  p.gravity_dir = Vec3(1, 0, 0);
  const Scene s = hanging_chain(3, p, false);
  const SpringBoneModel m(s);
  std::vector<Transform> locals(s.skeleton.rest);
  std::vector<Mat4> lm(locals.size()), world(locals.size());
  local_matrices(locals, lm);
  local_to_model(s.skeleton.parents, lm, world);
  SpringBoneState state;
  procedural::reset(m, state, locals, world);
  const std::vector<Transform> before = locals;
  for (double dt : {0.0, -1.0, std::nan(""), double(INFINITY)}) procedural::step(m, state, dt, locals, world);
  for (size_t j = 0; j < locals.size(); ++j) EXPECT_EQ(locals[j].rotation.coeffs(), before[j].rotation.coeffs());
  procedural::step(m, state, 1 / 60.0, locals, world);  // sideways gravity: a real step moves it
  EXPECT_GT(locals[m.bones[0].joint].rotation.angularDistance(Quat::Identity()), 1e-3);
}

TEST(SpringBoneProperties, TheDemoCharactersTailSwingsAndDemoBakesIt) {
  const Scene c = make_procedural_character();
  ASSERT_EQ(c.springs.springs.size(), 1u);
  const SpringBoneModel m(c);
  ASSERT_EQ(m.bones.size(), 3u);  // Tail1, Tail2, Tail3 (TailTip ends the last bone)
  procedural::SimulateOptions o;
  o.warmup = 1;
  const Clip baked = procedural::bake_springs(c, m, &c.clips[0], o);
  EXPECT_GT(largest_turn(c, m, baked), 5 * 3.14159 / 180);  // the walk swings it
  // `demo` writes the walk with the tail baked in, and keeps the spring in the file.
  TempDir d;
  const CommandResult r = run_cli("demo --out " + shell_quote(d.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Scene written = load_scene(d.file("character.glb"));
  EXPECT_EQ(written.springs, c.springs);
  const int tail1 = written.skeleton.find("Tail1");
  bool tail_track = false;
  for (const Track& tr : written.clips[0].tracks)
    tail_track = tail_track || (tr.target == tail1 && tr.path == TrackPath::Rotation);
  EXPECT_TRUE(tail_track);
}

}  // namespace
}  // namespace animkit::test
