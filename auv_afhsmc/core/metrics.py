"""Step-response and tracking metrics per DOF (docs/interfaces.md, "Metrics").

Settling time: the first time after which the error to the final set-point stays inside 5 % of
the step, at least 1 mm (or 1 mrad), as ``shared/tools/mcap_metrics.py`` measures it.
Overshoot: the largest excursion past the final set-point in % of the step.
Final error: the mean error to the final set-point over the last :data:`FINAL_WINDOW` of the
run, as ``shared/tools/mcap_metrics.py`` takes it, and the largest error in that window
(``final_abs_error_max``), so a run still oscillating at its end does not pass for settled.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from .dynamics import wrap_angle
from .jit import njit

DOFS = ('x', 'y', 'z', 'psi')
#: the end of a run over which the final error is taken [s]
FINAL_WINDOW = 5.0


def hold(t_ref: np.ndarray, ref: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Zero-order hold of reference rows at times t (the first row before its time); the
    rows themselves when they were taken at the strictly increasing times t."""
    if t_ref is t and len(t) == len(ref) and (len(t) < 2 or bool(np.all(t[1:] > t[:-1]))):
        return ref
    idx = np.searchsorted(t_ref, t, side='right') - 1
    return ref[np.clip(idx, 0, len(ref) - 1)]


#: the settling band's floor [m or rad]: a step of under 2 cm (or 0.02 rad) settles within
#: 1 mm (1 mrad), as ``../shared/tools/mcap_metrics.py`` measures it
BAND_FLOOR = 1e-3


@njit
def band(step: float) -> float:
    """The 5 % settling band of a step [m or rad], at least :data:`BAND_FLOOR` (compiled: the
    rest and the line guidance keep it too)."""
    return max(0.05 * abs(step), BAND_FLOOR)


def dof_metrics(t: np.ndarray, y: np.ndarray, r: np.ndarray, is_angle: bool,
                window: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """Metrics of one DOF: response y against the (held) reference r at times t."""
    e = wrap_angle(y - r) if is_angle else y - r
    r_f = float(r[-1])
    step = float(wrap_angle(r_f - y[0]) if is_angle else r_f - y[0])
    e_f = wrap_angle(y - r_f) if is_angle else y - r_f
    b = band(step)
    outside = np.nonzero(np.abs(e_f) > b)[0]
    if len(outside) == 0:
        settle: Optional[float] = 0.0
    elif outside[-1] == len(t) - 1:
        settle = None
    else:
        settle = float(t[outside[-1] + 1] - t[0])
    over = float(max(0.0, np.max(np.sign(step) * e_f)) / abs(step) * 100.0) \
        if abs(step) > 1e-9 else 0.0
    dt = np.diff(t, prepend=t[0])
    tail = t >= t[-1] - FINAL_WINDOW
    out = {'settling_s': settle, 'overshoot_pct': over,
           'final_error': float(np.mean(e_f[tail])),
           'final_abs_error_max': float(np.max(np.abs(e_f[tail]))),
           'iae': float(np.sum(np.abs(e) * dt)),
           'itae': float(np.sum((t - t[0]) * np.abs(e) * dt)),
           'rms': float(np.sqrt(np.mean(e ** 2))), 'step': step, 'band': b}
    if window is not None:
        m = (t >= window[0]) & (t <= window[1])
        out['window_rms'] = float(np.sqrt(np.mean(e[m] ** 2))) if np.any(m) else None
        out['window_max_abs'] = float(np.max(np.abs(e[m]))) if np.any(m) else None
    return out


@njit
def command_stats_kernel(wrench: np.ndarray, tv: np.ndarray, peak: np.ndarray) -> None:
    """Per column of ``wrench`` (rows in time): the total variation sum |w[k+1] - w[k]| into
    ``tv`` and the largest |w| into ``peak``, summed in row order as numpy's reduction over
    rows sums them (the same floats)."""
    m = wrench.shape[1]
    for j in range(m):
        tv[j] = 0.0
        peak[j] = abs(wrench[0, j]) if wrench.shape[0] > 0 else 0.0
    for k in range(1, wrench.shape[0]):
        for j in range(m):
            tv[j] += abs(wrench[k, j] - wrench[k - 1, j])
            a = abs(wrench[k, j])
            if a > peak[j] or a != a:
                peak[j] = a
    return


def wave_band_rms(t: np.ndarray, e: np.ndarray, max_period: float = 30.0) -> np.ndarray:
    """RMS per column of the parts of ``e`` (rows at the evenly spaced times ``t`` [s]) with
    periods under ``max_period`` [s]: the wave-frequency motion, its mean and slow parts
    removed (an FFT band split)."""
    x = e - e.mean(axis=0)
    spec = np.fft.rfft(x, axis=0)
    spec[np.fft.rfftfreq(len(t), t[1] - t[0]) <= 1.0 / max_period] = 0.0
    return np.fft.irfft(spec, len(t), axis=0).std(axis=0)


def run_metrics(t: np.ndarray, eta: np.ndarray, t_ref: np.ndarray, eta_d: np.ndarray,
                t_cmd: Optional[np.ndarray] = None, wrench: Optional[np.ndarray] = None,
                window: Optional[Sequence[float]] = None) -> Dict[str, Any]:
    """All metrics of a run: per DOF, then control effort and chattering of the command."""
    r = hold(t_ref, eta_d, t)
    res: Dict[str, Any] = {'duration_s': float(t[-1] - t[0]), 'samples': int(len(t))}
    for i, name in enumerate(DOFS):
        res[name] = dof_metrics(t, eta[:, i], r[:, i], name == 'psi', window)
    if t_cmd is not None and wrench is not None and len(t_cmd) > 1:
        dur = max(float(t_cmd[-1] - t_cmd[0]), 1e-9)
        w = np.ascontiguousarray(wrench, dtype=float)
        tv, peak = np.zeros(w.shape[1]), np.zeros(w.shape[1])
        command_stats_kernel(w, tv, peak)
        tv /= dur
        res['effort'] = float(np.sum(np.sum(w[1:] ** 2, axis=1) * np.diff(t_cmd)))
        res['chattering_per_s'] = _per_axis(tv)
        res['chattering_total_per_s'] = float(np.sum(tv))
        res['wrench_max_abs'] = _per_axis(peak)
        m = None if window is None else (t_cmd >= window[0]) & (t_cmd <= window[1])
        if m is not None and np.count_nonzero(m) > 1:
            # the commands inside the window: how quiet the vehicle is once it should rest
            uw, tw = wrench[m], t_cmd[m]
            res['wrench_window'] = {
                'rms': _per_axis(np.sqrt(np.mean(uw ** 2, axis=0))),
                'peak_to_peak': _per_axis(np.ptp(uw, axis=0)),
                'chattering_per_s': _per_axis(np.sum(np.abs(np.diff(uw, axis=0)), axis=0) /
                                              max(float(tw[-1] - tw[0]), 1e-9))}
    return res


def _per_axis(v: np.ndarray) -> Dict[str, float]:
    """A wrench's four values by axis name."""
    return dict(zip(('X', 'Y', 'Z', 'N'), map(float, v)))


def table(res: Dict[str, Any]) -> str:
    """A plain-text table of :func:`run_metrics`."""
    lines = [f"{'dof':4} {'settle s':>9} {'overshoot %':>11} {'final err':>10} {'IAE':>9} "
             f"{'ITAE':>10} {'RMS':>8}"]
    for n in DOFS:
        m = res[n]
        s = 'never' if m['settling_s'] is None else f"{m['settling_s']:.2f}"
        lines.append(f"{n:4} {s:>9} {m['overshoot_pct']:>11.2f} {m['final_error']:>10.4f} "
                     f"{m['iae']:>9.3f} {m['itae']:>10.1f} {m['rms']:>8.4f}")
    if 'effort' in res:
        ch = res['chattering_per_s']
        lines.append(f"effort {res['effort']:.1f} N^2 s; chattering [N/s]: "
                     + ', '.join(f'{k} {v:.2f}' for k, v in ch.items()))
    if 'wrench_window' in res:
        w = res['wrench_window']
        lines.append('commands in the window, RMS / peak-to-peak [N, N m]: ' + ', '.join(
            f"{k} {w['rms'][k]:.4f} / {w['peak_to_peak'][k]:.4f}" for k in w['rms']))
    if 'estimate_rms_error' in res:
        lines.append('estimate - truth, RMS [m, rad]: ' + ', '.join(
            f'{k} {v:.4f}' for k, v in res['estimate_rms_error'].items()) +
            f"; mean NEES {res['estimate_nees_mean']:.2f} (4 when consistent)")
    return '\n'.join(lines)


#: vehicles.md's criteria of a vehicle that works (calm water, 180 s runs)
CRITERIA = {
    'settle_by_s': 120.0,             # every DOF inside its 5 % band by then, and staying
    'final_pos_m': 0.02,              # |error| over the last FINAL_WINDOW [m]
    'final_psi_rad': 0.01,            # ... [rad]
    'rest_window_s': 30.0,            # the commands at rest: over the last 30 s,
    'rest_rms': 0.01,                 # RMS at most this share of each actuator's limit
    'rest_p2p': 0.02,                 # peak-to-peak at most this share
    'overshoot_share': 0.25,          # case 1: heading overshoot at most this share of the
    'overshoot_rad': 0.05,            # step, or this [rad] if more
}


def criteria(t: np.ndarray, eta: np.ndarray, eta_d: np.ndarray, wrench: np.ndarray,
             limits: Sequence[float], overshoot: bool = False,
             dofs: Optional[Mapping[str, Dict[str, Any]]] = None) -> Dict[str, Any]:
    """vehicles.md's figures of one run towards a fixed set-point: worst settling time [s]
    (None: never), the largest final |error| in position [m] and heading [rad], the heading
    overshoot [rad], and the commands' RMS and peak-to-peak over the last 30 s as shares of
    the X, Z and N limits ``limits``; ``ok`` when every one meets :data:`CRITERIA` (the
    overshoot only with ``overshoot``: vehicles.md asks it in case 1's geometry).

    ``dofs``: the per-DOF :func:`dof_metrics` of this run when they are at hand (a
    :func:`run_metrics` of the same samples), instead of computing them again."""
    c = CRITERIA
    settle: Optional[float] = 0.0
    pos = psi = over = 0.0
    over_ok = True
    for i, name in enumerate(DOFS):
        m = dofs[name] if dofs is not None else \
            dof_metrics(t, eta[:, i], eta_d[:, i], name == 'psi')
        if m['settling_s'] is None or settle is None:
            settle = None
        else:
            settle = max(settle, m['settling_s'])
        if name == 'psi':
            psi = m['final_abs_error_max']
            over = m['overshoot_pct'] / 100.0 * abs(m['step'])
            over_ok = over <= max(c['overshoot_share'] * abs(m['step']), c['overshoot_rad'])
        else:
            pos = max(pos, m['final_abs_error_max'])
    rest = t >= t[-1] - c['rest_window_s']
    w = wrench[rest][:, [0, 2, 3]] / np.asarray(limits, dtype=float)
    rms = np.sqrt(np.mean(w ** 2, axis=0))
    p2p = np.ptp(w, axis=0)
    ok = (settle is not None and settle <= c['settle_by_s'] and pos <= c['final_pos_m']
          and psi <= c['final_psi_rad'] and bool(np.all(rms <= c['rest_rms']))
          and bool(np.all(p2p <= c['rest_p2p'])) and (over_ok or not overshoot))
    return {'settle_s': settle, 'final_pos_m': pos, 'final_psi_rad': psi,
            'psi_overshoot_rad': over,
            'rest_rms': [float(x) for x in rms], 'rest_p2p': [float(x) for x in p2p],
            'ok': bool(ok)}


def estimate_errors(t: np.ndarray, eta: np.ndarray, t_est: np.ndarray, eta_est: np.ndarray
                    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The estimate's error against the truth at the stamps the two share (to 1 us):
    (i, j, e) with e = eta_est[j] - eta[i] [m, rad], psi wrapped to (-pi, pi)."""
    _, i, j = np.intersect1d(np.round(t * 1e6), np.round(t_est * 1e6), return_indices=True)
    e = eta_est[j] - eta[i]
    e[:, 3] = (e[:, 3] + np.pi) % (2.0 * np.pi) - np.pi
    return i, j, e


def nees(e: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """Normalized estimation error squared e^T C^-1 e of each row of e (n, k) with its
    covariance cov (n, k, k) [-]."""
    return np.einsum('ni,ni->n', e, np.linalg.solve(cov, e[:, :, None])[:, :, 0])


def estimation_metrics(t: np.ndarray, eta: np.ndarray, t_est: np.ndarray, eta_est: np.ndarray,
                       cov: np.ndarray, window: Optional[Tuple[float, float]] = None
                       ) -> Dict[str, Any]:
    """How well an estimate (``eta_est`` at ``t_est``, covariance ``cov`` (n, 4, 4) of x, y, z
    and psi) follows the truth (``eta`` at ``t``), at the stamps the two share (after the
    estimator's first second, or in ``window`` [s, absolute]): per DOF the RMS error [m, rad]
    and the share of samples inside 3 sigma [-]; the mean NEES of the four [-] (4 for a
    consistent filter).
    """
    i, j, e = estimate_errors(t, eta, t_est, eta_est)
    keep = (t[i] >= t_est[0] + 1.0) if window is None else \
        (t[i] >= window[0]) & (t[i] <= window[1])
    i, j, e = i[keep], j[keep], e[keep]
    if len(i) == 0:
        return {}
    C = cov[j]
    sd = np.sqrt(np.einsum('nii->ni', C))
    return {'estimate_samples': int(len(i)),
            'estimate_rms_error': {d: float(np.sqrt(np.mean(e[:, k] ** 2)))
                                   for k, d in enumerate(DOFS)},
            'estimate_within_3sigma': {d: float(np.mean(np.abs(e[:, k]) <= 3.0 * sd[:, k]))
                                       for k, d in enumerate(DOFS)},
            'estimate_nees_mean': float(np.mean(nees(e, C)))}
