"""The headless closed loop: plant + control law + trajectory, stepped like the ROS graph.

Each control period k at t_k = k * control_period:
1. the plant's output at t_k (pose, twist, applied wrench, disturbance);
2. the trajectory publishes when its period is due; the controller uses the latest reference
   (as the controller node does with the last /auv/setpoint);
3. the law computes the command, the plant holds it and integrates to t_{k+1}.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional

import numpy as np

from .control import ControlOutput, make_law
from .plant import Plant, PlantOutput
from .trajectory import Trajectory

StepHook = Callable[['StepRecord'], None]


@dataclass
class StepRecord:
    """What happened in one control period (passed to the recording hook)."""

    t: float
    plant: PlantOutput
    reference: Optional[tuple]      # (eta_d, eta_d_dot) when the trajectory published now
    held_reference: tuple           # the reference the controller used
    control: ControlOutput


@dataclass
class SimResult:
    """Time series of a run (one row per control period)."""

    t: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    eta_d: np.ndarray
    wrench: np.ndarray
    applied: np.ndarray
    disturbance: np.ndarray
    diagnostics: np.ndarray
    config: Dict[str, Any] = field(default_factory=dict)


def simulate(config: Mapping[str, Mapping[str, Any]], duration: float,
             hook: Optional[StepHook] = None,
             progress: Optional[Callable[[float], None]] = None) -> SimResult:
    """Run the closed loop for ``duration`` seconds [s] with a run configuration
    (``{'plant': {...}, 'controller': {...}, 'trajectory': {...}}``, see ``config.py``)."""
    plant = Plant(config.get('plant', {}))
    ctrl_cfg = dict(config.get('controller', {}))
    period = float(plant.params['control_period'])
    ctrl_cfg['rate'] = 1.0 / period
    law = make_law(ctrl_cfg)
    traj = Trajectory(config.get('trajectory', {}))
    traj_period = 1.0 / float(traj.params['rate'])
    steps = int(round(duration / period))
    rows: Dict[str, List[np.ndarray]] = {k: [] for k in (
        't', 'eta', 'nu', 'eta_d', 'wrench', 'applied', 'disturbance', 'diagnostics')}
    held = None
    next_ref = 0.0
    for k in range(steps + 1):
        t = k * period
        out = plant.output()
        published = None
        if held is None or t >= next_ref - 1e-9:
            published = traj.reference(t, out.eta)
            held = published
            next_ref += traj_period
        ctrl = law.step(t, out.eta, out.nu, held[0], held[1])
        plant.set_command(ctrl.wrench)
        if hook is not None:
            hook(StepRecord(t, out, published, held, ctrl))
        for name, v in (('t', t), ('eta', out.eta_true), ('nu', out.nu), ('eta_d', held[0]),
                        ('wrench', ctrl.wrench), ('applied', out.applied),
                        ('disturbance', out.disturbance), ('diagnostics', ctrl.diagnostics)):
            rows[name].append(v)
        if progress is not None and k % 500 == 0:
            progress(t)
        if k < steps:
            plant.advance(period)
    arrays = {k: np.array(v) for k, v in rows.items()}
    return SimResult(config=dict(config), **arrays)
