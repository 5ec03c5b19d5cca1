"""python -m auvnav_campaign FILE --fmu FMU [--scheduler ADDRESS] [--workers N] [--out DIR]"""
import argparse
import pathlib
import sys

from . import driver, results, spec, worker


def main(argv=None):
    p = argparse.ArgumentParser(prog="auvnav_campaign", description=__doc__)
    p.add_argument("file", help="campaign TOML")
    p.add_argument("--fmu", required=True, help="AuvNavMission.fmu")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    p.add_argument("--out", help="output directory (default target/campaign/NAME)")
    p.add_argument("--serial", action="store_true", help="run in this process, no Dask")
    a = p.parse_args(argv)
    if a.workers < 1:
        p.error("--workers must be >= 1")
    try:
        out = a.out
        if out is None:
            name = spec.load(a.file, a.fmu).name
            out = pathlib.Path("target/campaign") / name
        r = driver.run(a.file, a.fmu, out, scheduler=a.scheduler, workers=a.workers,
                       serial=a.serial)
    except (spec.CampaignError, results.OutputMismatch, worker.MissionError) as e:
        print(f"campaign: {e}", file=sys.stderr)
        return 2
    rate = r["ran"] / r["seconds"] if r["ran"] and r["seconds"] > 0 else 0.0
    print(f"campaign: {r['rows']} rows in {out}/runs.parquet ({r['ran']} run now on "
          f"{r['workers']} worker(s) in {r['seconds']:.1f} s, {rate:.1f} runs/s; "
          f"{r['skipped']} already there)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
