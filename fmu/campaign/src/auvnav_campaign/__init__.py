"""Monte Carlo and design campaigns over the auvnav mission FMU on dask.distributed."""
from .driver import check, run
from .spec import CampaignError, load

__all__ = ["CampaignError", "check", "load", "run"]
