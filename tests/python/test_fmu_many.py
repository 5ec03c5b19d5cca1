"""Many runs in one process without memory growth; two instances on two threads independent."""
import resource

import numpy as np
from fmpy import simulate_fmu

from test_fmu_util import MISSION, FILTER, unzipped

RUNS = 1000


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def test_1000_simulate_fmu_calls_without_memory_growth():
    d, md = unzipped(MISSION)
    kw = dict(model_description=md, stop_time=0.1, output_interval=0.05, output=["est.x"])
    first = simulate_fmu(d, **kw)
    for _ in range(100):  # warm-up: allocator pools, ctypes caches
        simulate_fmu(d, **kw)
    before = rss_mb()
    for _ in range(RUNS - 101):
        r = simulate_fmu(d, **kw)
    grown = rss_mb() - before
    assert np.array_equal(r["est.x"], first["est.x"]), "every run the same"
    # One leaked instance is > 100 kB (the simulation and filter); 900 of them would be > 90 MB.
    print(f"RSS growth {grown:.2f} MB")
    assert grown < 8.0, f"RSS grew {grown:.1f} MB over {RUNS - 101} runs"


def test_two_instances_on_two_threads_are_independent():
    import dask  # pinned in requirements.txt: missing is a failure, not a skip
    d, md = unzipped(MISSION)

    def run(seed):
        return simulate_fmu(d, model_description=md, stop_time=20.0, output_interval=0.02,
                            start_values={"seed": seed, "init.sigma.pos": 1.0},
                            output=["truth.x", "est.x", "est.y"])

    seq = [run(1), run(2)]
    tasks = [dask.delayed(run)(s) for s in (1, 2)]
    par = dask.compute(*tasks, scheduler="threads", num_workers=2)
    for a, b in zip(seq, par):
        for n in ["truth.x", "est.x", "est.y"]:
            assert np.array_equal(a[n], b[n])
    assert not np.array_equal(par[0]["est.x"], par[1]["est.x"]), "different seeds differ"


def test_fresh_copy_per_run_unloads():
    """simulate_fmu(filename) extracts and loads a fresh copy of the library per run: it must
    unload (no threads, no thread-local destructors), or each run would keep a copy mapped."""
    from fmpy import read_model_description
    md = read_model_description(str(MISSION))
    kw = dict(model_description=md, stop_time=0.1, output_interval=0.05, output=["est.x"])
    for _ in range(10):
        simulate_fmu(str(MISSION), **kw)
    before = rss_mb()
    for _ in range(100):
        simulate_fmu(str(MISSION), **kw)
    grown = rss_mb() - before
    print(f"fresh-copy RSS growth {grown:.2f} MB")
    assert grown < 16.0, f"RSS grew {grown:.1f} MB over 100 fresh-copy runs"
