"""One run of a study, measured: the core's closed loop and metrics, no ROS, no engine.

:func:`run_batch` is the engine's task: a list of runs (``spec.Study.run``), each simulated by
every law and measured into one row per (run, law) in the columns of :data:`COLUMNS`.
"""
from __future__ import annotations

import gc
import math
from typing import Any, Dict, List, Sequence, Tuple

from ..core.config import run_config
from ..core.metrics import criteria, DOFS, run_metrics
from ..core.simulation import simulate

#: the command axes of vehicles.md's rest figures (shares of the X, Z and N limits)
AXES = ('X', 'Z', 'N')
#: every column of a study's table: (name, type, what it holds); the inputs first
COLUMNS: Tuple[Tuple[str, str, str], ...] = (
    ('run', 'int64', 'run index of the design'),
    ('law', 'string', 'control law'),
    ('vehicle', 'string', 'vehicle level (a shipped name, familyS:J, envelope, perturbed)'),
    ('seed', 'int64', "the study's seed (run i draws from [seed, i])"),
    ('mass', 'float64', "plant's rigid-body mass [kg]"),
    ('setpoint_x', 'float64', 'set-point x [m]'),
    ('setpoint_y', 'float64', 'set-point y [m]'),
    ('setpoint_z', 'float64', 'set-point z, up [m]'),
    ('setpoint_psi', 'float64', 'set-point heading [rad]'),
    ('current_speed', 'float64', 'current speed [m/s]'),
    ('current_direction', 'float64', 'direction the current flows towards [rad]'),
    ('waves', 'string', 'waves level (off or its parameters)'),
    ('duration', 'float64', 'simulated time [s]'),
) + tuple(
    (f'{what}_{dof}', 'float64', f'{text} of {dof}')
    for what, text in (('settle', 'settling time, 5 % band [s] (null: never)'),
                       ('overshoot', 'overshoot [%]'),
                       ('final', 'mean error over the last 5 s [m, rad]'),
                       ('final_max', 'largest |error| over the last 5 s [m, rad]'))
    for dof in DOFS
) + (
    ('chattering', 'float64', "total variation of the commands per second [N/s, N m/s]"),
    ('settle_s', 'float64', 'latest settling time of the four DOFs [s] (null: never)'),
    ('final_pos_m', 'float64', 'largest final position error [m]'),
    ('final_psi_rad', 'float64', 'largest final heading error [rad]'),
    ('psi_overshoot_rad', 'float64', 'heading overshoot [rad]'),
) + tuple(
    (f'rest_{k}_{a}', 'float64', f'{text} of {a} over the last 30 s, share of its limit [-]')
    for k, text in (('rms', 'RMS'), ('p2p', 'peak-to-peak')) for a in AXES
) + (
    ('rest_rms_max', 'float64', 'largest of the rest RMS shares [-]'),
    ('criteria_ok', 'bool', "every criterion of vehicles.md holds"),
)
NAMES = tuple(c[0] for c in COLUMNS)


def _finite(v: Any) -> Any:
    """A metric as a float, None for a missing or non-finite one."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def evaluate(run: Dict[str, Any], law: str) -> Dict[str, Any]:
    """Simulate one run with one law and measure it: a row of :data:`COLUMNS`."""
    over = run['overrides']
    cfg = run_config('case1', overrides={'plant': over['plant'], 'trajectory':
                                         over['trajectory'],
                                         'controller': dict(over['controller'], law=law)},
                     vehicle=run['vehicle'])
    r = simulate(cfg, run['duration'])
    m = run_metrics(r.t, r.eta, r.t, r.eta_d, r.t, r.wrench)
    c = criteria(r.t, r.eta, r.eta_d, r.wrench, r.vehicle.limits,
                 overshoot=run['case1'], dofs=m)
    row: Dict[str, Any] = dict(run['inputs'], run=run['run'], law=law,
                               mass=float(cfg['plant']['vehicle.m']), duration=run['duration'])
    for dof in DOFS:
        row[f'settle_{dof}'] = _finite(m[dof]['settling_s'])
        row[f'overshoot_{dof}'] = _finite(m[dof]['overshoot_pct'])
        row[f'final_{dof}'] = _finite(m[dof]['final_error'])
        row[f'final_max_{dof}'] = _finite(m[dof]['final_abs_error_max'])
    row['chattering'] = _finite(m.get('chattering_total_per_s'))
    for k in ('settle_s', 'final_pos_m', 'final_psi_rad', 'psi_overshoot_rad'):
        row[k] = _finite(c[k])
    for k in ('rms', 'p2p'):
        for a, v in zip(AXES, c[f'rest_{k}']):
            row[f'rest_{k}_{a}'] = _finite(v)
    row['rest_rms_max'] = max(c['rest_rms'])
    row['criteria_ok'] = bool(c['ok'])
    return {k: row[k] for k in NAMES}


def run_batch(runs: Sequence[Dict[str, Any]], laws: Sequence[str]) -> List[Dict[str, Any]]:
    """The engine's task: every run of ``runs`` by every law, one row each.

    Python's cyclic garbage collector is paused for the task: in a Dask worker, whose heap is
    large, its passes over every object took a fifth of the time (a run is 60 ms without them,
    110 ms with); a run leaves no cycles behind, and the pause ends with the task.
    """
    paused = gc.isenabled()
    gc.disable()
    try:
        return [evaluate(run, law) for run in runs for law in laws]
    finally:
        if paused:
            gc.enable()
