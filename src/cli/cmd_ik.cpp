// animkit ik FILE [--clip C --time T | --frame N] --target JOINT=x,y,z[,qw,qx,qy,qz] ...
//              [--solver dls|ccd|fabrik|gd|jt|two-bone] [--lock JOINT]... [--root-translates]
//              [--move-helpers] [--move-root] [--best-effort] [--json] [--out POSED.(bvh|glb|gltf|obj)]
#include <algorithm>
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
#include "animkit/scene/edit.h"
#include "animkit/core/text.h"
#include "animkit/scene/pose.h"
#include "cli_common.h"

namespace animkit::cli {

namespace {

/// "JOINT=x,y,z[,qw,qx,qy,qz]" → joint index and numbers; every problem names the option.
ik::JointTarget parse_target(const std::string& text, const Skeleton& sk, const std::string& file) {
  const std::string where = "--target " + text;
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("", where, "expected JOINT=x,y,z or JOINT=x,y,z,qw,qx,qy,qz");
  const std::string name = text.substr(0, eq);
  ik::JointTarget t;
  t.joint = sk.find(name);
  if (t.joint < 0) throw InputError(file, where, unknown_name_message("joint", name, sk.names));
  std::vector<double> v;
  const std::string nums = text.substr(eq + 1);
  size_t pos = 0;
  while (pos <= nums.size()) {
    const size_t comma = std::min(nums.find(',', pos), nums.size());
    const std::string item = nums.substr(pos, comma - pos);
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size())
      throw InputError("", where, "\"" + item + "\" is not a number");
    if (!std::isfinite(d)) throw InputError("", where, "coordinates must be finite (got \"" + item + "\")");
    // Squared distances must stay finite in the solver: no scene is a million light-years wide.
    if (std::abs(d) > 1e15)
      throw InputError("", where, "\"" + item + "\" is beyond animkit's limit of 1e15 for coordinates");
    v.push_back(d);
    pos = comma + 1;
  }
  if (v.size() != 3 && v.size() != 7)
    throw InputError("", where, "expected 3 numbers (position) or 7 (position, then qw,qx,qy,qz)");
  t.position = {v[0], v[1], v[2]};
  if (v.size() == 7) {
    const Eigen::Quaterniond r(v[3], v[4], v[5], v[6]);
    if (!(r.norm() > 1e-9)) throw InputError("", where, "the rotation quaternion is zero");
    t.rotation = r.normalized();
  }
  return t;
}

}  // namespace

Runner add_ik(CLI::App& app) {
  struct Opts {
    std::string file, clip, out, solver = "dls";
    double time = 0;
    int frame = -1;
    std::vector<std::string> targets, locks;
    bool json = false, root_translates = false, move_helpers = false, move_root = false, best_effort = false;
    SkinningMethod skinning = SkinningMethod::Linear;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene file (.gltf, .glb, .bvh, .asf, .amc)")->required();
  add_skinning_option(app, &o->skinning);
  app.add_option("--clip", o->clip,
                 "Clip name or index to start from (default: the first clip when --time/--frame is given)");
  auto* time =
      app.add_option("--time", o->time, "Start from the clip's pose at this time (seconds); default: the rest pose");
  auto* frame = app.add_option("--frame", o->frame, "Start from this frame (frame-based files such as BVH)")
                    ->check(CLI::NonNegativeNumber);
  time->excludes(frame);
  frame->excludes(time);
  app.add_option("--target", o->targets,
                 "JOINT=x,y,z[,qw,qx,qy,qz]: world position (and rotation) the joint must reach; repeatable")
      ->required();
  app.add_option("--solver", o->solver, "dls (default), ccd, fabrik, gd, jt or two-bone")
      ->check(CLI::IsMember({"dls", "ccd", "fabrik", "gd", "jt", "two-bone"}));
  app.add_option("--lock", o->locks, "Hold this joint at its starting rotation; repeatable");
  app.add_flag("--root-translates", o->root_translates, "Let the root(s) translate as well as rotate");
  app.add_flag("--move-helpers", o->move_helpers,
               "Let nodes that no skin uses turn too (by default a skinned character's helper nodes, such as Z_UP or "
               "Armature, stay where they are and only its joints move)");
  app.add_flag("--move-root", o->move_root,
               "Let a skinned character's root joint (its hips) turn too (by default it holds, so that the feet stay "
               "where they are)");
  app.add_flag("--best-effort", o->best_effort,
               "When a target cannot be met, keep the closest pose and exit 0 (default: exit 1 naming the residual, "
               "writing nothing)");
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
    if (!o->clip.empty())
      clip = &scene.clips[scene.find_clip(o->clip)];
    else if ((time->count() || frame->count()) && !scene.clips.empty())
      clip = &scene.clips[0];
    if (frame->count() && (!clip || !(clip->sample_period > 0)))
      throw InputError(o->file, "--frame", "the file is not frame-based; use --time");
    const double t = frame->count() ? o->frame * clip->sample_period : o->time;
    const std::vector<Transform> start = sample_skeleton_pose(scene, clip, static_cast<float>(t));

    std::vector<ik::JointTarget> targets;
    for (const std::string& text : o->targets) targets.push_back(parse_target(text, sk, o->file));
    ik::PoseSkeletonOptions po;
    ik::parse_solver(o->solver, po.solver);
    po.root_translates = o->root_translates;
    for (const std::string& name : o->locks) {
      const int j = sk.find(name);
      if (j < 0) throw InputError(o->file, "--lock " + name, unknown_name_message("joint", name, sk.names));
      po.locked.push_back(j);
    }
    // A skinned character: its helper nodes stay, and its hips hold (turning them swings the legs
    // and slides the feet), unless asked otherwise.
    for (int j : held_joints(scene, o->move_helpers, o->move_root || o->root_translates))
      if (std::find(po.locked.begin(), po.locked.end(), j) == po.locked.end()) po.locked.push_back(j);
    const ik::PoseSkeletonResult solved = ik::pose_skeleton(sk, start, targets, po);
    const ik::Result& result = solved.result;
    std::vector<Transform> locals = solved.pose;
    for (int j : po.locked) locals[j] = start[j];  // held exactly: a helper node keeps its form
    if (result.status != ik::Status::Converged && !o->best_effort)
      throw InputError(o->file, "--target",
                       "the targets were not met (" + ik::residual_summary(sk, targets, result) +
                           "); nothing was written (--best-effort keeps the closest pose)");

    if (!o->out.empty()) {
      const Scene posed = scene_with_pose(scene, locals, clip, "ik");
      if (out_ext == ".obj") {
        PoseWorkspace pw;
        PosedScene ps;
        PoseOptions pso;
        pso.skinning = o->skinning;
        pose_scene(posed, nullptr, 0.0f, pso, pw, ps);
        require_finite_pose(posed, ps, 0.0f);
        save_posed_obj(posed, ps, o->out);
      } else if (out_ext == ".bvh") {
        BvhExportOptions bo;
        BvhData layout;
        if (file_extension(o->file) == ".bvh") {
          layout = load_bvh(o->file);
          bo.layout = &layout;
        }
        save_bvh(scene_to_bvh(posed, &posed.clips.back(), bo), o->out);
      } else {
        save_gltf(posed, o->out);
      }
    }

    using json = nlohmann::ordered_json;
    if (o->json) {
      json j;
      j["solver"] = o->solver;
      j["status"] = ik::to_string(result.status);
      j["iterations"] = result.iterations;
      json effs = json::array();
      for (size_t i = 0; i < targets.size(); ++i) {
        const ik::JointTarget& e = targets[i];
        const Eigen::Vector3d& p = solved.reached[i];
        json ej = {{"joint", sk.names[e.joint]},
                   {"target", {e.position.x(), e.position.y(), e.position.z()}},
                   {"position", {p.x(), p.y(), p.z()}},
                   {"position_error", result.errors[i].position}};
        if (e.rotation) ej["orientation_error"] = result.errors[i].orientation;
        effs.push_back(ej);
      }
      j["effectors"] = effs;
      json joints = json::array();
      for (int k = 0; k < sk.size(); ++k) {
        const Quat& r = locals[k].rotation;
        json jj = {{"name", sk.names[k]}, {"rotation", {r.x(), r.y(), r.z(), r.w()}}};
        if (solved.translates[k])
          jj["translation"] = {locals[k].translation.x(), locals[k].translation.y(), locals[k].translation.z()};
        joints.push_back(jj);
      }
      j["joints"] = joints;
      print_json(j, -1, o->file);
    } else {
      std::printf("%s: %s after %d iterations\n", o->solver.c_str(), ik::to_string(result.status), result.iterations);
      for (size_t i = 0; i < targets.size(); ++i) {
        std::printf("  %s: position error %g", sk.names[targets[i].joint].c_str(), result.errors[i].position);
        if (targets[i].rotation) std::printf(", orientation error %g rad", result.errors[i].orientation);
        std::printf("\n");
      }
    }
    return 0;
  };
}

}  // namespace animkit::cli
