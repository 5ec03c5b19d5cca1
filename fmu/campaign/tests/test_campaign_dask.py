"""The campaign on dask.distributed: equal to a serial run bit for bit, resumable, and a
killed worker loses nothing."""
import os
import signal

import pyarrow.parquet as pq
import pytest

from auvnav_campaign import run
from conftest import comparable, small


def rows(out):
    return pq.read_table(out / "runs.parquet").to_pylist()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The serial result of the 2 x 3 x 2 campaign every test here compares with."""
    from conftest import MISSION

    d = tmp_path_factory.mktemp("serial")
    f = d / "c.toml"
    f.write_text(small(seeds=2, sigmas="[0.02, 0.1, 0.3]"))
    r = run(f, MISSION, d / "out", serial=True, plots=False)
    assert r == {**r, "rows": 12, "ran": 12, "skipped": 0}
    return f, comparable(rows(d / "out"))


def test_two_worker_local_cluster_equals_serial_bit_for_bit(reference, fmu, tmp_path):
    f, serial = reference
    r = run(f, fmu, tmp_path / "out", workers=2)
    assert r["workers"] == 2 and r["ran"] == 12
    got = rows(tmp_path / "out")
    assert len({x["worker"] for x in got}) == 2, "both workers ran missions"
    assert comparable(got) == serial
    # summary and plots are there
    for name in ("summary.parquet", "summary.csv", "heatmap_rmse_h_conv.png", "cdf_err_h.png",
                 "rmse_vs_bound.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    s = pq.read_table(tmp_path / "out" / "summary.parquet").to_pylist()
    assert len(s) == 6 and all(p["runs"] == 2 for p in s)


class Stop(Exception):
    pass


def test_resume_skips_rows_already_in_the_output(reference, fmu, write, tmp_path):
    f, serial = reference
    out = tmp_path / "out"

    def interrupt(n, client):
        if n == 5:
            raise Stop  # the driver dies after 5 rows

    with pytest.raises(Stop):
        run(f, fmu, out, serial=True, on_row=interrupt, part_every=1, plots=False)
    r = run(f, fmu, out, serial=True, plots=False)
    assert (r["ran"], r["skipped"], r["rows"]) == (7, 5, 12)
    assert comparable(rows(out)) == serial
    # nothing left to do; a larger campaign (one more seed) runs only the new seed
    assert run(f, fmu, out, serial=True, plots=False)["ran"] == 0
    bigger = write(small(seeds=3, sigmas="[0.02, 0.1, 0.3]"), "bigger.toml")
    r = run(bigger, fmu, out, serial=True, plots=False)
    assert (r["ran"], r["skipped"], r["rows"]) == (6, 12, 18)
    got = comparable(rows(out))
    assert len(got) == 18 and all(got[k] == v for k, v in serial.items())


def test_a_worker_killed_mid_campaign_loses_nothing(reference, fmu, tmp_path):
    from auvnav_campaign.driver import local_cluster

    f, serial = reference
    killed = []

    def kill_one(n, client):
        if n == 2 and not killed:
            pids = client.run(os.getpid)  # worker address -> pid
            addr, pid = sorted(pids.items())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(addr)

    with local_cluster(2) as cluster:
        r = run(f, fmu, tmp_path / "out", scheduler=cluster.scheduler_address,
                on_row=kill_one, part_every=1, plots=False)
    assert killed, "a worker was killed"
    got = rows(tmp_path / "out")
    assert r["rows"] == 12 and len(got) == 12
    assert len({x["key"] for x in got}) == 12, "no row duplicated"
    assert comparable(got) == serial
