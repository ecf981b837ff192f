"""animkit batch: run one CLI verb over many files on a Dask cluster.

    animkit batch VERB --inputs GLOB|MANIFEST --out DIR [verb options]
                  [--scheduler tcp://HOST:PORT | --workers N] [--force] [--to EXT] [--json]

Each input is one task; a task runs the animkit command-line tool on its file (a subprocess:
the C++ code is the same one users run by hand, so a batch output is byte-identical to a
one-by-one run). Outputs are named after the input's stem, written atomically into DIR, and
recorded in DIR/manifest.jsonl as the items finish. See docs/SCALING.md.
"""
import argparse
import glob
import json
import logging
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import uuid

from ._cli import cli_path

# verb -> (default output extension, allowed extensions); convert has no default.
VERBS = {
    "solve": ("glb", ("glb", "gltf", "bvh", "mot")),
    "convert": (None, ("glb", "gltf", "bvh")),
    "render": ("png", ("png", "gif", "mp4")),
    "pose": ("json", ("json", "obj")),
}
MANIFEST = "manifest.jsonl"
TMP_PREFIX = ".animkit-tmp-"
ERROR_PREFIX = "animkit: error: "
# A task whose worker dies (SIGKILL, OOM) is rescheduled on another one; only when more than this
# many workers have died running it does its item fail (KilledWorker): a "poison" input.
ALLOWED_FAILURES = 3
# The "where" of an InputError: "line 12", "byte 40", "line 4, column 5", "frame 3", or a JSON
# path such as "animations[0].samplers[1].input".
_PLACE = re.compile(r"^(?:(?:line|byte|frame|column|node|offset)s? \d.*"
                    r"|[A-Za-z_]\w*(?:\[\d+\]|\.[A-Za-z_]\w*)+)$")


class UsageError(ValueError):
    """The command line or the call is wrong (exit code 2)."""


class BatchError(RuntimeError):
    """The batch cannot start: no inputs, unreadable manifest, no animkit tool (exit code 1)."""


def parse_error(message):
    """Split the CLI's "FILE: PLACE: PROBLEM" (or "FILE: PROBLEM") into a dict; best effort:
    a part that does not look like a file or a place stays in the problem."""
    parts = message.split(": ")
    file = place = None
    if len(parts) >= 2 and (re.search(r"\.\w+$", parts[0]) or "/" in parts[0]):
        file, parts = parts[0], parts[1:]
        if len(parts) >= 2 and _PLACE.match(parts[0]):
            place, parts = parts[0], parts[1:]
    return {"file": file, "place": place, "problem": ": ".join(parts), "message": message}


def _command(verb, src, tmp, stem, ext, options):
    """The CLI command for one item, and whether its stdout is the output (pose --json)."""
    target = os.path.join(tmp, f"{stem}.{ext}")
    if verb == "convert":
        return [verb, src, target, "--json", *options], False
    if verb == "solve":
        # One thread per item: the parallelism is the workers, and a worker's single Dask thread
        # should not compete with the other workers for the cores.
        threads = [] if any(o == "--threads" or o.startswith("--threads=") for o in options) \
            else ["--threads", "1"]
        return [verb, src, "--out", target, "--json", *threads, *options], False
    if verb == "pose" and ext == "json":
        return [verb, src, "--json", *options], True
    return [verb, src, "--out", target, *options], False


def _figures(verb, stdout):
    """Key figures of an item from the verb's --json stdout (convert, solve)."""
    if verb not in ("convert", "solve"):
        return {}
    try:
        report = json.loads(stdout)
    except ValueError:
        return {}
    keys = {"convert": ("nodes", "clips", "frames"),
            "solve": ("frames", "rate", "mean_rms_error_m", "max_error_m_overall", "solve_seconds", "seconds")}
    return {k: report[k] for k in keys[verb] if k in report}


def _item_environment():
    """A worker is one thread: the OpenMP runtime that Ceres' sparse solvers link would otherwise
    start a spinning thread per core in every item (measured: 20 % more time per item, and two
    workers slowing each other). Values the user set are kept."""
    env = dict(os.environ)
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        env.setdefault(name, "1")
    return env


def run_item(verb, src, out_dir, stem, ext, options, cwd, cli=None):
    """One item, on a worker: run the CLI into a fresh temp folder inside out_dir, then move
    each file it wrote into out_dir (os.replace: atomic; a retried item writes the same bytes,
    the CLI being deterministic). Returns the item's manifest record; a failing CLI is a
    "failed" record, not an exception, so that Dask does not retry a deterministic failure. A
    failure of the worker's environment (no CLI, out_dir not writable there) raises: Dask
    retries the task, maybe on another worker, and the client records it if that fails too."""
    start = time.monotonic()
    record = {"input": src, "outputs": [], "status": "failed", "error": None, "seconds": 0.0,
              "figures": {}}
    tmp = None
    try:
        cli = cli or cli_path()
        tmp = tempfile.mkdtemp(prefix=f"{TMP_PREFIX}{stem}-", dir=out_dir)
        args, stdout_is_output = _command(verb, src, tmp, stem, ext, options)
        # The caller's folder, so relative paths in verb options mean the same as for the
        # caller; a remote worker without that folder runs in its own.
        # Bytes: a pose's stdout is its output, kept exactly.
        proc = subprocess.run([cli, *args], cwd=cwd if os.path.isdir(cwd) else None,
                              capture_output=True, stdin=subprocess.DEVNULL, env=_item_environment())
        if proc.returncode != 0:
            stderr = proc.stderr.decode(errors="replace")
            lines = [l for l in stderr.splitlines() if l.startswith(ERROR_PREFIX)]
            if lines:
                message = lines[-1][len(ERROR_PREFIX):]
            elif proc.returncode < 0:
                message = f"{src}: animkit was killed by signal {-proc.returncode}"
            else:
                tail = " ".join(stderr.strip().splitlines()[-2:])
                message = f"{src}: animkit exited with code {proc.returncode}: {tail}"
            record["error"] = parse_error(message.replace(tmp, out_dir))
            return record
        if stdout_is_output:
            with open(os.path.join(tmp, f"{stem}.{ext}"), "wb") as f:
                f.write(proc.stdout)
        for name in sorted(os.listdir(tmp)):
            os.replace(os.path.join(tmp, name), os.path.join(out_dir, name))
            record["outputs"].append(os.path.join(out_dir, name))
        record.update(status="ok", figures=_figures(verb, proc.stdout))
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
        record["seconds"] = round(time.monotonic() - start, 3)
    return record


def find_inputs(inputs):
    """Input paths from a glob, or from a manifest (.txt: a path per line, # comments; .jsonl:
    an "input" field per line), relative paths relative to the manifest's folder."""
    if inputs.endswith((".txt", ".jsonl")) and os.path.isfile(inputs):
        base = os.path.dirname(inputs)
        paths = []
        try:
            with open(inputs) as f:
                for number, line in enumerate(f, 1):
                    line = line.strip()
                    if inputs.endswith(".jsonl"):
                        if not line:
                            continue
                        try:
                            line = json.loads(line)["input"]
                        except (ValueError, KeyError, TypeError):
                            raise BatchError(f'{inputs}: line {number}: expected a JSON object '
                                             f'with an "input" field')
                    elif not line or line.startswith("#"):
                        continue
                    paths.append(os.path.join(base, line))
        except OSError as e:
            raise BatchError(f"{inputs}: {e.strerror}")
    else:
        paths = sorted(glob.glob(inputs))
    if not paths:
        raise BatchError(f"{inputs}: no inputs (the pattern matches no file, or the manifest "
                         f"lists none)")
    return [os.path.abspath(p) for p in paths]


def _up_to_date(src, outputs):
    """All outputs exist and are newer than the input (a missing input is never up to date)."""
    try:
        mtime = os.stat(src).st_mtime_ns
        return all(os.stat(o).st_mtime_ns > mtime for o in outputs)
    except OSError:
        return False


def _connect(scheduler, workers):
    """A Client, and the LocalCluster it owns (None for an external scheduler)."""
    import dask
    import distributed
    if scheduler:
        client = distributed.Client(scheduler, timeout="30s")
        try:
            allowed = client.run_on_scheduler(lambda dask_scheduler:
                                              dask_scheduler.allowed_failures)
        except Exception:  # a scheduler that does not allow run_on_scheduler: no check
            allowed = ALLOWED_FAILURES
        if allowed < ALLOWED_FAILURES:
            print(f"animkit batch: warning: the scheduler reschedules a task only {allowed} "
                  f"time(s) after its worker dies; start it with "
                  f"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES={ALLOWED_FAILURES}",
                  file=sys.stderr)
        return client, None
    n = workers or os.cpu_count() or 1
    cluster = distributed.LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True,
        dashboard_address=None, silence_logs=logging.ERROR, host="127.0.0.1",
        # No dashboard; the small HTTP servers (health, metrics) of the scheduler and the
        # workers on free ports of this host only (the scheduler's would take 8787).
        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0",
                          "allowed_failures": max(ALLOWED_FAILURES, dask.config.get(
                              "distributed.scheduler.allowed-failures"))},
        worker_dashboard_address="127.0.0.1:0")
    client = distributed.Client(cluster)
    # Every worker up before the first task: tasks submitted while only one is up all queue on
    # it, and work stealing of tasks of unknown length is slow to move them (measured: a cold
    # 2-worker batch of 8 one-second items ran as on one worker).
    client.wait_for_workers(n, timeout=120)
    return client, cluster


def run(verb, inputs, out, options=(), to=None, scheduler=None, workers=None, force=False,
        progress=None):
    """Run `animkit VERB` on every input; returns the summary dict {"items", "ok", "failed",
    "skipped", "seconds", "manifest"}. progress: None shows a bar if stderr is a terminal.
    Raises UsageError for a wrong call, BatchError if the batch cannot start."""
    start = time.monotonic()
    if verb not in VERBS:
        raise UsageError(f"unknown verb {verb!r}: expected one of {', '.join(VERBS)}")
    default, allowed = VERBS[verb]
    ext = (to or default or "").lstrip(".").lower()
    if not ext:
        raise UsageError(f"{verb} needs --to EXT ({', '.join(allowed)})")
    if ext not in allowed:
        raise UsageError(f"{verb} cannot write .{ext}: --to is one of {', '.join(allowed)}")
    if scheduler and workers:
        raise UsageError("--scheduler and --workers exclude each other")
    options = list(options)
    paths = find_inputs(os.fspath(inputs))
    stems = {}
    for p in paths:
        stem = os.path.splitext(os.path.basename(p))[0]
        if stem in stems:
            raise UsageError(f"{stems[stem]} and {p} have the same stem {stem!r}: their outputs "
                             f"would collide in {out}")
        stems[stem] = p

    out = os.path.abspath(out)
    os.makedirs(out, exist_ok=True)
    manifest = os.path.join(out, MANIFEST)
    todo, records = [], []
    for stem, src in stems.items():
        target = os.path.join(out, f"{stem}.{ext}")
        if not force and _up_to_date(src, [target]):
            records.append({"input": src, "outputs": [target], "status": "skipped", "error": None,
                            "seconds": 0.0, "figures": {}})
        else:
            todo.append((stem, src))

    counts = {"ok": 0, "failed": 0, "skipped": len(records)}
    # The manifest is rewritten from scratch: skipped items first, then a line per item as it
    # finishes (flushed, so `tail -f` follows the batch).
    with open(manifest, "w") as log:
        def record(r):
            log.write(json.dumps(r) + "\n")
            log.flush()
        for r in records:
            record(r)
        if todo:  # a complete batch starts no cluster and runs nothing
            _run_tasks(verb, todo, out, ext, options, scheduler, workers, progress, record, counts)
    _remove_stale_temps(out)
    return {"items": len(paths), **counts, "seconds": round(time.monotonic() - start, 3),
            "manifest": manifest}


def _run_tasks(verb, todo, out, ext, options, scheduler, workers, progress, record, counts):
    from distributed import as_completed
    # Local workers run the tool this process would run; remote ones find their own.
    cli = None if scheduler else cli_path()
    client, cluster = _connect(scheduler, workers)
    try:
        batch_id = uuid.uuid4().hex[:8]
        cwd = os.getcwd()
        futures = {}
        for stem, src in todo:
            # retries: for an error of the task itself (a worker without the CLI, a shared file
            # system hiccup); a worker that dies is handled by the scheduler (allowed-failures).
            f = client.submit(run_item, verb, src, out, stem, ext, options, cwd, cli,
                              key=f"animkit-{verb}-{stem}-{batch_id}", pure=False, retries=2)
            futures[f] = src
        bar = _progress_bar(len(todo), progress)
        for f in as_completed(list(futures)):
            try:
                r = f.result()
            except Exception as e:  # KilledWorker (it killed too many workers), an OSError, …
                r = {"input": futures[f], "outputs": [], "status": "failed",
                     "error": _exception_error(futures[f], e), "seconds": 0.0, "figures": {}}
            f.release()
            counts[r["status"]] += 1
            record(r)
            if bar:
                bar.set_postfix(failed=counts["failed"], refresh=False)
                bar.update(1)
        if bar:
            bar.close()
    finally:
        client.close()
        if cluster:
            cluster.close()


def _exception_error(src, e):
    if isinstance(e, OSError) and e.filename:
        return parse_error(f"{e.filename}: {e.strerror or e}")
    return parse_error(f"{src}: {type(e).__name__}: {e}")


def _progress_bar(total, progress):
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm
    return tqdm(total=total, file=sys.stderr, unit="item", dynamic_ncols=True)


def _remove_stale_temps(out):
    """Temp folders left by a worker killed mid-item (its retry used a fresh one)."""
    for name in os.listdir(out):
        if name.startswith(TMP_PREFIX):
            shutil.rmtree(os.path.join(out, name), ignore_errors=True)


def _parser():
    p = argparse.ArgumentParser(
        prog="animkit batch", allow_abbrev=False,  # no prefix matching: verb options pass through
        description="Run one animkit verb over many files, in parallel on a Dask cluster.",
        epilog="Every other option is passed to the verb, e.g. `animkit batch solve --inputs "
               "'takes/*.trc' --out solved --skeleton subject.osim`. Outputs are DIR/STEM.EXT; "
               "DIR/manifest.jsonl records each item. A rerun skips items whose outputs are newer "
               "than their input. Exit code: 0 all ok, 1 some item failed, 2 usage error.")
    p.add_argument("verb", choices=list(VERBS), metavar="VERB",
                   help=f"the verb run on each input: {', '.join(VERBS)}")
    p.add_argument("--inputs", required=True, metavar="GLOB|MANIFEST",
                   help="a quoted glob, or a .txt (a path per line) / .jsonl (\"input\" fields) "
                        "manifest; relative paths are relative to the manifest's folder")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--to", metavar="EXT",
                   help="output format: convert glb|gltf|bvh (required); solve glb (default)|gltf|"
                        "bvh; render png (default)|gif|mp4; pose json (default)|obj")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="run on this Dask cluster (its workers must import animkit)")
    where.add_argument("--workers", type=int, metavar="N",
                       help="local worker processes (default: the number of cores)")
    p.add_argument("--force", action="store_true", help="redo items that are up to date")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    return p


def main(argv=None):
    parser = _parser()
    try:
        args, options = parser.parse_known_args(argv)
    except SystemExit as e:  # --help (0) or a usage error (2)
        return e.code
    if args.workers is not None and args.workers < 1:
        parser.print_usage(sys.stderr)
        print("animkit batch: error: --workers must be at least 1", file=sys.stderr)
        return 2
    for name in ("distributed", "tornado"):  # a worker lost is handled; no log noise
        logging.getLogger(name).setLevel(logging.CRITICAL)
    try:
        summary = run(args.verb, args.inputs, args.out, options=options, to=args.to,
                      scheduler=args.scheduler, workers=args.workers, force=args.force)
    except UsageError as e:
        print(f"animkit batch: error: {e}", file=sys.stderr)
        return 2
    except (BatchError, OSError) as e:
        print(f"animkit batch: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # finished items are in DIR and its manifest; a rerun goes on
        print("animkit batch: interrupted", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['items']} items: {summary['ok']} ok, {summary['failed']} failed, "
              f"{summary['skipped']} skipped in {summary['seconds']:.1f} s; "
              f"manifest {summary['manifest']}")
    if summary["failed"]:
        with open(summary["manifest"]) as f:
            failed = [r for r in map(json.loads, f) if r["status"] == "failed"]
        for r in failed[:10]:
            print(f"animkit batch: failed: {r['error']['message']}", file=sys.stderr)
        print(f"animkit batch: error: {summary['failed']} of {summary['items']} items failed "
              f"(see {summary['manifest']})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    # Run the module as animkit.batch, not __main__: the tasks' function must be importable
    # by that name on the workers.
    from animkit.batch import main as _main
    sys.exit(_main())
