"""Runs AuvNavMission.fmu once with fmpy for `cargo xtask demo` and prints its figures as JSON.

Usage: fmu_mission.py FMU SCENARIO SEED STOP_TIME
The position RMSE is taken over the communication points after t = 0, the samples an
in-process `model::mission::Mission` scores.
"""
import json
import sys
import time

import numpy as np
from fmpy import simulate_fmu

AXES = ["x", "y", "z"]


def main():
    fmu, scenario, seed, stop = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    outputs = [f"truth.{a}" for a in AXES] + [f"est.{a}" for a in AXES]
    start = time.perf_counter()
    r = simulate_fmu(fmu, start_values={"scenario.name": scenario, "seed": seed},
                     stop_time=stop, step_size=0.02, output_interval=0.02, output=outputs)
    wall = time.perf_counter() - start
    after = r["time"] > 0.0
    rmse = [float(np.sqrt(np.mean((r[f"est.{a}"][after] - r[f"truth.{a}"][after]) ** 2)))
            for a in AXES]
    print(json.dumps({"stop_time": float(r["time"][-1]), "samples": int(after.sum()),
                      "rmse": rmse, "wall_s": wall}))


if __name__ == "__main__":
    main()
