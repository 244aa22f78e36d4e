"""The guidance's parameters and design constants, each described once, and its output (see
``guidance/__init__``).

Two tables. :data:`PARAMETERS` are the controller parameters ``guidance.<name>``: what a user
sets for a mission or a vehicle (speeds, bandwidths, tolerances, and the switches that turn a
mode off). :data:`CONSTANTS` fix the inner shape of each mode, in units that carry over
between vehicles (times, rates, distances, angles, shares of the actuator authority); they
were chosen on the vehicle families of docs/controller.md and are not parameters: changing one
is a change of the design, measured on those families. docs/controller.md ("The guidance's
parameters") says why each parameter remains one.
"""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, fields
from typing import Any, Callable, Dict, Mapping, Tuple

import numpy as np

from .. import schema
from ..jit import njit
from ..layout import Layout


#: The guidance's parameters, the controller parameters ``guidance.<name>``: (name, default,
#: description with its unit, check of a value). This table is their only description: the
#: parameter schema and docs/parameters.md are made from it.
PARAMETERS: Tuple[Tuple[str, float, str, Callable[[Any], Any]], ...] = (
    # the approach of the thrust direction (a puck: the paper's vehicle)
    ('u_max', 1.2, 'thrust-direction guidance: speed limit of its velocity field towards the '
     'set-point [m/s]', schema.positive),
    ('k_s', 0.25, 'thrust-direction guidance: along-track gain of the velocity field [1/s]',
     schema.positive),
    ('k_c', 0.6, 'thrust-direction guidance: cross-track gain of the velocity field [1/s]',
     schema.positive),
    ('k_v', 1.0, 'thrust-direction guidance: velocity-error gain [1/s]', schema.positive),
    ('k_i', 0.01, 'thrust-direction guidance: world-frame integral gain near the set-point (a '
     'steady current, a model error; 0: none) [1/s^2 per m s]', schema.non_negative),
    ('a_share', 0.2775, 'thrust-direction guidance: limit of the demanded acceleration, as a '
     'share of the surge authority X_max / M_uu (the paper\'s 0.6 m/s^2, 11.1 N of its 40 N) '
     '[-]', schema.positive),
    ('k_psi', 3.0, 'guidance: heading gain, of either guidance [1/s]', schema.positive),
    ('r_max', 0.5, 'thrust-direction guidance: yaw-rate reference limit [rad/s]',
     schema.positive),
    ('d_wp', 10.0, 'thrust-direction guidance: a far set-point is reached in two legs, through '
     'a waypoint this far back on the line along psi_d (0: one leg) [m]', schema.non_negative),
    # what the thrust direction does at and near the set-point
    ('keep_radius', 0.3, 'thrust-direction guidance: station keeping within this of a fixed '
     'set-point, once the legs are done (0: off) [m]', schema.non_negative),
    ('cur_v0', 0.03, 'thrust-direction guidance: a current estimated this fast in station '
     'keeping turns the bow downstream, a weathervane (0: never) [m/s]', schema.non_negative),
    ('track_radius', 5.0, 'thrust-direction guidance: tracking within this of a slowly moving '
     'set-point: the bow stays near psi_d, a surge-yaw dither steers the pivot and a turn the '
     'body origin (0: off) [m]', schema.non_negative),
    ('track_speed', 0.1, 'thrust-direction guidance: tracking while the set-point moves slower '
     'than this [m/s]', schema.positive),
    ('track_keep', 0.0, 'thrust-direction guidance: tracking also holds a fixed set-point '
     'within this once the legs are done, the heading held in a current, instead of station '
     'keeping, which weathervanes but comes to rest (0: off) [m]', schema.non_negative),
    # which guidance steers
    ('puck_tau', 60.0, 'which guidance steers: a vehicle whose sway decays slower than this at '
     '5 cm/s, and whose turn drift carries it across keep_radius within it, is steered by the '
     'thrust direction; any other by the line-of-sight guidance (0: always the thrust '
     'direction) [s]', schema.non_negative),
    # the line-of-sight guidance (a damped sway: a torpedo, a hovering vehicle)
    ('line_u_share', 0.75, 'line guidance: cruise speed as a share of the top speed [-]',
     schema.positive),
    ('line_r_share', 0.5, 'line guidance: yaw-rate limit as a share of the top yaw rate [-]',
     schema.positive),
    ('line_a_share', 0.25, 'line guidance: acceleration limit as a share of the surge '
     'authority [-]', schema.positive),
    ('line_look', 3.0, 'line guidance: LOS lookahead [vehicle lengths (m / 20 kg)^(1/3) m]',
     schema.positive),
    ('line_c_tol', 0.01, 'line guidance: lateral error at the target that calls for a '
     're-approach, at most what keeps x and y within half their settling band [m]',
     schema.positive),
    ('line_cur_share', 0.05, 'line guidance: a current estimated past this share of the '
     'cruise speed turns the hold upstream [-]', schema.positive),
)

#: The guidance's design constants: (name, value, description with its unit). They are fields
#: of :class:`GuidanceParams` like the parameters, so the kernels read both alike, but no node
#: declares them. Grouped by the mode whose shape they fix.
CONSTANTS: Tuple[Tuple[str, float, str], ...] = (
    # the velocity field and the legs of the approach (legs.py)
    ('k_s_leg', 0.4, 'along-track gain on the leg to a waypoint [1/s]'),
    ('chi_max', 0.1, 'steepest approach to the set-point line at full speed [rad]'),
    ('u_c_min', 0.1, 'cross-track speed limit at low along-track speed [m/s]'),
    ('d_wp_min', 4.0, 'the waypoint distance at least, when a start far along the line '
     'shortens it [m]'),
    ('wp_angle', 0.03, "the shortened waypoint keeps the first leg within this of the line's "
     'direction [rad]'),
    ('wp_radius', 0.15, 'the waypoint counts as reached this close [m]'),
    ('wp_speed', 0.05, 'the waypoint counts as reached this slow [m/s]'),
    ('turn_tol', 0.03, 'a leg from rest turns on the spot, propeller off, until the bow is '
     'this close to its bearing [rad]'),
    ('turn_rate', 0.05, 'that turn ends only slower than this [rad/s]'),
    ('turn_timeout', 20.0, 'that turn lasts this long at most [s]'),
    ('leg_tilt', 0.005, 'on the leg to the waypoint the bow keeps this close to the leg '
     'bearing [rad]'),
    ('leg_tilt_gain', 0.3, 'that limit grows by this per metre of cross-track error [rad/m]'),
    ('final_tilt', 0.2, 'the same limit on the final leg [rad]'),
    ('final_radius', 1.0, 'the final leg keeps it until this close to the target [m]'),
    # the demanded acceleration and the heading that realizes it (thrust.py)
    ('i_share', 0.069375, 'limit of the integral acceleration, as a share of the surge '
     'authority (the paper\'s 0.15 m/s^2) [-]'),
    ('i_radius', 1.0, 'the integral runs only this close to the set-point [m]'),
    ('i_speed', 0.1, 'the integral runs only this slow relative to the set-point [m/s]'),
    ('lead_share', 0.0125, 'along force below which the small-demand heading lead fades out, '
     'as a share of the surge authority (the paper\'s 0.5 N of 40 N) [-]'),
    ('big_share', 0.05, 'demanded force above which the bow turns along it, as a share of the '
     'surge authority (2 N of 40 N) [-]'),
    ('lead_max', 1.5708, 'limit of the small-demand heading lead [rad]'),
    ('u_band', 0.3, 'anti-windup band of the surge reference |u_ref - u| [m/s]'),
    ('hysteresis', 0.35, 'forward/astern switching margin beyond pi/2 [rad]'),
    ('align_width', 0.3, 'heading error that cuts the surge acceleration to 1/e [rad]'),
    # station keeping (thrust.py)
    ('keep_tilt', 0.3, 'station keeping: limit of each of its two heading offsets [rad]'),
    ('keep_k_n', 0.1, 'station keeping: rate of its lateral error through the turn drift '
     '[1/s]'),
    ('keep_k_m', 0.2, 'station keeping: decay rate of the lateral drift it demands [1/s]'),
    ('keep_v0', 0.002, 'station keeping: drift at which its dither has 3/4 of its amplitude '
     '[m/s]'),
    ('keep_share', 0.0025, 'station keeping: along force below which its lead fades, as a '
     'share of the surge authority (0.1 N of 40 N) [-]'),
    ('dither_amp', 0.1, 'station keeping: amplitude of its along-track dither [m]'),
    ('dither_period', 12.0, 'station keeping: period of its dither [s]'),
    # the current estimate and the weathervane (current.py)
    ('cur_tau', 30.0, 'weathervane: time constant of the current estimate [s]'),
    ('cur_settle', 30.0, 'weathervane: the estimate decides only after running this long in '
     'a row [s]'),
    ('cur_persist', 30.0, 'weathervane: and once past cur_v0 this long in a row [s]'),
    ('cur_v_weak', 0.008, 'weathervane: or past this weaker threshold (0: none) [m/s]'),
    ('cur_weak_persist', 120.0, 'weathervane: that one this long in a row, the hold 5 cm off '
     'its goal at some time in it [s]'),
    ('keep_k_b', 0.5, 'weathervane: bow turn off the flow per metre of lateral error '
     '[rad/m]'),
    ('keep_tau_b', 10.0, 'weathervane: lateral speed counted with that error, times this '
     '[s]'),
    ('keep_k_w', 0.03, 'weathervane: rate per metre of that error [rad/s per m]'),
    ('keep_tau_w', 10.0, 'weathervane: lateral speed counted there, times this [s]'),
    # tracking a slowly moving set-point (tracking.py)
    ('track_w_f', 0.3, 'tracking: wave filter, bandwidth of the low-passed pivot error '
     '[rad/s]'),
    ('track_w_c', 0.06, 'tracking: bandwidth of the lateral loop on that error [rad/s]'),
    ('track_far', 1.0, 'tracking: lateral error from which that loop takes the raw error, '
     'and harder (0: never) [m]'),
    ('track_w_c_far', 0.12, 'tracking: the lateral bandwidth there [rad/s]'),
    ('track_tilt_far', 0.12, "tracking: the dither's tilt there [rad]"),
    ('track_w_s', 2.0, 'tracking: bandwidth of the along-track loop on the raw error '
     '[rad/s]'),
    ('track_tilt', 0.04, 'tracking: tilt amplitude of the dither [rad]'),
    ('track_w_d', 4.0, "tracking: dither frequency, above the waves' [rad/s]"),
    ('track_a_share', 0.23125, "tracking: limit of the dither's acceleration amplitude, as a "
     "share of the surge authority (the paper's 0.5 m/s^2) [-]"),
    ('track_lever', 1.0, "tracking: share of the pivot's wave motion the turn takes out of "
     "the body origin's (0: none) [-]"),
    ('track_lever_max', 0.3, 'tracking: limit of that turn [rad]'),
    ('track_lever_ramp', 60.0, 'tracking: that turn fades in over this once tracking begins '
     '[s]'),
    ('track_off_max', 0.4, 'tracking: limit of the heading offset in all [rad]'),
    ('track_ref_share', 0.0004625, "tracking: lateral demand below which the dither's tilt "
     "shrinks with it, so at rest it stops, as a share of the surge authority (the paper's "
     "1 mm/s^2; 0: a fixed tilt) [-]"),
    # the line-of-sight guidance (line.py)
    ('line_munk_share', 0.3, 'line guidance: the cruise speed at most where the Munk moment '
     'of a sideslip line_beta takes this share of the yaw authority (in transit, far from '
     'the goal and not turning, the whole authority: line.TRANSIT_MUNK) [-]'),
    ('line_beta', 0.2, 'line guidance: that sideslip [rad]'),
    ('line_k_s', 0.6, 'line guidance: along-track gain of the final leg [1/s]'),
    ('line_align', 0.1, 'line guidance: heading error that cuts the surge reference to 1/e: '
     'the speed waits for the bow, which the line guidance has no turn on the spot for [rad]'),
    ('line_leg', 5.0, 'line guidance: final leg length [vehicle lengths]'),
    ('line_fade', 0.5, 'line guidance: distance over which the LOS direction fades at the '
     'target [vehicle lengths]'),
    ('line_n_re', 6.0, 'line guidance: re-approaches at most [-]'),
    ('line_tilt', 0.05, 'line guidance: limit of the tilt of the bow that brakes the sway out '
     '[rad]'),
    ('line_cur_tau', 10.0, 'line guidance: time constant of its current estimate [s]'),
)

#: the design constants' values, by name. :func:`guidance_params` fills them in; a study of
#: the design itself (an ablation test) may set one here for the runs of its process.
DESIGN: Dict[str, float] = {row[0]: row[1] for row in CONSTANTS}

GuidanceParams = namedtuple(  # type: ignore
    'GuidanceParams', [row[0] for row in PARAMETERS] + [row[0] for row in CONSTANTS],
    defaults=[row[1] for row in PARAMETERS] + [row[1] for row in CONSTANTS])
GuidanceParams.__doc__ = """Gains of the guidance: the fields of :data:`PARAMETERS` and
:data:`CONSTANTS`, with their defaults and units. A named tuple of floats, so the compiled
kernel reads it directly."""


def guidance_params(values: Mapping[str, Any]) -> GuidanceParams:
    """The :class:`GuidanceParams` of the parameters ``values`` (name without the
    ``guidance.`` prefix: value), the design constants from :data:`DESIGN`."""
    unknown = set(values) - {row[0] for row in PARAMETERS}
    if unknown:
        raise ValueError(f'not guidance parameters: {sorted(unknown)}')
    return GuidanceParams(**{**DESIGN, **{k: float(v) for k, v in values.items()}})


@dataclass(frozen=True)
class GuidanceOutput:
    """References for the actuated surge and yaw channels and the guidance errors."""

    u_ref: float        # surge speed reference of the pivot, u - r y_P [m/s]
    u_dot_ref: float    # its rate (surge acceleration reference) [m/s^2]
    r_ref: float        # yaw-rate reference [rad/s]
    psi_ref: float      # heading reference [rad]
    v_ref: float        # sway the velocity field asks for (bow-frame) [m/s]
    dist: float         # distance to the set-point [m]
    cross_track: float  # signed distance from the line through the set-point along psi_d [m]
    reverse: bool       # thrusting astern
    coast: bool = False  # turning on the spot before a leg: the surge input is zero


#: Layout of the guidance output vector (the kernels' ``go``): GuidanceOutput's fields in order
OUTPUT = Layout('guidance output', tuple(f.name for f in fields(GuidanceOutput)))
(O_U_REF, O_U_DOT_REF, O_R_REF, O_PSI_REF, O_V_REF, O_DIST, O_CROSS_TRACK, O_REVERSE,
 O_COAST) = (OUTPUT.at(f) for f in OUTPUT.names)


@njit
def set_output_kernel(go: np.ndarray, u_ref: float, u_dot_ref: float, r_ref: float,
                      psi_ref: float, v_ref: float, dist: float, cross_track: float,
                      reverse: float, coast: float) -> None:
    """Write a guidance output vector (:data:`OUTPUT`; flags 0/1)."""
    go[O_U_REF], go[O_U_DOT_REF], go[O_R_REF], go[O_PSI_REF] = u_ref, u_dot_ref, r_ref, psi_ref
    go[O_V_REF], go[O_DIST], go[O_CROSS_TRACK] = v_ref, dist, cross_track
    go[O_REVERSE], go[O_COAST] = reverse, coast


def output_of(go: np.ndarray) -> GuidanceOutput:
    """The :class:`GuidanceOutput` of a kernel output vector."""
    return GuidanceOutput(**{f.name: (bool if f.type in ('bool', bool) else float)(
        go[OUTPUT.at(f.name)]) for f in fields(GuidanceOutput)})


def floats(a) -> np.ndarray:
    """A contiguous float64 array of ``a`` (no copy when it already is one), as the kernels
    take it."""
    return np.ascontiguousarray(a, dtype=np.float64)
