"""Tracking a slowly moving set-point (the paper's case 2): the acceptance, the physical floor of
the wave motion, and the parts of the tracking guidance each doing its share."""
import numpy as np
import pytest

from auv_afhsmc.core.config import run_config
from auv_afhsmc.core.disturbance import Environment, EnvironmentParams
from auv_afhsmc.core.dynamics import wrap_angle
from auv_afhsmc.core.guidance import lever_floor, sway_mass
from auv_afhsmc.core.guidance.params import DESIGN
from auv_afhsmc.core.metrics import wave_band_rms
from auv_afhsmc.core.simulation import simulate
from auv_afhsmc.core.vehicle import default_vehicle

WINDOW = (100.0, 700.0)
CALM = {'current.speed': 0.0, 'current.gm_sigma': 0.0, 'waves.amplitude': [0.0] * 4}


def _errors(controller=None, plant=None):
    """Case 2 over 700 s: the origin's errors and the times within the RMS window."""
    over = {'controller': dict(controller or {}), 'plant': dict(plant or {})}
    r = simulate(run_config('case2', overrides=over), WINDOW[1])
    e = r.eta - r.eta_d
    e[:, 3] = wrap_angle(e[:, 3])
    m = (r.t >= WINDOW[0]) & (r.t <= WINDOW[1])
    return r.t[m], e[m]


def _rms(e):
    return np.sqrt(np.mean(e ** 2, axis=0))


@pytest.mark.parametrize('law', ('afhsmc', 'hsmc', 'smc', 'pid'))
def test_case2_meets_the_rms_goal_with_every_law(law):
    """Issue 3's acceptance: RMS over 100..700 s x, y <= 0.1 m, z <= 0.05 m (config/case2.yaml:
    a 0.1 m/s current towards 45 degrees and 2 N waves)."""
    _, e = _errors({'law': law})
    rms = _rms(e)
    assert rms[0] <= 0.1 and rms[1] <= 0.1 and rms[2] <= 0.05, rms


def test_case2_comes_within_4_cm_of_the_wave_floor_on_every_seed():
    """No input moves the pivot sideways: each seed's waves leave a floor (the pivot's free
    sway motion, less what a turn takes out of the body origin's). The law keeps within 4 cm of
    it in x and y on twelve seeds, those whose floor alone is near the goal included."""
    veh = default_vehicle()
    fx, fy = lever_floor(veh.M_inv, 0.0)
    for seed in range(2, 14):
        cfg = run_config('case2', overrides={'plant': {'seed': seed}})
        d = Environment(EnvironmentParams.from_plant(cfg['plant'])).wave_free_response_rms(
            1, sway_mass(veh.M_inv), WINDOW)
        _, e = _errors(plant={'seed': seed})
        rms = _rms(e)
        assert rms[0] <= fx * d + 0.04 and rms[1] <= fy * d + 0.04, (seed, d, rms)


def test_in_calm_water_case2_is_tracked_within_3_cm():
    _, e = _errors(plant=CALM)
    rms = _rms(e)
    assert rms[0] <= 0.03 and rms[1] <= 0.03, rms


def test_the_dither_is_what_steers_the_pivot_sideways(monkeypatch):
    """With the bow near psi_d, only the surge-yaw dither pushes the pivot sideways: without
    its acceleration (a design constant, set for this process) the calm case 2 is not
    tracked."""
    monkeypatch.setitem(DESIGN, 'track_a_share', 1e-6)
    _, e = _errors(plant=CALM)
    assert _rms(e)[1] > 0.5, _rms(e)


def test_the_turn_takes_the_sway_wave_out_of_the_body_origin(monkeypatch):
    """With the sway wave alone, the lever's turn cuts the origin's wave motion in y by a
    third or more, and in the plane (x and y together) by 15 % or more (0.74 at best, the part
    across the lever stays)."""
    sway = dict(CALM, **{'waves.amplitude': [0.0, 2.0, 0.0, 0.0]})
    t, e_on = _errors(plant=sway)
    monkeypatch.setitem(DESIGN, 'track_lever', 0.0)
    _, e_off = _errors(plant=sway)
    on, off = wave_band_rms(t, e_on), wave_band_rms(t, e_off)
    assert on[1] <= 0.67 * off[1], (on, off)
    assert np.hypot(on[0], on[1]) <= 0.85 * np.hypot(off[0], off[1]), (on, off)
