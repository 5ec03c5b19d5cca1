"""Bad campaign files are refused before any task runs, with a message naming the key; the
shipped campaigns are valid."""
import pytest

from auvnav_campaign import CampaignError, check, load, run
from conftest import CAMPAIGNS, small

GOOD = small()


def refused(write, fmu, tmp_path, text):
    """The message of the CampaignError that `run` raises for `text`; asserts no output."""
    out = tmp_path / "out"
    with pytest.raises(CampaignError) as e:
        run(write(text), fmu, out, serial=True)
    assert not out.exists(), "refused before any task ran"
    return str(e.value)


@pytest.mark.parametrize(
    "edit, key",
    [
        # unknown keys: campaign level, scenario level (named by the FMU), metric, parameter
        (lambda t: t.replace('step = 0.1', 'step = 0.1\nrepeat = 3'), "`repeat`"),
        (lambda t: t.replace("sensors.range.sigma", "sensors.range.sigmx"),
         "`grid.sensors.range.sigmx`"),
        (lambda t: t + '\n[set]\n"sensors.dvl.rate" = 1000.0\n', "`set.sensors.dvl.rate`"),
        (lambda t: t + '\n[set]\nsensors.dvl.rat = 10.0\n', "`set.sensors.dvl.rat`"),
        (lambda t: t.replace("sensors.range.sigma", "sensor.range.sigma"), "sensor"),
        (lambda t: t.replace('step = 0.1', 'step = 0.1\nmetrics = ["rmse", "nees_pos"]'),
         "`metrics.rmse`"),
        (lambda t: t + '\n[parameters]\n"init.sigma.size" = 1.0\n', "`parameters.init.sigma.size`"),
        (lambda t: t.replace('"buoys.separation"', '"buoys[2].fix_sigma"'),
         "`grid.buoys[2].fix_sigma`"),
        # empty grid, empty axis
        (lambda t: t[: t.index("[grid]")] + "[grid]\n", "`grid`"),
        (lambda t: t[: t.index("[grid]")], "`grid`"),
        (lambda t: t.replace("[0.05]", "[]"), "`grid.sensors.range.sigma`"),
        # bad types
        (lambda t: t.replace("seeds = 2", 'seeds = "2"'), "`seeds`"),
        (lambda t: t.replace("duration = 30.0", "duration = -30.0"), "`duration`"),
        (lambda t: t.replace("duration = 30.0", "duration = 30.05"), "`duration`"),
        (lambda t: t.replace("[0.05]", "0.05"), "`grid.sensors.range.sigma`"),
        (lambda t: t.replace("[0.05]", '[0.05, "high"]'), "`grid.sensors.range.sigma`"),
        (lambda t: t.replace("[0.05]", '["high"]'), "`grid.sensors.range.sigma`"),
        (lambda t: t.replace("[0.05]", "[-0.05]"), "`grid.sensors.range.sigma`"),
        (lambda t: t.replace("[40.0, 150.0]", "[40.0, -1.0]"), "`grid.buoys.separation`"),
        (lambda t: t + '\n[parameters]\n"init.sigma.pos" = "big"\n', "`parameters.init.sigma.pos`"),
        (lambda t: t + '\n[parameters]\nseed = 4\n', "`parameters.seed`"),
        (lambda t: t.replace('base = "paper"', 'base = "nowhere"'), "`base`"),
    ],
)
def test_bad_campaign_is_refused_naming_the_key(write, fmu, tmp_path, edit, key):
    msg = refused(write, fmu, tmp_path, edit(GOOD))
    assert key in msg, msg
    assert msg.startswith("c.toml: "), msg


def test_good_campaign_file_passes(write, fmu):
    c = load(write(GOOD), fmu)
    check(c, fmu)
    assert len(c.points()) == 2 and c.seed_list() == [1, 2]


@pytest.mark.parametrize("name", ["baseline-vs-noise.toml", "current-strength.toml"])
def test_shipped_campaigns_are_valid(fmu, name):
    c = load(CAMPAIGNS / name, fmu)
    check(c, fmu)
    assert len(c.points()) >= 4 and c.seeds >= 5
