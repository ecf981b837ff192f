// animkit ik FILE [--clip C --time T | --frame N] --target JOINT=x,y,z[,qw,qx,qy,qz] ...
//              [--solver dls|ccd|fabrik|gd|jt|two-bone] [--lock JOINT]... [--root-translates]
//              [--json] [--out POSED.(bvh|glb|gltf|obj)]
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/ik/solve.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/io/obj.h"
#include "animkit/scene/pose.h"
#include "cli_common.h"

namespace animkit::cli {

namespace {

struct TargetSpec {
  int joint = -1;
  Eigen::Vector3d position;
  bool has_rotation = false;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// "JOINT=x,y,z[,qw,qx,qy,qz]" → joint index and numbers; every problem names the option.
TargetSpec parse_target(const std::string& text, const Skeleton& sk, const std::string& file) {
  const std::string where = "--target " + text;
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0) throw InputError("", where, "expected JOINT=x,y,z or JOINT=x,y,z,qw,qx,qy,qz");
  const std::string name = text.substr(0, eq);
  TargetSpec t;
  t.joint = sk.find(name);
  if (t.joint < 0) throw InputError(file, where, "no joint named \"" + name + "\" in the file");
  std::vector<double> v;
  const std::string nums = text.substr(eq + 1);
  size_t pos = 0;
  while (pos <= nums.size()) {
    const size_t comma = std::min(nums.find(',', pos), nums.size());
    const std::string item = nums.substr(pos, comma - pos);
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size()) throw InputError("", where, "\"" + item + "\" is not a number");
    if (!std::isfinite(d)) throw InputError("", where, "coordinates must be finite (got \"" + item + "\")");
    // Squared distances must stay finite in the solver: no scene is a million light-years wide.
    if (std::abs(d) > 1e15) throw InputError("", where, "\"" + item + "\" is beyond animkit's limit of 1e15 for coordinates");
    v.push_back(d);
    pos = comma + 1;
  }
  if (v.size() != 3 && v.size() != 7) throw InputError("", where, "expected 3 numbers (position) or 7 (position, then qw,qx,qy,qz)");
  t.position = {v[0], v[1], v[2]};
  if (v.size() == 7) {
    t.has_rotation = true;
    t.rotation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
    if (!(t.rotation.norm() > 1e-9)) throw InputError("", where, "the rotation quaternion is zero");
    t.rotation.normalize();
  }
  return t;
}

/// A copy of `scene` whose rest pose is `locals` (node matrices replaced by the TRS), with one
/// single-key clip "ik" holding it, for the writers.
Scene posed_copy(const Scene& scene, const std::vector<Transform>& locals, const Clip* source_clip) {
  Scene s = scene;
  for (int j = 0; j < s.skeleton.size(); ++j) {
    Node& n = s.nodes[s.node_of_joint[j]];
    n.local = locals[j];
    n.matrix.reset();
  }
  s.build_skeleton();
  Clip clip;
  clip.name = "ik";
  clip.sample_period = source_clip && source_clip->sample_period > 0 ? source_clip->sample_period : 1.0 / 30;
  std::vector<char> moves(s.skeleton.size(), 0);
  if (source_clip)
    for (const Track& t : source_clip->tracks)
      if (t.path == TrackPath::Translation) moves[t.target] = 1;
  for (int j = 0; j < s.skeleton.size(); ++j) {
    Track r;
    r.target = j;
    r.path = TrackPath::Rotation;
    r.width = 4;
    r.times = {0.0f};
    const Quat& q = locals[j].rotation;
    r.values = {q.x(), q.y(), q.z(), q.w()};
    clip.tracks.push_back(std::move(r));
    if (s.skeleton.parents[j] < 0 || moves[j]) {
      Track t;
      t.target = j;
      t.path = TrackPath::Translation;
      t.width = 3;
      t.times = {0.0f};
      t.values = {locals[j].translation.x(), locals[j].translation.y(), locals[j].translation.z()};
      clip.tracks.push_back(std::move(t));
    }
  }
  s.clips = {std::move(clip)};
  return s;
}

}  // namespace

Runner add_ik(CLI::App& app) {
  struct Opts {
    std::string file, clip, out, solver = "dls";
    double time = 0;
    int frame = -1;
    std::vector<std::string> targets, locks;
    bool json = false, root_translates = false;
    SkinningMethod skinning = SkinningMethod::Linear;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene file (.gltf, .glb, .bvh)")->required();
  add_skinning_option(app, &o->skinning);
  app.add_option("--clip", o->clip, "Clip name or index to start from (default: the first clip when --time/--frame is given)");
  auto* time = app.add_option("--time", o->time, "Start from the clip's pose at this time (seconds); default: the rest pose");
  auto* frame = app.add_option("--frame", o->frame, "Start from this frame (frame-based files such as BVH)")->check(CLI::NonNegativeNumber);
  time->excludes(frame);
  frame->excludes(time);
  app.add_option("--target", o->targets, "JOINT=x,y,z[,qw,qx,qy,qz]: world position (and rotation) the joint must reach; repeatable")
      ->required();
  app.add_option("--solver", o->solver, "dls (default), ccd, fabrik, gd, jt or two-bone")
      ->check(CLI::IsMember({"dls", "ccd", "fabrik", "gd", "jt", "two-bone"}));
  app.add_option("--lock", o->locks, "Hold this joint at its starting rotation; repeatable");
  app.add_flag("--root-translates", o->root_translates, "Let the root(s) translate as well as rotate");
  app.add_flag("--json", o->json, "Print joint rotations, residuals, status and iterations as one JSON object");
  app.add_option("--out", o->out, "Write the posed result (.bvh, .glb, .gltf or .obj)");
  return [o, time, frame]() {
    const std::string out_ext = file_extension(o->out);
    if (!o->out.empty() && out_ext != ".bvh" && out_ext != ".glb" && out_ext != ".gltf" && out_ext != ".obj")
      throw InputError(o->out, "--out", "ik writes .bvh, .glb, .gltf or .obj files");
    if (!std::isfinite(o->time)) throw InputError("", "--time", "must be a finite number of seconds");
    const Scene scene = load_scene(o->file, o->load);
    const Skeleton& sk = scene.skeleton;
    if (sk.size() == 0) throw InputError(o->file, "", "the file has no joints to pose");

    // Starting pose: the rest pose, or a clip sampled at the time/frame asked for.
    const Clip* clip = nullptr;
    if (!o->clip.empty()) clip = &scene.clips[scene.find_clip(o->clip)];
    else if ((time->count() || frame->count()) && !scene.clips.empty()) clip = &scene.clips[0];
    if (frame->count() && (!clip || !(clip->sample_period > 0)))
      throw InputError(o->file, "--frame", "the file is not frame-based; use --time");
    const double t = frame->count() ? o->frame * clip->sample_period : o->time;
    std::vector<Transform> locals = sk.rest;
    if (clip) {
      SamplingCursor cursor;
      cursor.reset(*clip);
      std::vector<std::vector<float>> weights(sk.size());
      sample_clip(*clip, static_cast<float>(t), Extrapolation::Clamp, cursor, locals, weights);
    }

    // Problem: one effector per --target (the joint's origin; rotation = its world rotation).
    ik::SkeletonModelOptions mo;
    mo.root_translates = o->root_translates;
    const ik::Model model = ik::model_from_skeleton(sk, locals, mo);
    ik::Problem problem;
    for (const std::string& text : o->targets) {
      const TargetSpec ts = parse_target(text, sk, o->file);
      ik::Effector e;
      e.joint = ts.joint;
      e.target_position = ts.position;
      e.use_orientation = ts.has_rotation;
      e.target_orientation = ts.rotation;
      problem.effectors.push_back(e);
    }
    for (const std::string& name : o->locks) {
      const int j = sk.find(name);
      if (j < 0) throw InputError(o->file, "--lock " + name, "no joint named \"" + name + "\" in the file");
      problem.locked.push_back(j);
    }
    Eigen::VectorXd q(model.nq);
    ik::configuration_from_pose(model, sk, locals, q);
    problem.reference = q;  // redundant chains stay near the starting pose
    ik::SolveOptions so;
    ik::parse_solver(o->solver, so.solver);
    so.max_iterations = 200;
    so.max_restarts = 0;  // deterministic and close to the start: no random restarts
    // Tolerances relative to the skeleton's size, so centimetre BVH and metre glTF agree.
    double size = 0;
    for (const ik::Joint& jt : model.joints) size += jt.origin_translation.norm();
    so.position_tolerance = std::max(1e-6 * size, 1e-9);
    ik::Workspace ws;
    ik::Result result;
    ik::solve(model, problem, so, ws, q, result);
    ik::pose_from_configuration(model, sk, q, locals);

    if (!o->out.empty()) {
      const Scene posed = posed_copy(scene, locals, clip);
      if (out_ext == ".obj") {
        PoseWorkspace pw;
        PosedScene ps;
        PoseOptions po;
        po.skinning = o->skinning;
        pose_scene(posed, nullptr, 0.0f, po, pw, ps);
        require_finite_pose(posed, ps, 0.0f);
        save_posed_obj(posed, ps, o->out);
      } else if (out_ext == ".bvh") {
        BvhExportOptions bo;
        BvhData layout;
        if (file_extension(o->file) == ".bvh") {
          layout = load_bvh(o->file);
          bo.layout = &layout;
        }
        save_bvh(scene_to_bvh(posed, &posed.clips[0], bo), o->out);
      } else {
        save_gltf(posed, o->out);
      }
    }

    // World positions after the solve, for the residual report.
    forward_kinematics(model, q, ws);
    using json = nlohmann::ordered_json;
    if (o->json) {
      json j;
      j["solver"] = o->solver;
      j["status"] = ik::to_string(result.status);
      j["iterations"] = result.iterations;
      json effs = json::array();
      for (size_t i = 0; i < problem.effectors.size(); ++i) {
        const ik::Effector& e = problem.effectors[i];
        const Eigen::Vector3d p = ik::effector_position(ws, e);
        json ej = {{"joint", sk.names[e.joint]},
                   {"target", {e.target_position.x(), e.target_position.y(), e.target_position.z()}},
                   {"position", {p.x(), p.y(), p.z()}},
                   {"position_error", result.errors[i].position}};
        if (e.use_orientation) ej["orientation_error"] = result.errors[i].orientation;
        effs.push_back(ej);
      }
      j["effectors"] = effs;
      json joints = json::array();
      for (int k = 0; k < sk.size(); ++k) {
        const Quat& r = locals[k].rotation;
        json jj = {{"name", sk.names[k]}, {"rotation", {r.x(), r.y(), r.z(), r.w()}}};
        if (model.joints[k].type == ik::JointType::Free)
          jj["translation"] = {locals[k].translation.x(), locals[k].translation.y(), locals[k].translation.z()};
        joints.push_back(jj);
      }
      j["joints"] = joints;
      print_json(j, -1, o->file);
    } else {
      std::printf("%s: %s after %d iterations\n", o->solver.c_str(), ik::to_string(result.status), result.iterations);
      for (size_t i = 0; i < problem.effectors.size(); ++i) {
        std::printf("  %s: position error %g", sk.names[problem.effectors[i].joint].c_str(), result.errors[i].position);
        if (problem.effectors[i].use_orientation) std::printf(", orientation error %g rad", result.errors[i].orientation);
        std::printf("\n");
      }
    }
    return 0;
  };
}

}  // namespace animkit::cli
