"""Runs a campaign: validation, the cluster, the tasks, the results and the plots."""
import pathlib
import re
import sys
import tempfile
import time
import zipfile

from . import results, spec, worker


def check(campaign, fmu_path):
    """Everything the FMU can refuse, before any task runs: the [parameters] against its
    modelDescription, and every grid point's scenario (initialised once on a local instance, so
    an unknown key, a wrong type or an out-of-range value is named by the FMU's validation).
    A refused point is narrowed down to the key that alone makes the FMU refuse it."""
    from fmpy import read_model_description

    spec.check_parameters(campaign, read_model_description(str(fmu_path)))
    m = worker.Mission(fmu_path, name="check")
    checked = {}

    def refusal(values, fixed):
        task = campaign.task(0, values, campaign.first_seed, fmu_path, fixed=fixed)
        if task["override"] not in checked:
            try:
                m.check(task)
                checked[task["override"]] = None
            except worker.MissionError as e:
                checked[task["override"]] = _fmu_reason(str(e))
        return checked[task["override"]]

    def refuse(section, key, value, why):
        return spec.CampaignError(
            f"{campaign.path.name}: `{section}.{key}` = {value!r}: refused by the FMU: {why}"
        )

    why = refusal({}, campaign.fixed)
    if why:
        for k, v in campaign.fixed.items():
            alone = refusal({}, {k: v})
            if alone:
                raise refuse("set", k, v, alone)
        raise spec.CampaignError(f"{campaign.path.name}: `set`: refused by the FMU: {why}")
    for values in campaign.points():
        why = refusal(values, campaign.fixed)
        if not why:
            continue
        for k, v in values.items():
            alone = refusal({k: v}, campaign.fixed)
            if alone:
                raise refuse("grid", k, v, alone)
        keys = ", ".join(f"`grid.{k}` = {v!r}" for k, v in values.items())
        raise spec.CampaignError(f"{campaign.path.name}: {keys}: refused by the FMU: {why}")


def _fmu_reason(message):
    """The FMU's reason without the call-site prefixes and the line number (of the merged
    scenario text, which the user never sees)."""
    message = re.sub(r" \(line \d+\)", "", message)
    for prefix in ("fmi2ExitInitializationMode: ", "with scenario.set: ", "scenario: "):
        if message.startswith(prefix):
            message = message[len(prefix):]
    return message


def package_zip(directory):
    """This package as a zip, uploaded to the workers (a remote worker needs only fmpy, numpy
    and dask installed)."""
    src = pathlib.Path(__file__).resolve().parent
    dst = pathlib.Path(directory) / "auvnav_campaign_pkg.zip"
    with zipfile.ZipFile(dst, "w") as z:
        for f in sorted(src.glob("*.py")):
            z.write(f, f"auvnav_campaign/{f.name}")
    return dst


def run(campaign_file, fmu_path, out, scheduler=None, workers=2, serial=False, progress=None,
        on_row=None, part_every=50, plots=True):
    """Runs the campaign's missing rows and rewrites runs.parquet, summary.* and the plots.

    scheduler: address of an existing Dask scheduler; otherwise a LocalCluster of `workers`
    processes (one thread each). serial: run in this process instead (the reference the
    distributed result must equal). on_row(n, client): called after each new row (tests).
    Returns a dict: rows, ran, skipped, seconds, workers.
    """
    fmu_path = pathlib.Path(fmu_path)
    campaign = spec.load(campaign_file, fmu_path)
    check(campaign, fmu_path)
    out = results.prepare(out, campaign)
    done = results.done_keys(out)
    all_tasks = campaign.tasks(fmu_path)
    order = [t["key"] for t in all_tasks]
    todo = [t for t in all_tasks if t["key"] not in done]
    t0 = time.perf_counter()
    writer = results.PartWriter(out, every=part_every)
    used = 0
    if todo:
        bar = _bar(len(all_tasks), len(all_tasks) - len(todo), campaign.name, progress)
        try:
            if serial:
                used = 1
                for n, task in enumerate(todo, 1):
                    writer.add(worker.run_task(task))
                    bar.update(1)
                    if on_row:
                        on_row(n, None)
            else:
                used = _distributed(campaign, todo, fmu_path, scheduler, workers, writer, bar,
                                    on_row)
        finally:
            writer.flush()
            bar.close()
    seconds = time.perf_counter() - t0
    rows = results.consolidate(out, order)
    rows = [r for r in rows if r["key"] in set(order)]
    results.summarise(out, rows, list(campaign.axes), campaign.metrics)
    if plots and rows:
        from . import plots as plotting

        plotting.all_plots(out, campaign, rows)
    return {"rows": len(rows), "ran": len(todo), "skipped": len(all_tasks) - len(todo),
            "seconds": seconds, "workers": used}


def _bar(total, initial, name, progress):
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=name, unit="run", file=sys.stderr,
                disable=(not sys.stderr.isatty()) if progress is None else not progress,
                smoothing=0.1)


def _distributed(campaign, todo, fmu_path, scheduler, workers, writer, bar, on_row):
    from distributed import Client, as_completed
    from distributed.diagnostics.plugin import UploadFile

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = local_cluster(workers)
        client = Client(cluster)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            # The FMU and this package travel through the cluster (a worker plugin, so a
            # worker restarted after a crash gets them too).
            fmu_copy = worker.copy_fmu(fmu_path, tmp)
            # Worker plugins only: Client.upload_file would also load the package into the
            # scheduler, which for a LocalCluster is this process.
            for f, load in ((package_zip(tmp), True), (fmu_copy, False)):
                client.register_plugin(UploadFile(str(f), load=load), name=f"auvnav-{f.name}")
            n_workers = len(client.scheduler_info()["workers"])
            for t in todo:
                t["fmu"] = fmu_copy.name
            futures = client.map(worker.run_task, todo, key=[_dask_key(t) for t in todo],
                                 retries=2, pure=False)
            seen, n = set(), 0
            for fut in as_completed(futures):
                row = fut.result()
                fut.release()
                if row["key"] in seen:
                    continue
                seen.add(row["key"])
                writer.add(row)
                bar.update(1)
                n += 1
                if on_row:
                    on_row(n, client)
            return n_workers
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def local_cluster(workers):
    """A LocalCluster of `workers` processes, one thread each, no dashboard, and no statistical
    profiler: the profiler keeps one stack summary per second for 1000 s per worker, memory
    that grows with the campaign's length and that a campaign never reads."""
    import dask
    from distributed import LocalCluster

    with dask.config.set({"distributed.worker.profile.enabled": False}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=None)


def _dask_key(task):
    import hashlib

    return "auvnav-run-" + hashlib.sha256(task["key"].encode()).hexdigest()[:20]
