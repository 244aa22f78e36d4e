"""The allocation of the channel demands, against the whole system solved by numpy."""
import numpy as np
import pytest

from auv_afhsmc.core.allocation import actuator_columns, allocate_kernel, work_size
from auv_afhsmc.core import schema
from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.dynamics import nominal_forces_kernel, pack_vehicle
from auv_afhsmc.core.vehicle import VehicleParams

PY, LAM, BETA, OM = 0.3, 0.8, 0.4, 2.0


def _model(vehicle: str) -> VehicleParams:
    """A shipped vehicle's nominal model; ``+sway``: the BlueROV2 Heavy with its lateral
    thrust (a fourth input, Y)."""
    name, _, extra = vehicle.partition('+')
    d = schema.section(run_config('case1', vehicle=name)['controller'], 'model')
    if extra:
        d = dict(d, B=list(np.eye(4).ravel()), actuator_limits=[40.0, 40.0, 40.0, 10.0],
                 actuator_lag=[0.1] * 4)
    return VehicleParams.from_dict(d)


def _allocate(model, nu, acc, coast=False):
    cols, sway, sigma_v = actuator_columns(model)
    n = model.n_act
    a, limited = np.zeros(n), np.zeros(3)
    allocate_kernel(pack_vehicle(model), nu, acc[0], acc[1], acc[2], BETA, PY, LAM, sigma_v,
                    OM, 1.0 if sway else 0.0, (cols[0], cols[2], cols[3], cols.get(1, 0)),
                    coast, a, limited, np.full(work_size(n), np.nan))
    return a, limited, sigma_v, sway


def _channels(model, nu, a, sigma_v):
    """The channels' rates (pivot surge, heave, yaw surface, sway) of commands ``a``."""
    nom = np.zeros(4)
    nominal_forces_kernel(pack_vehicle(model), nu, nom)
    nd = np.linalg.solve(model.M, nom + model.B @ a)
    return np.array([nd[0] - PY * nd[3], nd[2], LAM * nd[3] + BETA * sigma_v * nd[1], nd[1]])


@pytest.mark.parametrize('vehicle', ['paper', 'remus100', 'bluerov2_heavy',
                                     'bluerov2_heavy+sway'])
def test_within_the_limits_the_commands_solve_the_whole_system(vehicle):
    model = _model(vehicle)
    nu = np.array([0.2, -0.03, 0.01, 0.05])
    acc = np.array([0.01, -0.005, 0.002])
    a, limited, sigma_v, sway = _allocate(model, nu, acc)
    assert not limited.any()
    assert np.all(np.abs(a) < model.limits)
    got = _channels(model, nu, a, sigma_v)
    np.testing.assert_allclose(got[:3], acc, rtol=1e-9, atol=1e-12)
    if sway:
        assert np.isclose(got[3], -OM * nu[1], rtol=1e-9)
    # the whole (4 + n) x (4 + n) system, solved at once
    n = model.n_act
    A = np.zeros((4 + n, 4 + n))
    A[:4, :4], A[:4, 4:] = model.M, -model.B
    A[4, [0, 3]] = 1.0, -PY
    A[5, 2] = 1.0
    A[6, [1, 3]] = BETA * sigma_v, LAM
    b = np.zeros(4 + n)
    nominal_forces_kernel(pack_vehicle(model), nu, b[:4])
    b[4:7] = acc
    if sway:
        A[7, 1], b[7] = 1.0, -OM * nu[1]
    np.testing.assert_allclose(a, np.linalg.solve(A, b)[4:], rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('vehicle', ['paper', 'remus100', 'bluerov2_heavy'])
def test_a_surge_demand_past_the_limits_is_cut_and_the_other_channels_still_hold(vehicle):
    model = _model(vehicle)
    nu = np.array([0.1, 0.0, 0.0, 0.0])
    acc = np.array([50.0, 1e-3, 1e-3])
    a, limited, sigma_v, _ = _allocate(model, nu, acc)
    assert limited[0] == 1.0 and not limited[1:].any()
    assert np.all(np.abs(a) <= model.limits + 1e-9)
    got = _channels(model, nu, a, sigma_v)
    assert 0.0 < got[0] < acc[0]
    np.testing.assert_allclose(got[1:3], acc[1:], rtol=1e-9, atol=1e-12)


def test_a_demand_no_input_can_meet_is_held_at_the_limits():
    model = _model('paper')
    nu = np.zeros(4)
    a, limited, _, _ = _allocate(model, nu, np.array([0.0, 100.0, 100.0]))
    assert limited[1] == 1.0 and limited[2] == 1.0
    assert np.all(np.abs(a) <= model.limits + 1e-9)
    assert np.isclose(np.abs(a).max() / model.limits[np.abs(a).argmax()], 1.0)


def test_a_coast_leaves_the_propeller_off():
    model = _model('paper')
    cols, _, _ = actuator_columns(model)
    a, _, sigma_v, _ = _allocate(model, np.array([0.1, 0.0, 0.0, 0.05]),
                                 np.array([0.5, 0.0, 0.01]), coast=True)
    assert a[cols[0]] == 0.0
    assert np.isclose(_channels(model, np.array([0.1, 0.0, 0.0, 0.05]), a, sigma_v)[2], 0.01)
