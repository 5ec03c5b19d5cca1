"""A third importer: libcosim (OSP, via libcosimpy, built on FMI Library) runs both FMUs and
sees the same figures as fmpy. Skipped where libcosimpy (PyPI libcosimpy==0.0.6) is absent."""
import numpy as np
import pytest
from fmpy import simulate_fmu

from test_fmu_util import MISSION, FILTER, STATE, unzipped, vrs

import libcosimpy  # noqa: E402,F401  (pinned in requirements.txt: missing is a failure)
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

NS = 1_000_000_000


@pytest.mark.parametrize("fmu", [MISSION, FILTER], ids=lambda p: p.stem)
def test_libcosim_figures_equal_fmpy(fmu):
    d, md = unzipped(fmu)
    names = [n for n in [f"truth.{s}" for s in STATE] + [f"est.{s}" for s in STATE]
             + [f"est.sigma.{s}" for s in STATE] if n in vrs(md)]
    ex = CosimExecution.from_step_size(step_size=int(0.02 * NS))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="auv"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=10 * NS)
    cosim = np.array(obs.last_real_values(slave_index=idx,
                                          variable_references=[vrs(md)[n] for n in names]))
    r = simulate_fmu(d, model_description=md, stop_time=10.0, output_interval=0.02,
                     output=names)
    mine = np.array([r[n][-1] for n in names])
    assert np.all(np.isfinite(cosim))
    assert np.array_equal(cosim, mine), dict(zip(names, cosim - mine))
