"""animkit.batch against a real Dask cluster (a scheduler and two workers on 127.0.0.1), and
against the embedded LocalCluster: outputs byte-identical to one-by-one CLI runs, a worker
killed mid-batch, a corrupt input, reruns, and the command line's usage errors."""
import concurrent.futures
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import animkit
from animkit import batch
from animkit._cli import cli_path

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data"
CMU = DATA / "bvh" / "cmu"
GAIT = DATA / "markers" / "opensim" / "gait2354_walk"
CLI = cli_path()
TAKES = 22

# distributed 2022.12 on Debian's tornado 6.2 warns; harmless, not ours.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


def cli(*args, **kwargs):
    """Run the CLI by hand (the reference a batch output must equal); its stdout."""
    return subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, timeout=120,
                          **kwargs).stdout


def parallel(fn, items):
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        return list(pool.map(fn, items))


def read_manifest(out):
    with open(Path(out) / "manifest.jsonl") as f:
        return {Path(r["input"]).name: r for r in map(json.loads, f)}


def no_temp_dirs(out):
    return not [p for p in Path(out).iterdir() if p.name.startswith(batch.TMP_PREFIX)]


@pytest.fixture(scope="session")
def takes(tmp_path_factory):
    """22 one-second takes: 20 from CMU 01_01 (seconds 0-20), 2 from 01_03."""
    if not (CMU / "01_03.bvh").is_file():
        pytest.skip(f"no CMU data in {CMU}")
    d = tmp_path_factory.mktemp("takes")
    slices = [(CMU / "01_01.bvh", s) for s in range(20)] + [(CMU / "01_03.bvh", s) for s in (3, 9)]
    parallel(lambda i: cli("convert", slices[i][0], d / f"take_{i:02d}.bvh",
                           "--start", slices[i][1], "--end", slices[i][1] + 1), range(TAKES))
    return sorted(d.glob("take_*.bvh"))


def slice_markers(src, dst, first, count):
    """Frames first..first+count-1 (0-based) of a marker file as a take of its own (a TRC), cut
    with the animkit module."""
    m = animkit.markers.load(str(src))
    part = animkit.markers.Markers(m.names, m.rate, m.positions[first:first + count],
                                   m.valid[first:first + count], units=m.source_units or "m")
    animkit.markers.save(str(dst), part)


def _wait(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


@pytest.fixture(scope="session")
def cluster(tmp_path_factory):
    """A scheduler and two one-thread workers (each with a nanny, which restarts it if killed),
    on 127.0.0.1, as separate process groups; yields (address, client). Always stopped."""
    from distributed import Client
    d = tmp_path_factory.mktemp("cluster")
    package_dir = str(Path(batch.__file__).parent.parent)
    env = dict(os.environ, ANIMKIT_CLI=CLI,
               PYTHONPATH=os.pathsep.join(filter(None, [package_dir,
                                                        os.environ.get("PYTHONPATH")])))
    procs, client = [], None

    def start(name, *args):
        log = open(d / f"{name}.log", "w")
        procs.append(subprocess.Popen([sys.executable, "-m", *args], env=env, cwd=d, stdout=log,
                                      stderr=subprocess.STDOUT, start_new_session=True))

    try:
        scheduler_file = d / "scheduler.json"
        # --idle-timeout and the workers' --death-timeout: should this process die without its
        # teardown, the cluster still goes away by itself.
        start("scheduler", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
              "--no-dashboard", "--dashboard-address", "127.0.0.1:0", "--idle-timeout", "300",
              "--scheduler-file", scheduler_file)
        _wait(lambda: scheduler_file.is_file() and scheduler_file.stat().st_size > 0, 60,
              "the scheduler")
        address = json.loads(scheduler_file.read_text())["address"]
        for i in range(2):
            start(f"worker{i}", "distributed.cli.dask_worker", address, "--nthreads", "1",
                  "--host", "127.0.0.1", "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                  "--name", f"w{i}", "--local-directory", d / f"w{i}", "--death-timeout", "60")
        client = Client(address, timeout=30)
        client.wait_for_workers(2, timeout=60)
        yield address, client
    finally:
        if client:
            client.close()
        for p in procs:  # the process group: nanny, worker and any CLI they left running
            try:
                os.killpg(p.pid, signal.SIGTERM)
                p.wait(timeout=15)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.wait(timeout=15)


def test_convert_matches_one_by_one_runs(takes, cluster, tmp_path):
    address, _ = cluster
    out = tmp_path / "out"
    summary = batch.run("convert", str(takes[0].parent / "take_*.bvh"), out, to="glb",
                        scheduler=address, progress=False)
    counts = (summary["items"], summary["ok"], summary["failed"], summary["skipped"])
    assert counts == (TAKES, TAKES, 0, 0)
    parallel(lambda t: cli("convert", t, tmp_path / f"{t.stem}.glb"), takes)
    manifest = read_manifest(out)
    assert len(manifest) == TAKES
    for t in takes:
        r = manifest[t.name]
        assert r["status"] == "ok" and r["error"] is None
        assert r["outputs"] == [str(out / f"{t.stem}.glb")]
        assert r["figures"]["frames"] == 121  # one second at 120 fps, both ends kept
        assert (out / f"{t.stem}.glb").read_bytes() == (tmp_path / f"{t.stem}.glb").read_bytes()
    expected = [f"{t.stem}.glb" for t in takes] + ["manifest.jsonl"]
    assert sorted(p.name for p in out.iterdir()) == sorted(expected)  # no temp folder left


def test_worker_killed_mid_batch(takes, cluster, tmp_path):
    """SIGKILL a busy worker once a few items are done: its item is rerun elsewhere, and every
    output still equals a one-by-one run (nothing lost, nothing half-written)."""
    address, client = cluster
    out = tmp_path / "out"
    options = ["--size", "96x72", "--fps", "10"]  # about 0.5 s an item: the kill lands mid-batch
    result = {}
    runner = threading.Thread(target=lambda: result.update(batch.run(
        "render", str(takes[0].parent / "take_*.bvh"), out, options=options, to="gif",
        scheduler=address, progress=False)))
    pids_before = client.run(os.getpid)
    runner.start()
    manifest = out / "manifest.jsonl"
    done = lambda: len(manifest.read_text().splitlines()) if manifest.is_file() else 0
    _wait(lambda: done() >= 3, 120, "three items")
    busy = [w for w, keys in client.processing().items() if keys]
    assert busy and done() < TAKES, "the batch should still be running"
    os.kill(pids_before[busy[0]], signal.SIGKILL)
    runner.join(timeout=180)
    assert not runner.is_alive()

    assert (result["ok"], result["failed"]) == (TAKES, 0)
    records = read_manifest(out)
    assert len(records) == TAKES and len(manifest.read_text().splitlines()) == TAKES
    assert all(r["status"] == "ok" for r in records.values())
    parallel(lambda t: cli("render", t, "--out", tmp_path / f"{t.stem}.gif", *options), takes)
    for t in takes:
        assert (out / f"{t.stem}.gif").read_bytes() == (tmp_path / f"{t.stem}.gif").read_bytes()
    assert no_temp_dirs(out)
    # The nanny restarted the killed worker: the cluster is whole again, with a new process.
    client.wait_for_workers(2, timeout=60)
    _wait(lambda: len(client.run(os.getpid)) == 2, 60, "two workers")
    assert pids_before[busy[0]] not in client.run(os.getpid).values()


def test_corrupt_input_fails_only_its_item(takes, cluster, tmp_path, capsys):
    address, _ = cluster
    lists = tmp_path / "lists"
    lists.mkdir()
    bad = lists / "bad.bvh"
    bad.write_bytes(takes[0].read_bytes()[:3000])  # cut in the middle of the hierarchy
    good = takes[:5]
    # A .txt manifest: comments, blank lines, paths relative to its folder.
    (lists / "inputs.txt").write_text("# five takes and a broken one\n\n" + "".join(
        f"{os.path.relpath(t, lists)}\n" for t in good) + "bad.bvh\n")
    out = tmp_path / "out"
    code = batch.main(["convert", "--inputs", str(lists / "inputs.txt"), "--out", str(out),
                       "--to", "glb", "--scheduler", address])
    assert code == 1
    err = capsys.readouterr().err
    assert "1 of 6 items failed" in err and f"failed: {bad}: line " in err
    records = read_manifest(out)
    assert len(records) == 6
    r = records["bad.bvh"]
    assert r["status"] == "failed" and r["outputs"] == []
    assert r["error"]["file"] == str(bad)
    assert r["error"]["place"].startswith("line ")
    assert r["error"]["problem"] and str(bad) in r["error"]["message"]
    assert all(records[t.name]["status"] == "ok" for t in good)
    expected = [f"{t.stem}.glb" for t in good] + ["manifest.jsonl"]
    assert sorted(p.name for p in out.iterdir()) == sorted(expected)


def test_rerun_skips_and_force_redoes(takes, cluster, tmp_path):
    address, _ = cluster
    some = takes[:6]
    (tmp_path / "inputs.jsonl").write_text("".join(json.dumps({"input": str(t)}) + "\n"
                                                   for t in some))
    out = tmp_path / "out"
    args = dict(options=["--start", "0.25", "--end", "0.5"], to="bvh", progress=False)
    inputs = str(tmp_path / "inputs.jsonl")
    assert batch.run("convert", inputs, out, scheduler=address, **args)["ok"] == 6
    outputs = [out / f"{t.stem}.bvh" for t in some]
    stamps = [o.stat().st_mtime_ns for o in outputs]
    contents = [o.read_bytes() for o in outputs]

    # Nothing to do: no scheduler is even contacted (this address has none).
    summary = batch.run("convert", inputs, out, scheduler="tcp://127.0.0.1:9", **args)
    assert (summary["items"], summary["skipped"], summary["ok"], summary["failed"]) == (6, 6, 0, 0)
    assert [r["status"] for r in read_manifest(out).values()] == ["skipped"] * 6
    assert [o.stat().st_mtime_ns for o in outputs] == stamps

    # An input newer than its output is redone, alone.
    os.utime(some[2], ns=(stamps[2] + 10**9, stamps[2] + 10**9))
    summary = batch.run("convert", inputs, out, scheduler=address, **args)
    assert (summary["ok"], summary["skipped"]) == (1, 5)
    assert read_manifest(out)[some[2].name]["status"] == "ok"

    summary = batch.run("convert", inputs, out, scheduler=address, force=True, **args)
    assert (summary["ok"], summary["skipped"]) == (6, 0)
    assert all(o.stat().st_mtime_ns > s for o, s in zip(outputs, stamps))
    assert [o.read_bytes() for o in outputs] == contents
    cli("convert", some[0], tmp_path / "ref.bvh", "--start", "0.25", "--end", "0.5")
    assert contents[0] == (tmp_path / "ref.bvh").read_bytes()


def test_pose_json_is_the_cli_stdout(takes, cluster, tmp_path):
    address, _ = cluster
    out = tmp_path / "out"
    summary = batch.run("pose", str(takes[0].parent / "take_0[0-2].bvh"), out,
                        options=["--frame", "10"], scheduler=address, progress=False)
    assert summary["ok"] == 3
    for t in takes[:3]:
        assert (out / f"{t.stem}.json").read_bytes() == cli("pose", t, "--json", "--frame", "10")


def test_solve_figures_and_relative_options(cluster, tmp_path, monkeypatch):
    """solve on TRC slices with the skeleton named relative to the caller's folder (the workers
    run in it); outputs equal `solve --threads 1` runs, figures come from its report."""
    if not (GAIT / "subject01_walk1.trc").is_file():
        pytest.skip(f"no OpenSim gait data in {GAIT}")
    address, _ = cluster
    for i, first in enumerate((0, 40)):
        slice_markers(GAIT / "subject01_walk1.trc", tmp_path / f"walk_{i}.trc", first, 60)
    monkeypatch.chdir(GAIT)
    out = tmp_path / "out"
    summary = batch.run("solve", str(tmp_path / "walk_*.trc"), out,
                        options=["--skeleton", "subject01_simbody.osim"], scheduler=address,
                        progress=False)
    assert summary["ok"] == 2
    for i in range(2):
        r = read_manifest(out)[f"walk_{i}.trc"]
        assert r["figures"]["frames"] == 60
        assert 0 < r["figures"]["mean_rms_error_m"] < 0.05
        assert r["figures"]["max_error_m_overall"] >= r["figures"]["mean_rms_error_m"]
        cli("solve", tmp_path / f"walk_{i}.trc", "--skeleton", "subject01_simbody.osim",
            "--threads", "1", "--out", tmp_path / f"ref_{i}.glb")
        assert (out / f"walk_{i}.glb").read_bytes() == (tmp_path / f"ref_{i}.glb").read_bytes()


def test_embedded_local_cluster(takes, tmp_path, capsys):
    out = tmp_path / "out"
    code = batch.main(["convert", "--inputs", str(takes[0].parent / "take_0[0-3].bvh"),
                       "--out", str(out), "--to", "bvh", "--workers", "2", "--json",
                       "--start", "0.25", "--end", "0.75"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert {k: summary[k] for k in ("items", "ok", "failed", "skipped")} == \
        {"items": 4, "ok": 4, "failed": 0, "skipped": 0}
    assert summary["manifest"] == str(out / "manifest.jsonl")
    for t in takes[:4]:
        cli("convert", t, tmp_path / f"{t.stem}.bvh", "--start", "0.25", "--end", "0.75")
        assert (out / f"{t.stem}.bvh").read_bytes() == (tmp_path / f"{t.stem}.bvh").read_bytes()


@pytest.mark.parametrize("argv, message", [
    (["explode", "--inputs", "x", "--out", "o"], "invalid choice"),
    (["convert", "--inputs", "{takes}", "--out", "o"], "convert needs --to"),
    (["render", "--inputs", "{takes}", "--out", "o", "--to", "glb"], "cannot write .glb"),
    (["pose", "--inputs", "{takes}", "--out", "o", "--workers", "2", "--scheduler", "tcp://h:1"],
     "not allowed with"),
    (["pose", "--inputs", "{takes}"], "--out"),
])
def test_usage_errors_exit_2(argv, message, takes, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = [a.replace("{takes}", str(takes[0].parent / "*.bvh")) for a in argv]
    assert batch.main(argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_duplicate_stems_exit_2(tmp_path, capsys):
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        (tmp_path / sub / "x.bvh").write_text("HIERARCHY\n")
    (tmp_path / "in.jsonl").write_text('{"input": "a/x.bvh"}\n{"input": "b/x.bvh"}\n')
    assert batch.main(["convert", "--inputs", str(tmp_path / "in.jsonl"), "--out",
                       str(tmp_path / "o"), "--to", "glb"]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "a" / "x.bvh") in err and str(tmp_path / "b" / "x.bvh") in err


def test_no_inputs_and_help(tmp_path, capsys):
    assert batch.main(["convert", "--inputs", str(tmp_path / "*.bvh"), "--out",
                       str(tmp_path / "o"), "--to", "glb"]) == 1
    assert "no inputs" in capsys.readouterr().err
    assert batch.main(["--help"]) == 0
    assert "--inputs" in capsys.readouterr().out


def test_parse_error():
    assert batch.parse_error("a/b.bvh: line 87: unexpected end of file") == {
        "file": "a/b.bvh", "place": "line 87", "problem": "unexpected end of file",
        "message": "a/b.bvh: line 87: unexpected end of file"}
    e = batch.parse_error("x.glb: animations[0].samplers[1].input: accessor out of range")
    assert (e["file"], e["place"]) == ("x.glb", "animations[0].samplers[1].input")
    e = batch.parse_error("x.trc: cannot open: No such file or directory")
    assert (e["file"], e["place"], e["problem"]) == \
        ("x.trc", None, "cannot open: No such file or directory")
    assert batch.parse_error("--time or --frame is required")["file"] is None


def test_run_item_without_the_tool_raises_for_a_retry(takes, tmp_path):
    """A worker's environment failing (here: no CLI) raises, so that Dask retries the task;
    nothing is left in the output folder either way."""
    with pytest.raises(FileNotFoundError):
        batch.run_item("convert", str(takes[0]), str(tmp_path), "take_00", "glb", [],
                       str(tmp_path), cli=str(tmp_path / "no-such-animkit"))
    assert list(tmp_path.iterdir()) == []
    r = batch.run_item("convert", str(tmp_path / "missing.bvh"), str(tmp_path), "missing", "glb",
                       [], str(tmp_path), cli=CLI)
    assert r["status"] == "failed" and r["error"]["file"] == str(tmp_path / "missing.bvh")
    assert list(tmp_path.iterdir()) == []
