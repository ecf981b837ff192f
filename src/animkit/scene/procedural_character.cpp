#include "animkit/scene/procedural_character.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "animkit/curves/cubic_spline.h"
#include "animkit/curves/tangents.h"
#include "animkit/deform/blend_shapes.h"

namespace animkit {
namespace {

constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;

struct Rig {
  Skeleton sk;
  int hips, spine, chest, neck, head;
  int shoulder[2], upper_arm[2], forearm[2], hand[2];
  int thigh[2], shin[2], foot[2], toe[2];
  int tail[4];  ///< from the hips backwards and down; a spring (VRMC_springBone) swings it
};

Rig build_rig() {
  Rig r;
  auto T = [](float x, float y, float z) {
    Transform t;
    t.translation = Vec3(x, y, z);
    return t;
  };
  r.hips = r.sk.add_joint("Hips", -1, T(0, 0.95f, 0));
  r.spine = r.sk.add_joint("Spine", r.hips, T(0, 0.12f, 0));
  r.chest = r.sk.add_joint("Chest", r.spine, T(0, 0.16f, 0));
  r.neck = r.sk.add_joint("Neck", r.chest, T(0, 0.2f, 0));
  r.head = r.sk.add_joint("Head", r.neck, T(0, 0.1f, 0));
  const char* side[2] = {"Left", "Right"};
  for (int s = 0; s < 2; ++s) {
    const float x = s == 0 ? 1.0f : -1.0f;  // facing +Z, the character's left is +X
    const std::string p = side[s];
    r.shoulder[s] = r.sk.add_joint(p + "Shoulder", r.chest, T(x * 0.06f, 0.15f, 0));
    r.upper_arm[s] = r.sk.add_joint(p + "UpperArm", r.shoulder[s], T(x * 0.13f, 0, 0));
    r.forearm[s] = r.sk.add_joint(p + "Forearm", r.upper_arm[s], T(0, -0.28f, 0));
    r.hand[s] = r.sk.add_joint(p + "Hand", r.forearm[s], T(0, -0.25f, 0));
  }
  for (int s = 0; s < 2; ++s) {
    const float x = s == 0 ? 1.0f : -1.0f;
    const std::string p = side[s];
    r.thigh[s] = r.sk.add_joint(p + "Thigh", r.hips, T(x * 0.1f, -0.05f, 0));
    r.shin[s] = r.sk.add_joint(p + "Shin", r.thigh[s], T(0, -0.42f, 0));
    r.foot[s] = r.sk.add_joint(p + "Foot", r.shin[s], T(0, -0.41f, 0));
    r.toe[s] = r.sk.add_joint(p + "Toe", r.foot[s], T(0, -0.05f, 0.12f));
  }
  r.tail[0] = r.sk.add_joint("Tail1", r.hips, T(0, -0.03f, -0.12f));
  r.tail[1] = r.sk.add_joint("Tail2", r.tail[0], T(0, -0.05f, -0.11f));
  r.tail[2] = r.sk.add_joint("Tail3", r.tail[1], T(0, -0.05f, -0.1f));
  r.tail[3] = r.sk.add_joint("TailTip", r.tail[2], T(0, -0.04f, -0.09f));
  return r;
}

// A limb tube follows a polyline of points, each with a radius; segment i belongs to bone[i].
struct Chain {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> radii;
  std::vector<int> bones;  ///< joint driving segment i (size points-1)
};

struct BoneSegment {
  Eigen::Vector3f a, b;
  int joint;
};

float segment_distance(const Eigen::Vector3f& p, const BoneSegment& s) {
  const Eigen::Vector3f ab = s.b - s.a;
  const float len2 = ab.squaredNorm();
  const float u = len2 > 0 ? std::clamp((p - s.a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
  return (s.a + u * ab - p).norm();
}

// Appends one closed tube (rings + two cap centres) with smooth weights from nearby bones.
void add_tube(const Chain& c, const std::vector<BoneSegment>& candidates, const CharacterOptions& o, Points& P,
              Points& N, std::vector<uint32_t>& I, std::vector<uint16_t>& J, std::vector<float>& W,
              std::vector<uint8_t>& chest_region, int chest_joint) {
  // Arc-length parameterisation of the polyline.
  std::vector<float> arc{0};
  for (size_t i = 1; i < c.points.size(); ++i) arc.push_back(arc.back() + (c.points[i] - c.points[i - 1]).norm());
  const int rings = std::max(2, static_cast<int>(std::ceil(arc.back() / o.ring_spacing)) + 1);
  const int S = o.ring_segments;
  std::vector<Eigen::Vector3f> centre(rings), tangent(rings);
  std::vector<float> radius(rings);
  std::vector<size_t> seg_of(rings);
  for (int k = 0; k < rings; ++k) {
    const float s = arc.back() * k / (rings - 1);
    size_t i = 0;
    while (i + 2 < c.points.size() && arc[i + 1] < s) ++i;
    const float u = std::clamp((s - arc[i]) / std::max(1e-6f, arc[i + 1] - arc[i]), 0.0f, 1.0f);
    centre[k] = c.points[i] + u * (c.points[i + 1] - c.points[i]);
    tangent[k] = (c.points[i + 1] - c.points[i]).normalized();
    radius[k] = c.radii[i] + u * (c.radii[i + 1] - c.radii[i]);
    seg_of[k] = i;
  }
  // Smooth tangents at polyline corners, then parallel-transported ring frames (no twist flips).
  for (int k = 1; k + 1 < rings; ++k)
    if (seg_of[k] != seg_of[k + 1] || seg_of[k] != seg_of[k - 1])
      tangent[k] = (centre[k + 1] - centre[k - 1]).normalized();
  Eigen::Vector3f normal = std::abs(tangent[0].z()) < 0.9f ? tangent[0].cross(Eigen::Vector3f::UnitZ()).normalized()
                                                           : tangent[0].cross(Eigen::Vector3f::UnitX()).normalized();
  auto weights_at = [&](const Eigen::Vector3f& axis_point, uint16_t* jj, float* ww) {
    // Inverse-distance (power 4) to every candidate bone, best four kept and normalised: weights
    // change smoothly along the limb and two bones share a joint's neighbourhood equally.
    std::vector<std::pair<float, int>> scored;
    for (const BoneSegment& b : candidates) {
      const float d = segment_distance(axis_point, b) + 0.03f;
      scored.emplace_back(1.0f / (d * d * d * d), b.joint);
    }
    std::sort(scored.begin(), scored.end(), [](auto& x, auto& y) { return x.first > y.first; });
    float sum = 0;
    const size_t k = std::min<size_t>(4, scored.size());
    for (size_t i = 0; i < k; ++i) sum += scored[i].first;
    for (size_t i = 0; i < 4; ++i) {
      jj[i] = i < k ? static_cast<uint16_t>(scored[i].second) : 0;
      ww[i] = i < k ? scored[i].first / sum : 0.0f;
    }
    // Drop negligible influences (< 1%) and renormalise: fewer bones per vertex, same shape.
    float kept = 0;
    for (int i = 0; i < 4; ++i) {
      if (ww[i] < 0.01f) {
        ww[i] = 0;
        jj[i] = 0;
      }
      kept += ww[i];
    }
    for (int i = 0; i < 4; ++i) ww[i] /= kept;
  };
  const size_t base = P.rows();
  const size_t nv = static_cast<size_t>(rings) * S + 2;
  P.conservativeResize(base + nv, 3);
  N.conservativeResize(base + nv, 3);
  J.resize((base + nv) * 4);
  W.resize((base + nv) * 4);
  chest_region.resize(base + nv);
  for (int k = 0; k < rings; ++k) {
    if (k > 0) {  // parallel transport: rotate the previous normal by the tangent change
      normal = (normal - normal.dot(tangent[k]) * tangent[k]).normalized();
    }
    const Eigen::Vector3f binormal = tangent[k].cross(normal);
    uint16_t jj[4];
    float ww[4];
    weights_at(centre[k], jj, ww);
    for (int s = 0; s < S; ++s) {
      const float a = 2 * std::numbers::pi_v<float> * s / S;
      const Eigen::Vector3f dir = std::cos(a) * normal + std::sin(a) * binormal;
      const size_t v = base + static_cast<size_t>(k) * S + s;
      P.row(v) = (centre[k] + radius[k] * dir).transpose();
      N.row(v) = dir.transpose();
      std::copy_n(jj, 4, &J[v * 4]);
      std::copy_n(ww, 4, &W[v * 4]);
      chest_region[v] =
          std::find(jj, jj + 4, chest_joint) != jj + 4 && ww[std::find(jj, jj + 4, chest_joint) - jj] > 0.3f;
    }
  }
  // Caps: a centre vertex at each end, fanned to the end rings.
  for (int e = 0; e < 2; ++e) {
    const int k = e == 0 ? 0 : rings - 1;
    const size_t v = base + static_cast<size_t>(rings) * S + e;
    P.row(v) = (centre[k] - (e == 0 ? 0.5f : -0.5f) * radius[k] * tangent[k]).transpose();
    N.row(v) = (e == 0 ? -tangent[k] : tangent[k]).transpose();
    uint16_t jj[4];
    float ww[4];
    weights_at(centre[k], jj, ww);
    std::copy_n(jj, 4, &J[v * 4]);
    std::copy_n(ww, 4, &W[v * 4]);
    chest_region[v] = 0;
  }
  auto vid = [&](int k, int s) { return static_cast<uint32_t>(base + static_cast<size_t>(k) * S + (s % S)); };
  for (int k = 0; k + 1 < rings; ++k)
    for (int s = 0; s < S; ++s) {
      // Counter-clockwise seen from outside (normal · (b−a)×(c−a) > 0).
      I.insert(I.end(), {vid(k, s), vid(k, s + 1), vid(k + 1, s)});
      I.insert(I.end(), {vid(k + 1, s), vid(k, s + 1), vid(k + 1, s + 1)});
    }
  const uint32_t c0 = static_cast<uint32_t>(base + static_cast<size_t>(rings) * S), c1 = c0 + 1;
  for (int s = 0; s < S; ++s) {
    I.insert(I.end(), {c0, vid(0, s + 1), vid(0, s)});
    I.insert(I.end(), {c1, vid(rings - 1, s), vid(rings - 1, s + 1)});
  }
}

// Keys sampled from a periodic function of phase; tangents from the keys extended by one period
// on each side, so the loop closes smoothly (end effects of the spline rules fall outside).
template <class F>
Eigen::MatrixXd periodic_keys(F f, int n, int dim) {
  Eigen::MatrixXd v(n + 1, dim);
  for (int k = 0; k <= n; ++k) v.row(k) = f(2 * std::numbers::pi * k / n);
  return v;
}

Eigen::VectorXd key_times(int n, double period) {
  Eigen::VectorXd t(n + 1);
  for (int k = 0; k <= n; ++k) t[k] = period * k / n;
  return t;
}

template <class F>
Eigen::MatrixXd periodic_slopes(F f, int n, int dim, double period, bool natural) {
  const int m = 3 * n + 1;
  Eigen::VectorXd t(m);
  Eigen::MatrixXd v(m, dim);
  for (int k = 0; k < m; ++k) {
    t[k] = period * (k - n) / n;
    v.row(k) = f(2 * std::numbers::pi * (k - n) / n);
  }
  // Quaternion keys: keep neighbours in one hemisphere before differencing.
  if (dim == 4)
    for (int k = 1; k < m; ++k)
      if (v.row(k).dot(v.row(k - 1)) < 0) v.row(k) = -v.row(k);
  const Eigen::MatrixXd s = natural ? curves::natural_spline_slopes(t, v) : curves::catmull_rom_tangents(t, v);
  return s.middleRows(n, n + 1);
}

Track cubic_track(int target, TrackPath path, const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                  const Eigen::MatrixXd& slopes) {
  Track tr;
  tr.target = target;
  tr.path = path;
  tr.interpolation = Interpolation::CubicSpline;
  tr.width = static_cast<int>(values.cols());
  tr.times.assign(times.data(), times.data() + times.size());
  for (Eigen::Index k = 0; k < values.rows(); ++k) {
    // glTF CUBICSPLINE stores in-tangent, value, out-tangent per key (here in = out: C1).
    for (int pass = 0; pass < 3; ++pass)
      for (Eigen::Index c = 0; c < values.cols(); ++c)
        tr.values.push_back(static_cast<float>(pass == 1 ? values(k, c) : slopes(k, c)));
  }
  return tr;
}

Eigen::RowVector4d quat_row(const Quat& q) { return Eigen::RowVector4d(q.x(), q.y(), q.z(), q.w()); }
Quat axis_angle(float radians, const Vec3& axis) { return Quat(Eigen::AngleAxisf(radians, axis)); }

}  // namespace

Scene make_procedural_character(const CharacterOptions& o) {
  const Rig r = build_rig();
  const std::vector<Mat4> rest_world = rest_model_matrices(r.sk);
  auto pos = [&](int j) { return Eigen::Vector3f(rest_world[j].block<3, 1>(0, 3)); };

  // --- Mesh: five limb tubes.
  std::vector<Chain> chains;
  Chain torso;
  torso.points = {pos(r.hips) - Eigen::Vector3f(0, 0.1f, 0),
                  pos(r.hips),
                  pos(r.spine),
                  pos(r.chest),
                  pos(r.neck),
                  pos(r.head),
                  pos(r.head) + Eigen::Vector3f(0, 0.12f, 0.02f),
                  pos(r.head) + Eigen::Vector3f(0, 0.24f, 0)};
  torso.radii = {0.11f, 0.14f, 0.13f, 0.16f, 0.06f, 0.09f, 0.11f, 0.03f};
  chains.push_back(torso);
  for (int s = 0; s < 2; ++s) {
    Chain leg;
    leg.points = {
        pos(r.thigh[s]) + Eigen::Vector3f(0, 0.06f, 0), pos(r.thigh[s]), pos(r.shin[s]), pos(r.foot[s]), pos(r.toe[s]),
        pos(r.toe[s]) + Eigen::Vector3f(0, 0, 0.07f)};
    leg.radii = {0.07f, 0.08f, 0.055f, 0.045f, 0.04f, 0.025f};
    chains.push_back(leg);
    Chain arm;
    arm.points = {pos(r.shoulder[s]), pos(r.upper_arm[s]), pos(r.forearm[s]), pos(r.hand[s]),
                  pos(r.hand[s]) + Eigen::Vector3f(0, -0.12f, 0)};
    arm.radii = {0.055f, 0.05f, 0.042f, 0.035f, 0.02f};
    chains.push_back(arm);
  }
  Chain tail;
  tail.points = {pos(r.tail[0]) + Eigen::Vector3f(0, 0.01f, 0.05f), pos(r.tail[0]), pos(r.tail[1]), pos(r.tail[2]),
                 pos(r.tail[3]), pos(r.tail[3]) + Eigen::Vector3f(0, -0.02f, -0.05f)};
  tail.radii = {0.035f, 0.04f, 0.035f, 0.03f, 0.022f, 0.008f};
  chains.push_back(tail);
  // Bone segments (joint → its child, or a short stub for the leaves) that skin the tubes.
  std::vector<BoneSegment> bones;
  for (int j = 0; j < r.sk.size(); ++j) {
    int child = -1;
    for (int c = j + 1; c < r.sk.size(); ++c)
      if (r.sk.parents[c] == j && (child < 0 || j != r.chest || c == r.neck)) child = c;
    Eigen::Vector3f end =
        child >= 0 ? pos(child) : Eigen::Vector3f(pos(j) + (pos(j) - pos(r.sk.parents[j])).normalized() * 0.08f);
    if (j == r.hips) end = pos(r.spine);
    if (j == r.head) end = pos(r.head) + Eigen::Vector3f(0, 0.2f, 0);
    bones.push_back({pos(j), end, j});
  }

  Points P(0, 3), N(0, 3);
  std::vector<uint32_t> I;
  std::vector<uint16_t> J;
  std::vector<float> W;
  std::vector<uint8_t> chest_region;
  for (size_t ci = 0; ci < chains.size(); ++ci) {
    // Each tube is skinned by the bones of its own chain and their parents only, so an arm never
    // pulls on the ribs across the gap.
    std::vector<BoneSegment> cand;
    for (const BoneSegment& b : bones) {
      const Eigen::Vector3f mid = 0.5f * (b.a + b.b);
      float best = 1e9f;
      for (size_t i = 0; i + 1 < chains[ci].points.size(); ++i)
        best = std::min(best, segment_distance(mid, {chains[ci].points[i], chains[ci].points[i + 1], 0}));
      if (best < 0.08f) cand.push_back(b);
    }
    add_tube(chains[ci], cand, o, P, N, I, J, W, chest_region, r.chest);
  }

  // --- Blend shape "Breathe": the chest swells outward by up to 2.5 cm.
  Points breathe = Points::Zero(P.rows(), 3);
  const Eigen::Vector3f chest_centre = pos(r.chest);
  for (Eigen::Index v = 0; v < P.rows(); ++v) {
    if (!chest_region[v]) continue;
    Eigen::Vector3f d = P.row(v).transpose() - chest_centre;
    const float fall = std::exp(-(d.y() * d.y()) / (2 * 0.08f * 0.08f));
    d.y() = 0;
    if (d.norm() > 1e-6f) breathe.row(v) = (0.025f * fall * d.normalized()).transpose();
  }

  Scene scene;
  scene.source = "<procedural character>";
  scene.format = "procedural";
  for (int j = 0; j < r.sk.size(); ++j) {
    Node n;
    n.name = r.sk.names[j];
    n.parent = r.sk.parents[j];
    n.local = r.sk.rest[j];
    scene.nodes.push_back(n);
  }
  Node body;
  body.name = "Body";
  body.mesh = 0;
  body.skin = 0;
  scene.nodes.push_back(body);

  Mesh mesh;
  mesh.name = "Body";
  Primitive prim;
  prim.positions = P;
  prim.normals = N;
  prim.indices = I;
  prim.influences.per_vertex = 4;
  prim.influences.joints = J;
  prim.influences.weights = W;
  prim.targets.push_back(make_sparse_target(breathe, Points(), "Breathe"));
  mesh.primitives.push_back(std::move(prim));
  mesh.default_weights = {0.0f};
  scene.meshes.push_back(std::move(mesh));

  Skin skin;
  skin.name = "Skeleton";
  skin.skeleton = r.hips;
  for (int j = 0; j < r.sk.size(); ++j) {
    skin.joints.push_back(j);
    skin.inverse_bind.push_back(rest_world[j].inverse());
  }
  scene.skins.push_back(skin);
  scene.build_skeleton();  // the nodes are parent-first, so joint j is node j (kept explicit below)
  auto J_ = [&](int rig_joint) { return scene.joint_of_node[rig_joint]; };

  // --- The walk cycle.
  const int n = o.keys_per_cycle;
  const double T = o.cycle_seconds;
  const Eigen::VectorXd times = key_times(n, T);
  Clip clip;
  clip.name = "Walk";
  auto hips_translation = [&](double ph) {
    return Eigen::RowVector3d(0.02 * std::sin(ph), 0.95 + 0.025 * std::cos(2 * ph), 0.0);
  };
  clip.tracks.push_back(cubic_track(J_(r.hips), TrackPath::Translation, times, periodic_keys(hips_translation, n, 3),
                                    periodic_slopes(hips_translation, n, 3, T, /*natural=*/true)));
  auto rotation_track = [&](int joint, auto angle_of_phase, const Vec3& axis) {
    auto f = [&](double ph) { return quat_row(axis_angle(static_cast<float>(angle_of_phase(ph)), axis)); };
    Eigen::MatrixXd keys = periodic_keys(f, n, 4);
    for (int k = 1; k <= n; ++k)
      if (keys.row(k).dot(keys.row(k - 1)) < 0) keys.row(k) = -keys.row(k);
    clip.tracks.push_back(cubic_track(J_(joint), TrackPath::Rotation, times, keys, periodic_slopes(f, n, 4, T, false)));
  };
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  rotation_track(
      r.hips, [](double ph) { return 5 * kDeg * std::sin(ph); }, Y);
  rotation_track(
      r.spine, [](double ph) { return -4 * kDeg * std::sin(ph); }, Y);
  rotation_track(
      r.chest, [](double ph) { return -5 * kDeg * std::sin(ph); }, Y);
  rotation_track(
      r.head, [](double ph) { return 4 * kDeg * std::sin(ph); }, Y);
  for (int s = 0; s < 2; ++s) {
    const double sgn = s == 0 ? 1 : -1;  // left and right legs half a cycle apart
    // Positive rotation about +X swings a downward limb backwards (−Z).
    rotation_track(
        r.thigh[s], [sgn](double ph) { return -25 * kDeg * sgn * std::sin(ph); }, X);
    // The knee bends most while its leg swings through (a squared raised sine, 5° to 35°).
    rotation_track(
        r.shin[s],
        [sgn](double ph) {
          const double u = 0.5 + 0.5 * std::sin(ph + 2.2 + (sgn > 0 ? 0.0 : std::numbers::pi));
          return (5 + 30 * u * u) * kDeg;
        },
        X);
    rotation_track(
        r.foot[s], [sgn](double ph) { return 10 * kDeg * sgn * std::sin(ph); }, X);
    rotation_track(
        r.upper_arm[s], [sgn](double ph) { return 20 * kDeg * sgn * std::sin(ph); }, X);
    rotation_track(
        r.forearm[s], [sgn](double ph) { return -(15 + 10 * (0.5 + 0.5 * sgn * std::sin(ph))) * kDeg; }, X);
    rotation_track(
        r.shoulder[s], [sgn](double ph) { return 3 * kDeg * sgn * std::sin(ph); }, Z);
  }
  // Breathing: the morph weight rises and falls once per cycle.
  Track w;
  w.target = scene.joint_of_node[scene.nodes.size() - 1];
  w.path = TrackPath::Weights;
  w.interpolation = Interpolation::Linear;
  w.width = 1;
  for (int k = 0; k <= n; ++k) {
    w.times.push_back(static_cast<float>(times[k]));
    w.values.push_back(static_cast<float>(0.5 - 0.5 * std::cos(2 * std::numbers::pi * k / n)));
  }
  clip.tracks.push_back(std::move(w));
  scene.clips.push_back(std::move(clip));
  // The tail is a spring (no clip moves it: it swings after the hips), kept out of the thighs
  // by a capsule on each.
  Spring tail_spring;
  tail_spring.name = "Tail";
  for (int t : r.tail) {
    SpringJoint j;
    j.node = t;  // rig joints are the first nodes, in order
    j.stiffness = 1.2f;
    j.drag_force = 0.35f;
    j.gravity_power = 0.6f;
    j.hit_radius = 0.03f;
    tail_spring.joints.push_back(j);
  }
  SpringColliderGroup legs;
  legs.name = "Legs";
  for (int s = 0; s < 2; ++s) {
    SpringCollider c;
    c.node = r.thigh[s];
    c.shape = SpringCollider::Shape::Capsule;
    c.radius = 0.08f;
    c.tail = r.sk.rest[r.shin[s]].translation;
    legs.colliders.push_back(static_cast<int>(scene.springs.colliders.size()));
    scene.springs.colliders.push_back(c);
  }
  scene.springs.groups.push_back(legs);
  tail_spring.collider_groups = {0};
  scene.springs.springs.push_back(tail_spring);
  return scene;
}

}  // namespace animkit
