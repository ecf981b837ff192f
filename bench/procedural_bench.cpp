// Spring bones: one step (procedural::step) of 1 000 and 10 000 spring joints (chains of 10
// bones hanging from one moving body), every chain colliding with the same 8 colliders (4
// spheres, 4 capsules on the body), gravity, stiffness and drag as a hair or tail would have.
// Reported as ns per joint per step. tools/reference/springbone_bench.mjs builds the same scene
// for three-vrm's VRMSpringBoneManager (docs/PERFORMANCE.md has both, measured together).
#include <benchmark/benchmark.h>

#include <cmath>

#include "animkit/procedural/spring_bone.h"
#include "animkit/skeleton/skeleton.h"

namespace {
using namespace animkit;

struct Rig {
  Scene scene;
  procedural::SpringBoneModel model;
};

// `chains` chains of 10 bones (11 nodes, 0.05 apart along −Y) on a 2×2 grid of roots around
// the body's origin; colliders on the body.
Rig make_rig(int chains) {
  Rig r;
  Scene& s = r.scene;
  s.source = "bench";
  auto add = [&](int parent, const Vec3& t) {
    Node n;
    n.parent = parent;
    n.local.translation = t;
    s.nodes.push_back(n);
    return static_cast<int>(s.nodes.size()) - 1;
  };
  const int body = add(-1, Vec3(0, 1.5f, 0));
  for (int k = 0; k < 8; ++k) {
    SpringCollider c;
    c.node = body;
    c.shape = k % 2 ? SpringCollider::Shape::Capsule : SpringCollider::Shape::Sphere;
    c.offset = Vec3(std::cos(k * 0.8f) * 0.3f, -0.2f - 0.05f * k, std::sin(k * 0.8f) * 0.3f);
    c.tail = c.offset + Vec3(0, -0.2f, 0.1f);
    c.radius = 0.08f;
    s.springs.colliders.push_back(c);
  }
  SpringColliderGroup g;
  for (int k = 0; k < 8; ++k) g.colliders.push_back(k);
  s.springs.groups.push_back(g);
  const int side = static_cast<int>(std::ceil(std::sqrt(chains)));
  for (int c = 0; c < chains; ++c) {
    Spring sp;
    sp.collider_groups = {0};
    int parent = body;
    for (int k = 0; k <= 10; ++k) {
      const Vec3 t =
          k == 0 ? Vec3(0.4f * (c % side) / side - 0.2f, 0, 0.4f * (c / side) / side - 0.2f) : Vec3(0, -0.05f, 0);
      parent = add(parent, t);
      SpringJoint j;
      j.node = parent;
      j.stiffness = 0.8f;
      j.drag_force = 0.4f;
      j.gravity_power = 0.5f;
      j.hit_radius = 0.01f;
      sp.joints.push_back(j);
    }
    s.springs.springs.push_back(sp);
  }
  s.build_skeleton();
  r.model = procedural::SpringBoneModel(s);
  return r;
}

void BM_SpringBoneStep(benchmark::State& state) {
  const int joints = static_cast<int>(state.range(0));
  Rig r = make_rig(joints / 10);
  const Skeleton& sk = r.scene.skeleton;
  std::vector<Transform> locals(sk.rest);
  std::vector<Mat4> lm(locals.size()), world(locals.size());
  local_matrices(locals, lm);
  local_to_model(sk.parents, lm, world);
  procedural::SpringBoneState st;
  procedural::reset(r.model, st, locals, world);
  const int body = r.scene.joint_of_node[0];
  double t = 0;
  const double dt = 1 / 60.0;
  for (auto _ : state) {
    t += dt;
    world[body].col(3).head<3>() = Vec3(0.3f * std::sin(3 * t), 1.5f + 0.1f * std::sin(5 * t), 0.2f * std::cos(2 * t));
    procedural::step(r.model, st, dt, locals, world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_joint"] = benchmark::Counter(static_cast<double>(state.iterations()) * r.model.bones.size(),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bones"] = static_cast<double>(r.model.bones.size());
}
BENCHMARK(BM_SpringBoneStep)->ArgName("joints")->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
