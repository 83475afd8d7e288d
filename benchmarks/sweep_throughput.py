"""Throughput of a sweep on the Dask executor: 1 worker against 2 (or N).

Builds a grid sweep of ``--runs`` baseline runs (``--terrain``, default
``flat``, each ``--seconds`` simulated seconds; the points differ in the
rebound damping, so no two runs are the same), runs it on a
``distributed.LocalCluster`` with 1 worker and then with ``--workers``
workers (one thread per worker process, as ``sprayer-drake study
--executor dask``), each into a fresh folder, and prints the wall times,
the runs per minute and the ratio of the throughputs. The wall time
includes starting the cluster (a few seconds) and writing every run's
outputs, not the report; the start and stop of an idle cluster of the same
size is timed too and a second ratio printed without it. The metrics of
the two passes are compared byte for byte, as a check.

Run it on an otherwise idle machine (with N cores, up to N workers):

    python benchmarks/sweep_throughput.py [--runs 8] [--seconds 4]
        [--workers 2] [--terrain flat] [--keep DIR]
"""

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from sprayer_drake.study.runner import run_study
from sprayer_drake.study.spec import study_from_dict


def make_study(runs: int, seconds: float, terrain: str):
    dampings = [12000.0 + 1000.0 * i for i in range(runs)]
    return study_from_dict(
        {
            "name": "sweep_throughput",
            "defaults": {
                "suspension": "baseline",
                "terrain": terrain,
                "duration_s": seconds,
            },
            "sweep": {
                "id": "bench",
                "design": "list",
                "parameters": {"air_spring.damping_rebound_N_s_m": dampings},
            },
        },
        "<benchmark>",
    )


def timed(study, out: Path, workers: int) -> float:
    t0 = time.perf_counter()
    result = run_study(
        study,
        out,
        workers=workers,
        progress=False,
        report=False,
        executor="dask",
    )
    wall = time.perf_counter() - t0
    if result.failed:
        raise SystemExit(
            f"runs failed with {workers} worker(s): {result.failed}"
        )
    return wall


def cluster_start_s(workers: int) -> float:
    """Wall time to start and close an idle LocalCluster of ``workers``
    (what run_study spends on the cluster besides the runs)."""
    import logging

    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        memory_limit=0,
        silence_logs=logging.CRITICAL,
    )
    client = Client(cluster)
    client.close()
    cluster.close()
    return time.perf_counter() - t0


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument(
        "--seconds", type=float, default=4.0, help="simulated seconds per run"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--terrain", default="flat")
    parser.add_argument(
        "--keep",
        metavar="DIR",
        help="keep the outputs in DIR (default: a temporary folder, removed)",
    )
    args = parser.parse_args(argv)
    study = make_study(args.runs, args.seconds, args.terrain)
    root = Path(args.keep or tempfile.mkdtemp(prefix="sweep_throughput_"))
    try:
        print(
            f"{len(study.runs)} runs of {args.seconds:g} s on "
            f"{args.terrain}, Dask LocalCluster, one thread per worker"
        )
        one = timed(study, root / "workers_1", 1)
        start_one = cluster_start_s(1)
        print(
            f"  1 worker : {one:8.1f} s wall, "
            f"{60 * len(study.runs) / one:6.2f} runs/min "
            f"(cluster start/stop {start_one:.1f} s of it)"
        )
        many = timed(study, root / f"workers_{args.workers}", args.workers)
        start_many = cluster_start_s(args.workers)
        print(
            f"  {args.workers} workers: {many:8.1f} s wall, "
            f"{60 * len(study.runs) / many:6.2f} runs/min "
            f"(cluster start/stop {start_many:.1f} s of it)"
        )
        if many > start_many and one > start_one:
            print(
                f"throughput ratio without the cluster start/stop: "
                f"{(one - start_one) / (many - start_many):.2f}x"
            )
        same = all(
            (root / "workers_1" / "runs" / i / "metrics.json").read_bytes()
            == (
                root / f"workers_{args.workers}" / "runs" / i / "metrics.json"
            ).read_bytes()
            for i in study.run_ids
        )
        print(
            f"throughput ratio ({args.workers} workers / 1 worker): "
            f"{one / many:.2f}x; metrics identical: "
            f"{'yes' if same else 'NO'}"
        )
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
