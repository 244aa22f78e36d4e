"""The metrics' definitions (docs/interfaces.md, "Metrics"), and agreement with the independent
checker ``shared/tools/mcap_metrics.py`` where it lies beside the checkout."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_afhsmc.core.metrics import criteria, FINAL_WINDOW, hold, run_metrics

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


def test_the_criteria_from_a_runs_own_metrics_are_the_criteria():
    """criteria(dofs=...) takes a run_metrics of the same samples instead of computing the
    DOFs again (a study's row has both): the same figures; an N not quiet at rest fails."""
    t = np.arange(0.0, 180.0, 0.01)
    eta = _step_response(t / 15.0, np.zeros_like(t))           # x settles at 30 ln 20 s
    eta_d = np.tile([10.0, 0.0, 0.0, 0.0], (len(t), 1))
    wrench = np.zeros((len(t), 4))
    wrench[:, 3] = 0.1 * np.sin(t)                               # N not quiet at rest
    limits = (10.0, 10.0, 10.0)
    m = run_metrics(t, eta, t, eta_d, t, wrench)
    a = criteria(t, eta, eta_d, wrench, limits, dofs=m)
    assert a == criteria(t, eta, eta_d, wrench, limits)
    assert a['settle_s'] == pytest.approx(30.0 * np.log(20.0), abs=0.02) and not a['ok']
    assert a['rest_rms'][2] == pytest.approx(0.1 / np.sqrt(2) / 10.0, rel=0.02)


@pytest.fixture(scope='module')
def acceptance_runs(tmp_path_factory, short_run):
    """The recordings the acceptance figures come from: case 1's 120 s and case 2's 700 s
    (headless, the default law), with the window each is judged on; and the short run."""
    from auv_afhsmc.cli import main
    d = tmp_path_factory.mktemp('acceptance')
    runs = {'short': (str(short_run), (3.0, 6.0))}
    for case, duration, window in (('case1', 120, (90.0, 120.0)), ('case2', 700, (400.0, 700.0))):
        path = str(d / f'{case}.mcap')
        assert main(['sim', '--case', case, '--duration', str(duration), '--output', path]) == 0
        runs[case] = (path, window)
    return runs


@pytest.mark.skipif(not CHECKER.is_file(), reason=f'{CHECKER} is not beside this checkout')
@pytest.mark.parametrize('name', ['short', 'case1', 'case2'])
def test_report_agrees_with_the_independent_checker(acceptance_runs, name):
    """Every figure both compute, settling and chattering included, over the whole run and in
    the window (the commands' RMS and peak-to-peak at rest too)."""
    from auv_afhsmc.report import load_run, metrics_of
    path, window = acceptance_runs[name]
    ours = metrics_of(load_run(path), window)
    out = subprocess.run([sys.executable, str(CHECKER), path, '--json', '--window',
                          str(window[0]), str(window[1])],
                         capture_output=True, text=True, check=True, timeout=300).stdout
    theirs = json.loads(out)
    # settling, overshoot and the final errors are taken against the final set-point: a
    # figure of a step. Case 2's set-point moves the whole run, and there the checker's error
    # to it, e - (r - r_f), is y - 2 r + r_f where ours is y - r_f: no figure of the run
    # either way, so only the tracking figures are compared there (and z, which steps)
    step = ('settling_s', 'overshoot_pct', 'final_error', 'final_abs_error_max')
    moving = ('x', 'y', 'psi') if name == 'case2' else ()
    pairs = [((dof, key), ours[dof][key], theirs[dof][key])
             for dof in ('x', 'y', 'z', 'psi')
             for key in step + ('iae', 'itae', 'rms', 'step', 'window_rms', 'window_max_abs')
             if not (dof in moving and key in step)]
    w = theirs['wrench']
    pairs += [(('effort',), ours['effort'], w['effort'])]
    pairs += [(('chattering', k), ours['chattering_per_s'][k], w['chattering_per_s'][k])
              for k in 'XYZN']
    pairs += [(('max', k), ours['wrench_max_abs'][k], w['max_abs'][k]) for k in 'XYZN']
    pairs += [(('window', fig, k), ours['wrench_window'][fig][k], w['window'][fig][k])
              for fig in ('rms', 'peak_to_peak', 'chattering_per_s') for k in 'XYZN']
    assert len(pairs) == 4 * 10 - 4 * len(moving) + 1 + 4 + 4 + 12
    for what, a, b in pairs:
        if b is None:
            assert a is None, what
        else:
            assert a == pytest.approx(b, rel=1e-6, abs=1e-9), what
    if name == 'case1':                # the run settles: settling is compared as a number
        assert all(ours[dof]['settling_s'] is not None for dof in ('x', 'y', 'z', 'psi'))


def test_the_wave_band_keeps_the_fast_motion_and_drops_the_slow():
    from auv_afhsmc.core.metrics import wave_band_rms
    t = np.arange(0.0, 600.0, 0.01)
    e = np.column_stack([np.sin(2 * np.pi * t / 8.0) + 5.0 * np.sin(2 * np.pi * t / 200.0)
                         + 3.0, np.zeros_like(t)])
    rms = wave_band_rms(t, e)
    assert rms[0] == pytest.approx(1.0 / np.sqrt(2.0), rel=1e-3) and rms[1] == 0.0


def test_the_command_statistics_are_numpys_to_the_last_bit():
    rng = np.random.default_rng(3)
    t = np.arange(3001) * 0.01
    for w in (rng.normal(size=(3001, 4)) * [40.0, 0.0, 40.0, 10.0],
              np.cumsum(rng.normal(size=(3001, 4)), axis=0)):
        m = run_metrics(t, w, t, w, t, w)
        tv = np.sum(np.abs(np.diff(w, axis=0)), axis=0) / 30.0
        assert list(m['chattering_per_s'].values()) == list(tv)
        assert m['chattering_total_per_s'] == float(np.sum(tv))
        assert list(m['wrench_max_abs'].values()) == list(np.max(np.abs(w), axis=0))
    w[100, 2] = np.nan
    m = run_metrics(t, w, t, w, t, w)
    assert np.isnan(m['wrench_max_abs']['Z']) and np.isnan(m['chattering_per_s']['Z'])
    assert np.isfinite(m['wrench_max_abs']['N'])


def test_the_hold_of_rows_at_their_own_times_is_the_rows():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    ref = np.arange(8.0).reshape(4, 2)
    assert hold(t, ref, t) is ref
    np.testing.assert_array_equal(hold(t, ref, np.array([0.05, 0.25, 0.3])), ref[[0, 2, 3]])
    # repeated times are not a row per sample: the last row of a time holds
    tr = np.array([0.0, 0.1, 0.1, 0.3])
    np.testing.assert_array_equal(hold(tr, ref, tr), ref[[0, 2, 2, 3]])
