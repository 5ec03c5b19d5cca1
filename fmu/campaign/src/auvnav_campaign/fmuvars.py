"""The one place that knows the FMU's variable names.

Everything else in the package uses the logical names on the left; the names on the right are
looked up in the FMU's modelDescription.xml when a worker loads it, so a renamed variable costs
one line here and a missing one is an error naming it.
"""

# logical name -> FMU variable name
NAMES = {
    # parameters
    "scenario": "scenario.name",  # base scenario: paper, field, a resource file or a path
    "scenario_set": "scenario.set",  # TOML merged over the base scenario
    "seed": "seed",
    # outputs: truth, estimate, its standard deviations
    "truth_x": "truth.x",
    "truth_y": "truth.y",
    "truth_z": "truth.z",
    "est_x": "est.x",
    "est_y": "est.y",
    "est_z": "est.z",
    "sigma_x": "est.sigma.x",
    "sigma_y": "est.sigma.y",
    "sigma_z": "est.sigma.z",
    # the filter's counters (Integer)
    "accepted": "health.accepted",
    "rejected": "health.rejected",
}


def ranges(nbuoys=2):
    """Logical names of the slant-range outputs of buoy i (1-based, as the FMU numbers them):
    the range, its time stamp and the buoy position sent with the ping."""
    out = {}
    for i in range(1, nbuoys + 1):
        for part in ("r", "t", "x", "y", "z"):
            out[f"range{i}_{part}"] = f"range[{i}].{part}"
    return out


class MissingVariable(LookupError):
    """The FMU lacks a variable this package reads or writes."""


def resolve(model_description, nbuoys=2):
    """Maps every logical name to (value reference, type) using the FMU's modelDescription."""
    by_name = {v.name: v for v in model_description.modelVariables}
    wanted = dict(NAMES, **ranges(nbuoys))
    out = {}
    for logical, name in wanted.items():
        v = by_name.get(name)
        if v is None:
            raise MissingVariable(
                f"the FMU has no variable `{name}` (read as `{logical}`); "
                f"update auvnav_campaign/fmuvars.py"
            )
        out[logical] = (v.valueReference, v.type)
    return out
