// Consumer of the installed package: load a glTF character, sample its clip, skin its mesh,
// solve one IK target, and (full package) render a still and solve a synthetic marker take.
// Exits 1 with a message when an expectation fails. Usage: consumer SHARED_DATA_DIR OUT_DIR
#include <animkit/blend/blending_job.h>
#include <animkit/core/error.h>
#include <animkit/core/version.h>
#include <animkit/ik/kinematics.h>
#include <animkit/ik/skeleton_ik.h>
#include <animkit/ik/solve.h>
#include <animkit/io/load.h>
#include <animkit/procedural/simulate.h>
#include <animkit/retarget/retarget.h>
#include <animkit/scene/pose.h>

#include <cmath>
#include <cstdio>
#include <string>

#ifdef CONSUMER_FULL
#include <animkit/mocap/solve_take.h>
#include <animkit/mocap/synthetic.h>
#include <animkit/render/clip_video.h>
#include <filesystem>
#endif

namespace {
int failures = 0;
void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: FAILED: %s\n", what.c_str());
    ++failures;
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer SHARED_DATA_DIR OUT_DIR\n");
    return 2;
  }
  const std::string data = argv[1], out_dir = argv[2];
  try {
    using namespace animkit;
    expect(std::string(version_string).rfind("0.", 0) == 0, "version string");
    const Scene scene = load_scene(data + "/gltf/CesiumMan.glb");
    expect(!scene.clips.empty() && scene.skeleton.size() > 10, "CesiumMan has a clip and a skeleton");

    // Sample mid-clip and skin: the vertices move away from the rest pose, and stay finite.
    const Clip& clip = scene.clips[0];
    PoseWorkspace ws;
    PosedScene rest, posed;
    pose_scene(scene, nullptr, 0, {}, ws, rest);
    pose_scene(scene, &clip, clip.start_time() + 0.5f * clip.duration(), {}, ws, posed);
    expect(!posed.meshes.empty() && !posed.meshes[0].primitives.empty(), "a skinned mesh");
    const Points& p0 = rest.meshes[0].primitives[0].positions;
    const Points& p1 = posed.meshes[0].primitives[0].positions;
    expect(p1.allFinite() && p1.rows() == p0.rows(), "posed vertices finite");
    expect((p1 - p0).rowwise().norm().maxCoeff() > 1e-3f, "skinning moves the mesh");

    // IK: the last joint reaches where the clip puts it mid-clip (a reachable target, in the
    // model's frame), starting from the rest pose.
    const ik::Model model = ik::model_from_skeleton(scene.skeleton);
    Eigen::VectorXd q_clip(model.nq);
    ik::configuration_from_pose(model, scene.skeleton, ws.locals, q_clip);
    ik::Workspace iws;
    ik::Problem problem;
    ik::Effector e;
    e.joint = model.size() - 1;
    problem.effectors.push_back(e);
    ik::forward_kinematics(model, q_clip, iws);
    problem.effectors[0].target_position = ik::effector_position(iws, e);
    Eigen::VectorXd q = model.neutral;
    const ik::Result r = ik::solve(model, problem, {}, iws, q);
    expect(q.allFinite(), "IK configuration finite");
    expect(r.status == ik::Status::Converged && r.errors[0].position < 1e-4, "IK reaches the target");
    // Retargeting onto the character itself by its preset, and a blend of the mid-clip pose
    // half with the rest pose.
    const retarget::BoneMap map =
        retarget::make_bone_map("auto", scene.skeleton, "CesiumMan", scene.skeleton, "CesiumMan");
    const retarget::RetargetResult rr = retarget::retarget_clip(scene, clip, scene, map);
    expect(map.source_preset == "cesium" && rr.clip.tracks.size() > 10, "retargeted through the cesium preset");
    blend::BlendingContext bctx;
    std::vector<Transform> blended(scene.skeleton.size());
    const blend::BlendingLayer layer{ws.locals, 0.5f, {}};
    blend::BlendingJob job;
    job.layers = {&layer, 1};
    job.rest = scene.skeleton.rest;
    job.threshold = 1;
    job.context = &bctx;
    job.output = blended;
    expect(job.run() && std::abs(blended.back().rotation.norm() - 1) < 1e-5f, "a blend runs");
    // A spring on the character's last joint and its parent, baked over the clip.
    Scene sprung = scene;
    Spring spring;
    const int last = scene.skeleton.size() - 1;
    for (int j : {scene.skeleton.parents[last], last}) {
      SpringJoint sj;
      sj.node = scene.node_of_joint[j];
      spring.joints.push_back(sj);
    }
    sprung.springs.springs.push_back(spring);
    check_spring_bones(sprung, "consumer");
    const procedural::SpringBoneModel springs(sprung);
    const Clip baked = procedural::bake_springs(sprung, springs, &clip, {});
    expect(springs.bones.size() == 1 && !baked.tracks.empty(), "a spring simulates");
    std::printf("consumer: animkit %s: %d joints, %lld vertices, IK %s (error %.2e)\n", version_string,
                scene.skeleton.size(), static_cast<long long>(p1.rows()), ik::to_string(r.status),
                r.errors[0].position);

#ifdef CONSUMER_FULL
    // Render: a small still of the character mid-clip.
    render::ClipVideoOptions vo;
    vo.width = 96;
    vo.height = 72;
    vo.still_time = clip.start_time() + 0.5f * clip.duration();
    const std::string png = out_dir + "/still.png";
    expect(render::write_clip_video(scene, &clip, png, vo) == 1, "one still rendered");
    expect(std::filesystem::file_size(png) > 100, "the PNG is written");
    // Mocap: markers synthesized from the clip, solved back (calibration-free: offsets known).
    mocap::SolveTakeInput in;
    in.scene = scene;
    in.set = mocap::make_bone_marker_set(scene.skeleton);
    in.markers = mocap::synthesize_markers(scene.skeleton, clip, in.set, 30);
    in.markers_file = "synthetic";
    mocap::SolveTakeOptions so;
    so.threads = 1;
    so.marker_up = 'y';
    so.metres_per_unit = 1;  // the procedural character is in metres (a Scene does not say, a file may)
    const mocap::SolveTakeResult solved = mocap::solve_take(std::move(in), so);
    expect(solved.report.frames > 10, "frames solved");
    expect(solved.report.mean_rms_error_m < 1e-3, "synthetic markers fit within 1 mm");
    std::printf("consumer: rendered %s; solved %d frames, marker RMS %.2e m\n", png.c_str(), solved.report.frames,
                solved.report.mean_rms_error_m);
#endif
  } catch (const animkit::InputError& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  } catch (const animkit::EnvironmentError& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return failures ? 1 : 0;
}
