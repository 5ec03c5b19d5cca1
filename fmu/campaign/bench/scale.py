"""Scale figures of the campaign runner (a benchmark, not a test).

    python fmu/campaign/bench/scale.py [--fmu target/fmu/AuvNavMission.fmu] [--runs 40]
        [--duration 300] [--workers 1 2] [--big 10000 --big-duration 10]

For each worker count: a LocalCluster is started first (its start-up is not timed), then a
campaign of --runs missions of --duration s (step 0.1 s) runs through the same driver as
`cargo xtask campaign`; printed: runs/s, each worker's resident memory after its first few
missions and at the end. --big N additionally runs one N-run campaign of --big-duration s
missions on the largest worker count and prints its wall time and memory (flat memory over
many runs), and the wall time a campaign of N --duration-s missions would take at the
measured rate (an extrapolation, marked as such).
"""
import argparse
import json
import pathlib
import sys
import tempfile
import time

from auvnav_campaign import driver, worker

CAMPAIGN = """
name = "bench"
base = "paper"
duration = {duration}
step = 0.1
seeds = {seeds}
convergence_time = {conv}
metrics = ["rmse_h_conv", "nees_pos", "rejected", "diverged", "wall_time"]
[grid]
sensors.range.sigma = [0.01, 0.1]
"""


def campaign_file(d, runs, duration):
    p = pathlib.Path(d) / f"bench-{runs}-{duration}.toml"
    p.write_text(CAMPAIGN.format(duration=duration, seeds=max(1, runs // 2),
                                 conv=min(60.0, duration / 2)))
    return p


def measure(fmu, n_workers, runs, duration):
    from distributed import Client

    with tempfile.TemporaryDirectory() as d, driver.local_cluster(n_workers) as cluster, Client(
        cluster
    ) as client:
        f = campaign_file(d, runs, duration)
        early, timeline = {}, []
        marks = {2 * n_workers} | {runs * k // 4 for k in (1, 2, 3)}

        def on_row(n, c):
            if n in marks:  # the first: each worker has its FMU loaded and a few missions done
                rss = c.run(worker.rss_mb)
                if not early:
                    early.update(rss)
                timeline.append((n, sorted(round(v, 1) for v in rss.values())))

        t0 = time.perf_counter()
        r = driver.run(f, fmu, pathlib.Path(d) / "out", scheduler=cluster.scheduler_address,
                       on_row=on_row, plots=False, part_every=500)
        wall = time.perf_counter() - t0
        late = client.run(worker.rss_mb)
    return {
        "workers": n_workers, "runs": r["ran"], "mission_s": duration,
        "run_seconds": round(r["seconds"], 2), "wall_seconds": round(wall, 2),
        "runs_per_s": round(r["ran"] / r["seconds"], 2),
        "rss_mb_early": sorted(round(v, 1) for v in early.values()),
        "rss_mb_end": sorted(round(v, 1) for v in late.values()),
        "rss_mb_after_rows": timeline,
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--fmu", default="target/fmu/AuvNavMission.fmu")
    p.add_argument("--runs", type=int, default=40)
    p.add_argument("--duration", type=float, default=300.0)
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    p.add_argument("--big", type=int, default=0, help="runs of the large campaign (0: none)")
    p.add_argument("--big-duration", type=float, default=10.0)
    a = p.parse_args()
    results = []
    for n in a.workers:
        results.append(measure(a.fmu, n, a.runs, a.duration))
        print(json.dumps(results[-1]), flush=True)
    if len(results) >= 2:
        s = results[-1]["runs_per_s"] / results[0]["runs_per_s"]
        print(f"speed-up {results[0]['workers']} -> {results[-1]['workers']} workers: {s:.2f}x")
    best = results[-1]
    if a.big:
        big = measure(a.fmu, best["workers"], a.big, a.big_duration)
        print(json.dumps(big), flush=True)
    est = a.big or 10000
    print(f"extrapolated: {est} missions of {a.duration:g} s on {best['workers']} workers at "
          f"{best['runs_per_s']} runs/s = {est / best['runs_per_s'] / 60:.1f} min (not measured)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
