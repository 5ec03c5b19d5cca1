"""Monte Carlo and design campaigns over the auvnav mission FMU on dask.distributed.

The driver side (`run`, `load`, `check`) is imported on first use, so a worker that imports
`auvnav_campaign.worker` needs only numpy and fmpy (and distributed), not pyarrow, tomli-w or
matplotlib.
"""

__all__ = ["CampaignError", "check", "load", "run"]


def __getattr__(name):
    if name in ("run", "check"):
        from . import driver

        return getattr(driver, name)
    if name in ("load", "CampaignError"):
        from . import spec

        return getattr(spec, name)
    raise AttributeError(f"module 'auvnav_campaign' has no attribute {name!r}")
