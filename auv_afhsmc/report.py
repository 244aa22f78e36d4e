"""``auv-afhsmc report``: metrics and plots of a recording, from the file alone."""
from __future__ import annotations

import json
import os
from typing import Any, Dict, Optional, Sequence

import numpy as np
from rclpy.serialization import deserialize_message

from .core.bag import read_bag
from .core.control import FIELD_INDEX, STATE_FIELDS
from .core.estimator import TOPIC as ESTIMATE_TOPIC
from .core.metrics import DOFS, estimate_errors, estimation_metrics, run_metrics, table
from .ros import convert
from .ros.messages import message_class


def load_run(path: str, namespace: str = '/auv') -> Dict[str, Any]:
    """Decode a recording into arrays: t, eta, setpoint, wrenches, controller state.

    :raises BagError: for a missing or unreadable file.
    :raises ValueError: when the file has no pose or set-point messages of the namespace.
    """
    bag = read_bag(path)
    ns = '/' + namespace.strip('/')
    series: Dict[str, list] = {}
    for m in bag.messages:
        if not m.topic.startswith(ns + '/'):
            continue
        rel = m.topic[len(ns) + 1:]
        cls = message_class(m.type_name)
        if cls is None:
            continue
        msg = deserialize_message(m.data, cls)
        if rel in ('pose', 'setpoint'):
            row = convert.pose_from_msg(msg)
        elif rel in ('cmd_wrench', 'applied_wrench', 'disturbance'):
            row = convert.wrench_from_msg(msg)
        elif rel == 'twist':
            row = convert.twist_from_msg(msg)
        elif rel == ESTIMATE_TOPIC:
            # eta and the covariance of x, y, z, yaw (rows and columns 0, 1, 2, 5 of the pose's)
            c = np.array(msg.pose.covariance).reshape(6, 6)[np.ix_((0, 1, 2, 5), (0, 1, 2, 5))]
            row = np.concatenate((convert.odom_from_msg(msg)[0], c.ravel()))
        elif rel == 'controller/state':
            row = np.array(msg.data)
            if len(row) > len(STATE_FIELDS):
                continue
            # a recording of an earlier layout lacks the fields added at its end since
            row = np.pad(row, (0, len(STATE_FIELDS) - len(row)))
        else:
            continue
        t = convert.from_time(msg.header.stamp) if hasattr(msg, 'header') else m.log_time * 1e-9
        series.setdefault(rel, []).append((t, row))
    for need in ('pose', 'setpoint'):
        if len(series.get(need, [])) < 1:
            raise ValueError(f'{path}: no {ns}/{need} messages')
    out: Dict[str, Any] = {'truncated': bag.truncated, 'damaged': bag.damaged,
                           'metadata': bag.metadata}
    for rel, rows in series.items():
        rows.sort(key=lambda r: r[0])
        out[rel] = (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]))
    return out


def metrics_of(run: Dict[str, Any], window: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """run_metrics of a loaded recording."""
    t, eta = run['pose']
    t_ref, eta_d = run['setpoint']
    t_cmd, wrench = run.get('cmd_wrench', (None, None))
    t0 = t[0]
    w = None if window is None else (t0 + window[0], t0 + window[1])
    res = run_metrics(t, eta, t_ref, eta_d, t_cmd, wrench, w)
    if 'controller/state' in run:
        ts, st = run['controller/state']
        res['adaptive_norm_final'] = float(st[-1, FIELD_INDEX['adaptive_norm']])
        res['saturated_fraction'] = {k: float(np.mean(st[:, FIELD_INDEX[f'sat_{k}']]))
                                     for k in ('X', 'Z', 'N')}
    if ESTIMATE_TOPIC in run:
        te, est = run[ESTIMATE_TOPIC]
        res.update(estimation_metrics(t, eta, te, est[:, :4], est[:, 4:].reshape(-1, 4, 4), w))
    return res


def plot(run: Dict[str, Any], out_dir: str, title: str = '') -> list:
    """PNG plots in the paper's layout (Fig. 4/5), wrench, disturbance and a top view."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    files = []
    t, eta = run['pose']
    t_ref, eta_d = run['setpoint']
    labels = ('x [m]', 'y [m]', 'z [m]', 'psi [rad]')
    fig, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    for i, ax in enumerate(axes[:4]):
        ax.plot(t, eta[:, i], label='vehicle')
        ax.step(t_ref, eta_d[:, i], '--', where='post', label='reference')
        ax.set_ylabel(labels[i])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc='best')
    if 'controller/state' in run:
        ts, st = run['controller/state']
        axes[4].plot(ts, st[:, FIELD_INDEX['adaptive_norm']], color='C2')
    axes[4].set_ylabel('norm of weights')
    axes[4].set_xlabel('t [s]')
    axes[4].grid(True, alpha=0.3)
    fig.suptitle(title or 'AUV response')
    fig.tight_layout()
    files.append(_save(fig, out_dir, 'response.png'))
    for key, name, ylabel in (('cmd_wrench', 'wrench.png', 'commanded wrench'),
                              ('disturbance', 'disturbance.png', 'disturbance')):
        if key not in run:
            continue
        tw, w = run[key]
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for ax, i, lab in zip(axes, (0, 2, 3), ('X [N]', 'Z [N]', 'N [N m]')):
            ax.plot(tw, w[:, i], lw=0.8, label=key)
            if key == 'cmd_wrench' and 'applied_wrench' in run:
                ta, a = run['applied_wrench']
                ax.plot(ta, a[:, i], lw=0.8, alpha=0.7, label='applied')
            ax.set_ylabel(lab)
            ax.grid(True, alpha=0.3)
        if key == 'disturbance':
            axes[0].plot(tw, w[:, 1], lw=0.8, label='Y [N]')
        axes[0].legend(loc='best')
        axes[-1].set_xlabel('t [s]')
        fig.suptitle(ylabel)
        fig.tight_layout()
        files.append(_save(fig, out_dir, name))
    fig, ax = plt.subplots(figsize=(7, 7))
    ax.plot(eta[:, 0], eta[:, 1], label='path')
    ax.plot(eta_d[:, 0], eta_d[:, 1], 'r--', label='reference')
    step = max(1, len(t) // 25)
    ax.quiver(eta[::step, 0], eta[::step, 1], np.cos(eta[::step, 3]), np.sin(eta[::step, 3]),
              width=0.003, alpha=0.6)
    ax.plot(eta_d[-1, 0], eta_d[-1, 1], 'r*', ms=14)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.axis('equal')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best')
    ax.set_title('top view (odom, z up)')
    files.append(_save(fig, out_dir, 'path.png'))
    if ESTIMATE_TOPIC in run:
        files.append(_plot_estimate(run, out_dir))
    return files


def _plot_estimate(run: Dict[str, Any], out_dir: str) -> str:
    """estimate.png: the estimate's error against the truth per DOF, in its 3-sigma band."""
    import matplotlib.pyplot as plt
    t, eta = run['pose']
    te, est = run[ESTIMATE_TOPIC]
    i, j, e = estimate_errors(t, eta, te, est[:, :4])
    sd = np.sqrt(est[j][:, 4:].reshape(-1, 4, 4)[:, range(4), range(4)])
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for k, (ax, d) in enumerate(zip(axes, DOFS)):
        ax.fill_between(t[i], -3 * sd[:, k], 3 * sd[:, k], color='0.85', label='3 sigma')
        ax.plot(t[i], e[:, k], lw=0.8, label='estimate - truth')
        ax.set_ylabel(f"{d} [{'rad' if d == 'psi' else 'm'}]")
        ax.set_ylim(-6 * np.median(sd[:, k]), 6 * np.median(sd[:, k]))
        ax.grid(True, lw=0.3)
    axes[0].legend(loc='upper right')
    axes[0].set_title('estimation error and its 3-sigma band')
    axes[-1].set_xlabel('t [s]')
    fig.tight_layout()
    return _save(fig, out_dir, 'estimate.png')


def _save(fig: Any, out_dir: str, name: str) -> str:
    import matplotlib.pyplot as plt
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def report(path: str, out_dir: Optional[str], as_json: bool = False,
           window: Optional[Sequence[float]] = None, namespace: str = '/auv') -> Dict[str, Any]:
    """Print the metrics of a recording and write its plots to ``out_dir``."""
    run = load_run(path, namespace)
    res = metrics_of(run, window)
    res['file'] = path
    for fault in ('truncated', 'damaged'):
        if run[fault]:
            res[fault] = run[fault]
    if out_dir:
        res['plots'] = plot(run, out_dir, os.path.basename(path))
    if as_json:
        print(json.dumps(res, indent=1))
    else:
        if run['truncated']:
            print(f'warning: {path} is cut short ({run["truncated"]}); the valid prefix is '
                  'reported')
        if run['damaged']:
            print(f'warning: {path} is damaged ({run["damaged"]}); what could be read is '
                  'reported')
        print(f"{path}: {res['duration_s']:.1f} s, {res['samples']} poses")
        print(table(res))
        for p in res.get('plots', []):
            print(f'plot: {p}')
    return res


__all__ = ['DOFS', 'load_run', 'metrics_of', 'plot', 'report']
