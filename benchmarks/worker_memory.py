"""Memory of one study worker over a long sweep: RSS after each of N short
runs in one process (issue 33: Drake 1.58's nanobind bindings are known to
leak event and callback objects).

Each run is what a study's worker does for a task
(``study.worker.execute``: build the diagram, simulate, compute metrics,
write the run folder), on flat ground for ``--seconds`` of simulated
time, the damping varied so that no two runs are the same scenario. RSS
is read from /proc/self/status after each run. Writes ``rss.csv`` (run,
rss_mb, wall_s) and ``rss.png`` into ``--out`` and prints the growth over
the last 150 runs.

    python benchmarks/worker_memory.py [--runs 220] [--seconds 0.3] --out DIR
"""

import argparse
import csv
import tempfile
import time
from pathlib import Path

import numpy as np

from sprayer_drake.core.figure import new_figure, save_png
from sprayer_drake.study.worker import Task, execute


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=220)
    ap.add_argument("--seconds", type=float, default=0.3)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs_dir = Path(tempfile.mkdtemp(prefix="sd-soak-"))
    rows = []
    for k in range(args.runs):
        folder = runs_dir / f"run_{k:04d}"
        t0 = time.perf_counter()
        result = execute(
            Task(
                run_id=f"run_{k:04d}",
                scenario_input={
                    "terrain": "flat",
                    "duration_s": args.seconds,
                    "air_spring": {
                        "damping_rebound_N_s_m": 12000.0 + 10.0 * k
                    },
                },
                source="<soak>",
                folder=str(folder),
                study_name="soak",
            )
        )
        if result["status"] != "done":
            raise SystemExit(f"run {k} failed: {result['error']}")
        rows.append((k + 1, rss_mb(), time.perf_counter() - t0))
        if (k + 1) % 20 == 0:
            print(f"{k + 1} runs: RSS {rows[-1][1]:.1f} MB", flush=True)
    with open(out / "rss.csv", "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["run", "rss_mb", "wall_s"])
        writer.writerows(rows)
    run, rss, wall = (np.array(c) for c in zip(*rows))
    last = rss[-150:] if len(rss) >= 150 else rss
    growth = (last[-1] - last[0]) / last[0]
    slope = np.polyfit(run[-len(last) :], last, 1)[0]
    fig = new_figure(7, 3.5, layout="constrained")
    ax = fig.subplots()
    ax.plot(run, rss, lw=1.0)
    ax.axvspan(run[-len(last)], run[-1], color="C1", alpha=0.08, lw=0)
    ax.set_xlabel("runs in this worker")
    ax.set_ylabel("resident memory [MB]")
    ax.set_title(
        f"one worker, {len(run)} runs of {args.seconds:g} s on flat ground: "
        f"{100 * growth:+.1f} % over the last {len(last)} "
        f"({slope * 1000:.0f} kB per run)",
        fontsize=9,
    )
    ax.grid(True, alpha=0.3)
    save_png(fig, out / "rss.png")
    print(
        f"RSS after run 1 {rss[0]:.1f} MB, after run {len(run)} "
        f"{rss[-1]:.1f} MB; over the last {len(last)}: {last[0]:.1f} -> "
        f"{last[-1]:.1f} MB ({100 * growth:+.2f} %, {slope * 1000:.0f} kB "
        f"per run); median run {np.median(wall):.2f} s"
    )


if __name__ == "__main__":
    main()
