"""The fifth law, Fossen's integral SMC (core/laws/ismc.py), added by the law contract alone:
it is in the schema and the law choice, and on the paper's vehicle it meets case 1's figures
and comes to rest."""
import numpy as np

from auv_afhsmc.core.config import plant_vehicle, run_config
from auv_afhsmc.core.control import channel_lags, FIELD_INDEX
from auv_afhsmc.core.laws import controller_schema, LAWS, make_law
from auv_afhsmc.core.metrics import criteria, run_metrics
from auv_afhsmc.core.schema import check
from auv_afhsmc.core.simulation import simulate

PAPER = {'x': 36.0, 'y': 46.0, 'z': 12.0, 'psi': 39.0}      # the paper's case 1 settling [s]


def test_the_registry_line_puts_ismc_in_the_schema_and_the_law_choice():
    schema = controller_schema()
    assert 'ismc' in LAWS and check(schema, 'law', 'ismc') is None
    assert {'ismc.lambda', 'ismc.lambda_z', 'ismc.w_max'} <= set(schema)
    law = make_law({'law': 'ismc', 'ismc.lambda_z': 50.0})
    # 2 lambda_z is bounded as the sliding laws' k2: by half over the heave lag at most
    assert 2.0 * law.constant('ismc.lambda_z') <= 0.5 / channel_lags(law.model)[1] + 1e-12
    assert law.state.size > make_law({'law': 'afhsmc'}).state.size     # its own integrals


def test_ismc_meets_case_1_on_the_papers_vehicle_and_comes_to_rest():
    cfg = run_config('case1', overrides={'controller': {'law': 'ismc'}})
    r = simulate(cfg, 180.0)
    m = run_metrics(r.t, r.eta, r.t, r.eta_d, r.t, r.wrench)
    for dof, limit in PAPER.items():
        assert m[dof]['settling_s'] is not None and m[dof]['settling_s'] <= limit, (dof, m[dof])
    assert m['psi']['overshoot_pct'] <= 0.75 * 21.67 and m['z']['overshoot_pct'] <= 5.0, m
    for dof, tol in (('x', 0.05), ('y', 0.05), ('z', 0.02), ('psi', 0.01)):
        assert m[dof]['final_abs_error_max'] <= tol, (dof, m[dof])
    c = criteria(r.t, r.eta, r.eta_d, r.wrench, plant_vehicle(cfg).limits, overshoot=True)
    assert c['ok'], c
    last = r.t >= r.t[-1] - 30.0
    assert np.all(r.wrench[last] == 0.0)
    assert r.diagnostics[last, FIELD_INDEX['resting']].min() == 1.0


def test_the_compiled_loop_runs_ismc_as_the_python_loop():
    cfg = run_config('case1', overrides={'controller': {'law': 'ismc'}})
    a, b = simulate(cfg, 8.0, compiled=True), simulate(cfg, 8.0, compiled=False)
    assert np.array_equal(a.wrench, b.wrench) and np.array_equal(a.eta, b.eta)
