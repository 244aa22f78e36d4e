"""The metrics' definitions (docs/interfaces.md, "Metrics"), and agreement with the independent
checker ``shared/tools/mcap_metrics.py`` where it lies beside the checkout."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_afhsmc.core.metrics import FINAL_WINDOW, run_metrics

CHECKER = Path(__file__).resolve().parents[2] / 'shared' / 'tools' / 'mcap_metrics.py'


def _step_response(t: np.ndarray, tail: np.ndarray) -> np.ndarray:
    """x: a first-order step to 10 m; the other DOFs hold their set-point."""
    eta = np.zeros((len(t), 4))
    eta[:, 0] = 10.0 * (1.0 - np.exp(-t / 2.0)) + tail
    return eta


def test_settling_overshoot_and_final_error_of_a_known_response():
    t = np.arange(0.0, 40.0, 0.01)
    eta = _step_response(t, np.zeros_like(t))
    m = run_metrics(t, eta, np.array([0.0]), np.array([[10.0, 0.0, 0.0, 0.0]]))['x']
    # 5 % of 10 m: 10 exp(-t / 2) = 0.5 at t = 2 ln 20
    assert m['settling_s'] == pytest.approx(2.0 * np.log(20.0), abs=0.011)
    assert m['overshoot_pct'] == 0.0
    assert m['final_error'] == pytest.approx(-10.0 * np.mean(np.exp(-t[t >= t[-1] - 5.0] / 2)))


def test_final_error_is_the_mean_of_the_last_seconds_and_its_largest_error_is_kept():
    """A run still oscillating at its end: the mean (the checker's definition) is small, the
    largest error in the window is not, so a tolerance on it cannot pass the run as settled."""
    t = np.arange(0.0, 60.0, 0.01)
    wobble = np.where(t >= 40.0, 0.01 + 0.03 * np.sin(2.0 * np.pi * t / FINAL_WINDOW), 0.0)
    eta = _step_response(t, wobble)
    m = run_metrics(t, eta, np.array([0.0]), np.array([[10.0, 0.0, 0.0, 0.0]]))['x']
    assert m['final_error'] == pytest.approx(0.01, abs=5e-4)
    assert m['final_abs_error_max'] == pytest.approx(0.04, abs=5e-4)


@pytest.mark.skipif(not CHECKER.is_file(), reason=f'{CHECKER} is not beside this checkout')
def test_report_agrees_with_the_independent_checker(short_run):
    from auv_afhsmc.report import load_run
    run = load_run(str(short_run))
    ours = run_metrics(*run['pose'], *run['setpoint'])
    out = subprocess.run([sys.executable, str(CHECKER), str(short_run), '--json'],
                         capture_output=True, text=True, check=True, timeout=120).stdout
    theirs = json.loads(out)
    for dof in ('x', 'y', 'z', 'psi'):
        for key in ('overshoot_pct', 'final_error', 'final_abs_error_max', 'iae'):
            assert ours[dof][key] == pytest.approx(theirs[dof][key], rel=1e-6, abs=1e-9), \
                (dof, key)


def test_the_wave_band_keeps_the_fast_motion_and_drops_the_slow():
    from auv_afhsmc.core.metrics import wave_band_rms
    t = np.arange(0.0, 600.0, 0.01)
    e = np.column_stack([np.sin(2 * np.pi * t / 8.0) + 5.0 * np.sin(2 * np.pi * t / 200.0)
                         + 3.0, np.zeros_like(t)])
    rms = wave_band_rms(t, e)
    assert rms[0] == pytest.approx(1.0 / np.sqrt(2.0), rel=1e-3) and rms[1] == 0.0
