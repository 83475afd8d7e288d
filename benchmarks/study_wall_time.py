"""Wall time of whole studies, as a user runs them: ``sprayer-drake study
FILE --no-cache`` (a cold run cache: every run simulated), report
included, into a fresh folder each time.

Each argument is ``LABEL=STUDY.yaml`` or ``LABEL=STUDY.yaml@SRC``, where
SRC is another checkout of the project whose package is imported instead
(e.g. a ``git worktree`` of the commit before a change, so a before/after
pair is measured the same day on the same machine). The studies are run
in turn, ``--repeat`` rounds, alternating, so a slow spell of a shared
host weighs on both; printed: each wall time, the best per label, per
run, and the ratio of each label's best to the first label's.
A study that finishes with failed runs (exit 1, e.g. the identified
field's optimized run, which rolls over) is timed all the same, and the
failed runs are counted.

    python benchmarks/study_wall_time.py \
        before=/tmp/before/studies/paper_2023.yaml@/tmp/before \
        after=studies/paper_2023.yaml [--workers 2] [--repeat 1]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml


def run_once(study: Path, src: str | None, workers: int) -> tuple[float, int]:
    """Wall time [s] of one cold study, and how many of its runs failed
    (exit 1: the study finished and reported them, which is still a study
    a user waits for; any other non-zero exit stops the benchmark)."""
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        started = time.perf_counter()
        result = subprocess.run(
            [
                sys.executable,
                "-m",
                "sprayer_drake.cli",
                "study",
                str(study),
                "--out",
                str(out),
                "--workers",
                str(workers),
                "--no-cache",
                "--no-progress",
            ],
            env=env,
            capture_output=True,
            text=True,
        )
        wall = time.perf_counter() - started
        failed = len(list(out.glob("runs/*/failed.json")))
    if result.returncode not in (0, 1) or (
        result.returncode == 1 and not failed
    ):
        sys.exit(
            f"{study}: exit {result.returncode}: "
            f"{result.stderr.strip().splitlines()[-1:]}"
        )
    return wall, failed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="+", metavar="LABEL=STUDY[@SRC]")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    entries = []
    for spec in args.studies:
        label, _, rest = spec.partition("=")
        path, _, src = rest.partition("@")
        runs = len(yaml.safe_load(Path(path).read_text())["runs"])
        entries.append((label, Path(path), src or None, runs))
    walls: dict[str, list[float]] = {label: [] for label, *_ in entries}
    for round_ in range(args.repeat):
        for label, path, src, runs in entries:
            wall, failed = run_once(path, src, args.workers)
            walls[label].append(wall)
            print(
                f"round {round_ + 1}: {label}: {wall:.1f} s "
                f"({runs} runs, {wall / runs:.1f} s per run"
                + (f"; {failed} failed, as reported" if failed else "")
                + ")",
                flush=True,
            )
    first = min(walls[entries[0][0]])
    print(f"\n| study | runs | best wall | per run | / {entries[0][0]} |")
    print("|---|---|---|---|---|")
    for label, _, _, runs in entries:
        best = min(walls[label])
        print(
            f"| {label} | {runs} | {best:.1f} s | {best / runs:.1f} s | "
            f"{best / first:.2f} |"
        )


if __name__ == "__main__":
    main()
