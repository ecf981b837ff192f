"""animkit from Python: the module against the CLI (to the last bit), analytic values and the
real assets the C++ tests use."""
import os
import signal
import subprocess
import sys
import threading
import time
import warnings

import numpy as np
import pytest

import animkit
from helpers import ROOT, SHARED, cli_json, read_png, run_cli

CESIUM = SHARED / "gltf" / "CesiumMan.glb"
FOX = SHARED / "gltf" / "Fox.glb"
BVH_0101 = SHARED / "bvh" / "cmu" / "01_01.bvh"
ARM26 = SHARED / "markers" / "opensim" / "arm26"


@pytest.fixture(scope="module")
def cesium():
    return animkit.load(str(CESIUM))


def test_scene_structure(cesium):
    s = cesium
    j = len(s.joints)
    assert j == 22 and s.parents.shape == (j,) and s.parents.dtype == np.int32
    assert all(p < i for i, p in enumerate(s.parents))  # parent before child
    assert s.rest.shape == (j, 4, 4) and s.rest.dtype == np.float32
    np.testing.assert_array_equal(s.rest[:, 3], np.tile([0, 0, 0, 1], (j, 1)))
    # rest_world is the rest composed down the hierarchy.
    world = s.rest_world
    for i, p in enumerate(s.parents):
        expect = s.rest[i] if p < 0 else world[p] @ s.rest[i]
        np.testing.assert_allclose(world[i], expect, atol=1e-5)
    (clip,) = s.clips
    assert clip.name == "animation_0" and clip.duration == pytest.approx(1.958333, abs=1e-5)
    assert {c["path"] for c in s.channels(0)} <= {"translation", "rotation", "scale"}
    prim = s.meshes[0]["primitives"][0]
    n = prim["positions"].shape[0]
    assert prim["positions"].dtype == np.float32 and prim["normals"].shape == (n, 3)
    assert prim["joints"].dtype == np.uint16 and prim["weights"].shape == prim["joints"].shape
    np.testing.assert_allclose(prim["weights"].sum(axis=1), 1, atol=1e-5)
    assert prim["indices"].max() < n
    assert not prim["positions"].flags.writeable  # a view into the scene


def test_views_keep_the_scene_alive():
    positions = animkit.load(str(CESIUM)).meshes[0]["primitives"][0]["positions"]
    import gc
    gc.collect()
    again = animkit.load(str(CESIUM)).meshes[0]["primitives"][0]["positions"]
    np.testing.assert_array_equal(positions, again)


SHARED_SCENES = sorted(p for p in list((SHARED / "gltf").rglob("*.gl*")) + list(SHARED.rglob("*.bvh"))
                       if "malformed" not in p.parts and p.suffix in (".glb", ".gltf", ".bvh"))


@pytest.mark.parametrize("path", SHARED_SCENES, ids=lambda p: p.name)
def test_sample_and_pose_agree_with_the_cli_to_the_last_bit(path):
    """Every shared glTF model and BVH file: world matrices of scene.sample and the posed
    vertices of scene.pose equal `animkit pose --json`'s numbers exactly, at three times of the
    first clip (or the rest pose)."""
    s = animkit.load(str(path))
    clip = s.clips[0] if s.clips else None
    times = [clip.start, clip.start + 0.37 * clip.duration, clip.end + 0.5] if clip else [0.0]
    world = s.sample(None, times)
    assert world.shape == (len(times), len(s.joints), 4, 4)
    for k, t in enumerate(times):
        j = cli_json("pose", path, "--time", repr(t), "--json")
        # The CLI prints 16 column-major floats per node (glTF's order), each exactly (as a double).
        cli_world = np.array([n["world"] for n in j["nodes"]], np.float64).reshape(-1, 4, 4).transpose(0, 2, 1)
        ours = world[k][s.joint_of_node].astype(np.float64)
        assert np.array_equal(ours, cli_world), f"t = {t}: max diff {np.abs(ours - cli_world).max()}"
        posed = s.pose(None, t)
        assert np.array_equal(posed["node_world"].astype(np.float64), cli_world)
        assert len(posed["meshes"]) == len(j["meshes"])
        for mine, theirs in zip(posed["meshes"], j["meshes"]):
            assert (mine["node"], mine["mesh"]) == (theirs["node"], theirs["mesh"])
            for pm, pt in zip(mine["primitives"], theirs["primitives"]):
                assert np.array_equal(pm["positions"].astype(np.float64).ravel(), np.array(pt["positions"]))


def test_dual_quaternion_pose_agrees_with_the_cli_to_the_last_bit(cesium):
    for skinning in ("dqs", "rigid"):
        posed = cesium.pose(0, 0.5, skinning=skinning)
        j = cli_json("pose", CESIUM, "--clip", 0, "--time", 0.5, "--skinning", skinning, "--json")
        for mine, theirs in zip(posed["meshes"], j["meshes"]):
            assert mine["node"] == theirs["node"]
            for pm, pt in zip(mine["primitives"], theirs["primitives"]):
                np.testing.assert_array_equal(pm["positions"].astype(np.float64).ravel(), np.array(pt["positions"]))


def test_local_trs_composes_to_the_world(cesium):
    r = cesium.sample(0, [0.3, 1.1], local=True)
    q = r["rotation"]
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1, atol=1e-6)  # unit quaternions
    for k in range(2):
        world = np.zeros((len(cesium.joints), 4, 4))
        for i, p in enumerate(cesium.parents):
            x, y, z, w = q[k, i]
            rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            local = np.eye(4)
            local[:3, :3] = rot * r["scale"][k, i]
            local[:3, 3] = r["translation"][k, i]
            world[i] = local if p < 0 else world[p] @ local
        np.testing.assert_allclose(world, r["world"][k], atol=1e-4)


def test_skin_on_plain_arrays_matches_pose(cesium):
    """animkit.skin with the palette built here in numpy (world · inverse bind) gives pose()'s vertices."""
    posed = cesium.pose(0, 0.8)
    prim = cesium.meshes[0]["primitives"][0]
    skin = cesium.skins[0]
    palette = posed["node_world"][skin["joints"]] @ skin["inverse_bind"]
    for method in ("lbs", "dqs"):
        positions, normals = animkit.skin(prim["positions"], prim["normals"], prim["joints"], prim["weights"],
                                          palette, method=method)
        expect = cesium.pose(0, 0.8, skinning=method)["meshes"][0]["primitives"][0]
        np.testing.assert_allclose(positions, expect["positions"], atol=2e-5)
        assert positions.dtype == np.float32 and normals.shape == positions.shape


def test_skin_analytic():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(50, 3)).astype(np.float32)
    joints = np.zeros((50, 4), np.uint16)
    joints[:, 1] = 1
    weights = np.tile(np.array([0.25, 0.75, 0, 0], np.float32), (50, 1))
    a = np.eye(4, dtype=np.float32)
    b = np.eye(4, dtype=np.float32)
    b[:3, 3] = [1, 2, 3]
    out, normals = animkit.skin(p, None, joints, weights, np.stack([a, b]))
    assert normals is None
    np.testing.assert_allclose(out, p + 0.75 * np.array([1, 2, 3], np.float32), atol=1e-6)
    rigid, _ = animkit.skin(p, None, joints, weights, np.stack([a, b]), method="rigid")
    np.testing.assert_allclose(rigid, p + np.array([1, 2, 3], np.float32), atol=1e-6)
    with pytest.raises(animkit.InputError) as e:
        animkit.skin(p, None, joints, weights, np.stack([a]))
    assert "palette" in e.value.problem
    with pytest.raises(ValueError):
        animkit.skin(p, None, joints, weights, np.stack([a, b]), method="nope")


def test_errors_carry_file_place_and_problem(tmp_path):
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "nodes": [{"children": [5]}]}')
    with pytest.raises(animkit.InputError) as e:
        animkit.load(str(bad))
    assert isinstance(e.value, ValueError)
    assert e.value.file == str(bad) and "nodes[0]" in e.value.place and e.value.problem
    # The same message as the CLI's.
    r = run_cli("info", bad, check=False)
    assert r.returncode == 1 and str(e.value) in r.stderr
    with pytest.raises(animkit.InputError) as e:
        animkit.load(str(CESIUM)).sample("no such clip", [0])
    assert e.value.place == "--clip" or "clip" in e.value.place


def test_warnings_are_python_warnings():
    m = animkit.markers.load(str(SHARED / "markers" / "cmu_01_01" / "01_01.c3d"))
    short = animkit.markers.Markers(m.names, m.rate, m.positions[:120], m.valid[:120], units="mm")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = animkit.mocap.solve(short, str(BVH_0101), str(ROOT / "data" / "markersets" / "cmu41_subject01.json"),
                                skeleton_units=0.0254 / 0.45, marker_up="z", threads=1)
    ours = [str(w.message) for w in caught if issubclass(w.category, animkit.AnimkitWarning)]
    assert any("RBAC-1" in w for w in ours), ours  # the one C3D marker the CMU set lacks
    assert r["rms_error"].shape == (120,)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        animkit.load(str(SHARED / "gltf" / "RiggedSimple.gltf"))
    assert not [w for w in caught if issubclass(w.category, animkit.AnimkitWarning)]


def test_acclaim_motion_with_its_skeleton(tmp_path):
    """An .amc with its .asf beside it (CMU's naming) poses as `animkit pose` does, to the last
    bit; asf= names a skeleton elsewhere and amc_fps= the rate (an AMC holds none)."""
    amc = SHARED / "markers" / "cmu_01_01" / "01_01.amc"
    s = animkit.load(str(amc))
    assert s.format == "Acclaim ASF/AMC" and [c.name for c in s.clips] == ["01_01"]
    t = 100 / 120
    j = cli_json("pose", amc, "--time", repr(t), "--json")
    cli_world = np.array([n["world"] for n in j["nodes"]], np.float64).reshape(-1, 4, 4).transpose(0, 2, 1)
    assert np.array_equal(s.sample(None, [t])[0][s.joint_of_node].astype(np.float64), cli_world)
    lone = tmp_path / "take_02.amc"
    lone.symlink_to(amc)
    with pytest.raises(animkit.InputError) as e:
        animkit.load(str(lone))
    assert "take.asf" in str(e.value) and "--asf" in str(e.value)
    slow = animkit.load(str(lone), asf=str(amc.parent / "01.asf"), amc_fps=60)
    assert abs(slow.clips[0].duration - 2750 / 60) < 1e-3


def test_markers_load_and_round_trip(tmp_path):
    m = animkit.markers.load(str(SHARED / "markers" / "cmu_01_01" / "01_01.c3d"))
    assert len(m.names) == 42 and m.rate == 120 and m.first_frame == 40
    assert m.positions.shape == (2751, 42, 3) and m.positions.dtype == np.float64
    assert m.valid.shape == (2751, 42) and (~m.valid).sum() == 2773  # the manifest's gap count
    assert np.isnan(m.positions[~m.valid]).all() and np.isfinite(m.positions[m.valid]).all()
    part = animkit.markers.Markers(m.names, m.rate, m.positions[100:160], m.valid[100:160], first_frame=140)
    animkit.markers.save(str(tmp_path / "part.trc"), part)
    back = animkit.markers.load(str(tmp_path / "part.trc"))
    assert back.names == m.names and back.first_frame == 140
    np.testing.assert_array_equal(back.valid, part.valid)
    np.testing.assert_allclose(back.positions[back.valid], part.positions[part.valid], atol=1e-6)  # TRC keeps µm


def test_mocap_solve_agrees_with_the_cli(tmp_path):
    trc, osim = ARM26 / "arm26_elbow_flex.trc", ARM26 / "arm26.osim"
    r = animkit.mocap.solve(str(trc), str(osim), threads=1, ball_joints=True)
    frames = animkit.markers.load(str(trc)).positions.shape[0]
    assert r["rms_error"].shape == (frames,) and r["max_error"].shape == (frames,)
    assert np.all(r["rms_error"] <= r["max_error"] + 1e-12)
    cli = cli_json("solve", trc, "--skeleton", osim, "--ball-joints", "--threads", 1, "--json")
    for key in ("frames", "mean_rms_error_m", "max_error_m_overall", "markers"):
        assert r["report"][key] == cli[key], key
    assert r["report"]["mean_rms_error_m"] < 1e-4  # the markers were made from the model: they fit
    # By default a model is solved in its own coordinates, as the CLI does: the same figures,
    # the coordinates (degrees) and the .mot text.
    c = animkit.mocap.solve(str(trc), str(osim), threads=1)
    cli = cli_json("solve", trc, "--skeleton", osim, "--threads", 1, "--json")
    for key in ("frames", "mean_rms_error_m", "max_error_m_overall", "markers"):
        assert c["report"][key] == cli[key], key
    assert c["coordinate_names"] == ["r_shoulder_elev", "r_elbow_flex"]
    assert c["configurations"].shape == (frames, 2)
    assert c["mot"].startswith("Coordinates\n") and "inDegrees=yes" in c["mot"]
    assert c["report"]["mean_rms_error_m"] < 1e-3  # two hinges fit as OpenSim's solution does (0.6 mm)
    with pytest.raises(animkit.InputError, match="ball_joints=True"):
        animkit.mocap.solve(str(trc), str(osim), bone_scales=True)
    out = tmp_path / "arm.glb"
    r["scene"].save(str(out))
    assert animkit.load(str(out)).clips[0].duration == pytest.approx((frames - 1) / animkit.markers.load(str(trc)).rate,
                                                                       abs=1e-4)


def test_ik_chain_reaches_its_target():
    model = animkit.ik.Model.from_chain(str(ROOT.parent / "shared" / "bench" / "ik" / "chains.json"), "ur5")
    tip = model.joints.index("tip")
    q = model.neutral.copy()
    q[:] = 0.3
    goal = model.fk(q)[tip][:3, 3]
    r = model.solve({"tip": goal})
    assert r["status"] == "converged" and r["errors"][0, 0] < 1e-5
    np.testing.assert_allclose(model.fk(r["q"])[tip][:3, 3], goal, atol=1e-5)
    assert model.within_limits(r["q"])
    with pytest.raises(animkit.InputError):
        model.solve({"no_such_joint": goal})


def test_ik_on_a_scene_skeleton(cesium):
    model = animkit.ik.Model.from_scene(cesium)
    j = model.joints.index("Skeleton_arm_joint_R__3_")  # the right wrist
    rest = model.fk(model.neutral)
    goal = rest[j][:3, 3] + np.array([0.0, 0.05, 0.05])
    r = model.solve([{"joint": j, "position": goal}], solver="dls")
    assert r["status"] == "converged"
    np.testing.assert_allclose(model.fk(r["q"])[j][:3, 3], goal, atol=1e-4)
    quats = r["q"].reshape(-1, 4)  # ball joints: unit quaternions
    np.testing.assert_allclose(np.linalg.norm(quats, axis=1), 1, atol=1e-9)


def test_render_is_the_clis_png(cesium, tmp_path):
    img = animkit.render(cesium, 0, 0.5, size=(96, 72))
    assert img.shape == (72, 96, 3) and img.dtype == np.uint8
    run_cli("render", CESIUM, "--clip", 0, "--time", 0.5, "--size", "96x72", "--out", tmp_path / "r.png")
    np.testing.assert_array_equal(img, read_png(tmp_path / "r.png"))
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20  # a shaded figure, not a blank


def test_render_views_and_follow_are_the_clis(cesium, tmp_path):
    side = animkit.render(cesium, 0, 0.5, size=(96, 72), view="side", follow="root")
    run_cli("render", CESIUM, "--clip", 0, "--time", 0.5, "--size", "96x72", "--view", "side", "--follow", "root",
            "--out", tmp_path / "s.png")
    np.testing.assert_array_equal(side, read_png(tmp_path / "s.png"))
    assert not np.array_equal(side, animkit.render(cesium, 0, 0.5, size=(96, 72)))
    with pytest.raises(animkit.InputError) as e:
        animkit.render(cesium, 0, 0.5, size=(96, 72), view="below")
    assert e.value.place == "view"


def test_plot_tracks_in_euler_angles_or_quaternions(cesium):
    node = "Skeleton_torso_joint_1"
    euler = animkit.plot.tracks(cesium, node, 0, scale=1)
    quat = animkit.plot.tracks(cesium, node, 0, scale=1, rotations="quaternion", start=0.5, end=1.0)
    assert euler.ndim == 3 and quat.ndim == 3 and not np.array_equal(euler, quat)
    with pytest.raises(animkit.InputError):
        animkit.plot.tracks(cesium, node, 0, rotations="matrix")


def test_plot_interpolants(tmp_path):
    img = animkit.plot.interpolants([0, 1, 2, 3], [0, 1, 0, 1], scale=1)
    assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8
    animkit.plot.interpolants([0, 1, 2, 3], [0, 1, 0, 1], path=str(tmp_path / "p.svg"))
    assert (tmp_path / "p.svg").read_text().startswith("<")


def test_threads_share_nothing(cesium):
    """Calls release the GIL: two threads sampling at once get what one thread gets."""
    times = np.linspace(0, 2, 400)
    expect = cesium.sample(0, times)
    out = [None, None]

    def work(k):
        out[k] = cesium.sample(0, times)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, expect)


def test_ctrl_c_interrupts_a_long_solve():
    """SIGINT during a long solve raises KeyboardInterrupt in the solving call (well before it ends)."""
    code = f"""
import sys, animkit
print("ready", flush=True)
try:
    animkit.mocap.solve({str(SHARED / 'markers' / 'cmu_01_01' / '01_01.c3d')!r}, {str(BVH_0101)!r},
                        {str(ROOT / 'data' / 'markersets' / 'cmu41_subject01.json')!r},
                        skeleton_units={0.0254 / 0.45!r}, smooth=True, threads=1)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
"""
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=env)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(2.0)  # loading and calibrating; the smoothing pass takes far longer
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=120)
    finally:
        p.kill()
    assert "interrupted" in out, out + err
