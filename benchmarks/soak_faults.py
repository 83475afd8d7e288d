"""Soak with faults (issue 33, item 6): a sweep of N short runs on two
workers while worker processes are killed at random moments, then
``--resume`` until it exits 0; its ``metrics.csv`` must be byte-identical
to the same sweep run without faults.

A killer thread picks, every ``--kill-every`` seconds (uniform on
0.5–1.5 times that), one live worker process of the faulty study
(a child of the ``sprayer-drake`` process; psutil, which Dask brings) and
sends it SIGKILL. The study retries a run whose worker died once, then
records it as failed; the resume reruns the failed ones. Reports the runs,
the kills injected, the retries and failures the study recorded, the
resumes needed and the wall times.

    python benchmarks/soak_faults.py [--runs 100] [--kill-every 4] --out DIR
"""

import argparse
import json
import random
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil

STUDY = """\
name: soak
defaults: {{terrain: flat, duration_s: {seconds}}}
sweep:
  id: soak
  design: list
  parameters:
    air_spring.damping_rebound_N_s_m: [{values}]
"""


def study_cli(study: Path, out: Path, *extra) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sprayer_drake.cli",
            "study",
            str(study),
            "--out",
            str(out),
            "--workers",
            "2",
            "--no-progress",
            "--no-cache",
            *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def killer(process: subprocess.Popen, every: float, kills: list, stop):
    rng = random.Random(7)
    parent = psutil.Process(process.pid)
    while not stop.is_set():
        if stop.wait(every * rng.uniform(0.5, 1.5)):
            return
        try:
            workers = [
                c
                for c in parent.children(recursive=True)
                if "resource_tracker" not in " ".join(c.cmdline())
            ]
        except psutil.NoSuchProcess:
            return
        if workers:
            victim = rng.choice(workers)
            try:
                victim.send_signal(signal.SIGKILL)
                kills.append((time.time(), victim.pid))
            except psutil.NoSuchProcess:
                pass


def accounted(out: Path, expected: int) -> bool:
    """Every run of the sweep is in ``out`` once, as finished
    (``metrics.json``) or failed (``failed.json``), never both or
    neither, and ``metrics.csv`` has one row per run."""
    runs = sorted(p for p in (out / "runs").iterdir() if p.is_dir())
    kinds = [
        ((r / "metrics.json").exists(), (r / "failed.json").exists())
        for r in runs
    ]
    rows = (out / "metrics.csv").read_text().splitlines()[1:]
    ids = [row.split(",")[0] for row in rows]
    return (
        len(runs) == expected
        and all(done != failed for done, failed in kinds)
        and sorted(ids) == [r.name for r in runs]
    )


def outcome(out: Path) -> tuple[int, int]:
    """(runs retried, runs recorded failed) in ``out``."""
    retried = failed = 0
    for run in (out / "runs").iterdir():
        if (run / "failed.json").exists():
            failed += 1
        info = run / "run.json"
        if info.exists() and json.loads(info.read_text()).get("attempt") == 2:
            retried += 1
    return retried, failed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seconds", type=float, default=0.2)
    ap.add_argument("--kill-every", type=float, default=4.0)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    values = ", ".join(str(12000 + 50 * k) for k in range(args.runs))
    study = out / "soak.yaml"
    study.write_text(STUDY.format(seconds=args.seconds, values=values))

    t0 = time.perf_counter()
    clean = study_cli(study, out / "clean")
    clean.communicate()
    clean_wall = time.perf_counter() - t0
    if clean.returncode != 0:
        raise SystemExit(f"the fault-free sweep exited {clean.returncode}")

    kills: list = []
    t0 = time.perf_counter()
    stop = threading.Event()
    faulty = study_cli(study, out / "faulty")
    thread = threading.Thread(
        target=killer, args=(faulty, args.kill_every, kills, stop)
    )
    thread.start()
    faulty.communicate()
    stop.set()
    thread.join()
    faulty_wall = time.perf_counter() - t0
    retried, failed = outcome(out / "faulty")
    first_exit = faulty.returncode
    all_accounted = accounted(out / "faulty", args.runs)
    resumes = 0
    while True:
        resumed = study_cli(study, out / "faulty", "--resume")
        resumed.communicate()
        resumes += 1
        if resumed.returncode == 0 or resumes == 5:
            break
    resume_wall = time.perf_counter() - t0 - faulty_wall
    same = (out / "clean" / "metrics.csv").read_bytes() == (
        out / "faulty" / "metrics.csv"
    ).read_bytes()
    runs = len(list((out / "faulty" / "runs").iterdir()))
    report = {
        "runs": runs,
        "kills_injected": len(kills),
        "runs_retried": retried,
        "runs_failed_after_retry": failed,
        "faulty_exit_code": first_exit,
        "every_run_finished_or_failed_once": all_accounted,
        "resumes": resumes,
        "resume_exit_code": resumed.returncode,
        "clean_wall_s": round(clean_wall, 1),
        "faulty_wall_s": round(faulty_wall, 1),
        "resume_wall_s": round(resume_wall, 1),
        "metrics_csv_identical": same,
    }
    (out / "soak.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    if not (same and all_accounted and resumed.returncode == 0):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
