"""The guidance's parameters, described once, and its output (see ``guidance/__init__``)."""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, fields
from typing import Any, Callable, Tuple

import numpy as np

from .. import schema
from ..jit import njit
from ..layout import Layout


#: The guidance's gains, the controller parameters ``guidance.<name>``: (name, default,
#: description with its unit, check of a value). A description that starts with "..." goes on
#: from the row above it. This table is their only description: :class:`GuidanceParams` and
#: the parameter schema are both made from it.
PARAMETERS: Tuple[Tuple[str, float, str, Callable[[Any], Any]], ...] = (
    ('k_s', 0.25, 'along-track gain of the velocity field [1/s]', schema.positive),
    ('k_s_leg', 0.4, 'along-track gain on the leg to a waypoint [1/s]', schema.positive),
    ('k_c', 0.6, 'cross-track gain of the velocity field [1/s]', schema.positive),
    ('u_max', 1.2, 'speed limit of the velocity field [m/s]', schema.positive),
    ('chi_max', 0.1, 'steepest approach to the set-point line at full speed [rad]',
     schema.positive),
    ('u_c_min', 0.1, 'cross-track speed limit at low along-track speed [m/s]', schema.positive),
    ('d_wp', 10.0, 'waypoint distance on the set-point line from the target (0: none) [m]',
     schema.non_negative),
    ('d_wp_min', 4.0, 'the waypoint distance at least, when a start far along the line '
     'shortens it [m]', schema.non_negative),
    ('wp_angle', 0.03, "... so that the first leg runs within this of the line's direction [rad]",
     schema.positive),
    ('wp_radius', 0.15, 'the waypoint counts as reached this close [m]', schema.positive),
    ('wp_speed', 0.05, 'the waypoint counts as reached this slow [m/s]', schema.positive),
    ('k_v', 1.0, 'velocity-error gain [1/s]', schema.positive),
    ('k_i', 0.01, 'world-frame integral gain [1/s^2 per m s]', schema.non_negative),
    ('i_share', 0.069375, 'limit of the integral acceleration, as a share of the surge '
     'authority X_max / M_uu (the paper\'s 0.15 m/s^2) [-]', schema.non_negative),
    ('i_radius', 1.0, 'the integral runs only this close to the set-point [m]', schema.positive),
    ('i_speed', 0.1, 'the integral runs only this slow relative to the set-point [m/s]',
     schema.positive),
    ('a_share', 0.2775, 'limit of the demanded acceleration, as a share of the surge authority '
     '(the paper\'s 0.6 m/s^2, 11.1 N of its 40 N) [-]', schema.positive),
    ('lead_share', 0.0125, 'along force below which the small-demand heading lead fades out, '
     'as a share of the surge authority (the paper\'s 0.5 N of 40 N) [-]', schema.positive),
    ('big_share', 0.05, 'demanded force above which the bow turns along it, as a share of the '
     'surge authority (2 N of 40 N) [-]', schema.positive),
    ('lead_max', 1.5708, 'limit of the small-demand heading lead [rad]', schema.positive),
    ('k_psi', 3.0, 'heading gain [1/s]', schema.positive),
    ('r_max', 0.5, 'yaw-rate reference limit [rad/s]', schema.positive),
    ('u_band', 0.3, 'anti-windup band of the surge reference |u_ref - u| [m/s]', schema.positive),
    ('hysteresis', 0.35, 'forward/astern switching margin beyond pi/2 [rad]', schema.non_negative),
    ('align_width', 0.3, 'heading error that cuts the surge acceleration to 1/e [rad]',
     schema.positive),
    ('turn_tol', 0.03, 'a leg from rest turns on the spot, propeller off, until the bow is '
     'this close to its bearing [rad]', schema.positive),
    ('turn_rate', 0.05, '... and turns slower than this [rad/s]', schema.positive),
    ('turn_timeout', 20.0, '... or for this long at most [s]', schema.positive),
    ('leg_tilt', 0.005, 'on the leg to the waypoint the bow keeps this close to the leg '
     'bearing [rad]', schema.non_negative),
    ('leg_tilt_gain', 0.3, '... plus this much per metre of cross-track error [rad/m]',
     schema.non_negative),
    ('final_tilt', 0.2, 'the same limit on the final leg [rad]', schema.non_negative),
    ('final_radius', 1.0, '... until this close to the target [m]', schema.non_negative),
    ('keep_radius', 0.3, 'station keeping within this of a fixed set-point (0: off) [m]',
     schema.non_negative),
    ('keep_k_n', 0.1, '... rate of its lateral error through the turn drift [1/s]',
     schema.positive),
    ('keep_tilt', 0.3, '... limit of each of its two heading offsets [rad]', schema.positive),
    ('keep_k_m', 0.2, '... decay rate of the lateral drift it demands [1/s]', schema.positive),
    ('keep_v0', 0.002, '... drift at which its dither has 3/4 of its amplitude [m/s]',
     schema.positive),
    ('keep_share', 0.0025, '... along force below which its lead fades, as a share of the '
     'surge authority (0.1 N of 40 N) [-]', schema.positive),
    ('dither_amp', 0.1, '... amplitude of its along-track dither [m]', schema.non_negative),
    ('dither_period', 12.0, '... period of its dither [s]', schema.positive),
    ('cur_v0', 0.03, 'a current estimated this fast turns station keeping downstream '
     '(0: never) [m/s]', schema.non_negative),
    ('cur_tau', 30.0, '... time constant of that estimate [s]', schema.positive),
    ('cur_settle', 30.0, '... which decides only after running this long in a row [s]',
     schema.non_negative),
    ('cur_persist', 30.0, '... and once past its threshold this long in a row [s]',
     schema.non_negative),
    ('cur_v_weak', 0.008, '... or past this weaker threshold (0: none) [m/s]',
     schema.non_negative),
    ('cur_weak_persist', 120.0, '... this long in a row, the hold 5 cm off its goal at some '
     'time in it [s]', schema.non_negative),
    ('keep_k_b', 0.5, '... bow turn off the flow per metre of lateral error [rad/m]',
     schema.non_negative),
    ('keep_tau_b', 10.0, '... lateral speed counted with that error, times this [s]',
     schema.non_negative),
    ('keep_k_w', 0.03, '... weathervane rate per metre of that error [rad/s per m]',
     schema.non_negative),
    ('keep_tau_w', 10.0, '... lateral speed counted there, times this [s]', schema.non_negative),
    ('track_radius', 5.0, 'tracking: within this of a slowly moving set-point the bow stays '
     'near psi_d, a surge-yaw dither steers the pivot and a turn the body origin (0: off) [m]',
     schema.non_negative),
    ('track_speed', 0.1, '... while the set-point moves slower than this [m/s]',
     schema.positive),
    ('track_w_f', 0.3, '... wave filter: bandwidth of the low-passed pivot error [rad/s]',
     schema.positive),
    ('track_w_c', 0.06, '... bandwidth of the lateral loop on that error [rad/s]',
     schema.positive),
    ('track_far', 1.0, '... lateral error from which that loop takes the raw error, and '
     'harder (0: never) [m]', schema.non_negative),
    ('track_w_c_far', 0.12, '... the lateral bandwidth there [rad/s]', schema.positive),
    ('track_tilt_far', 0.12, '... the dither\'s tilt there [rad]', schema.positive),
    ('track_w_s', 2.0, '... bandwidth of the along-track loop on the raw error [rad/s]',
     schema.positive),
    ('track_tilt', 0.04, '... tilt amplitude of the dither [rad]', schema.positive),
    ('track_w_d', 4.0, '... dither frequency, above the waves\' [rad/s]', schema.positive),
    ('track_a_share', 0.23125, '... limit of the dither\'s acceleration amplitude, as a share '
     'of the surge authority (the paper\'s 0.5 m/s^2) [-]', schema.positive),
    ('track_lever', 1.0, '... share of the pivot\'s wave motion the turn takes out of the body '
     'origin\'s (0: none) [-]', schema.non_negative),
    ('track_lever_max', 0.3, '... limit of that turn [rad]', schema.positive),
    ('track_lever_ramp', 60.0, '... which fades in over this once tracking begins [s]',
     schema.non_negative),
    ('track_off_max', 0.4, '... limit of the heading offset in all [rad]', schema.positive),
    ('track_ref_share', 0.0004625, '... lateral demand below which the dither\'s tilt shrinks '
     'with it, so at rest it stops, as a share of the surge authority (the paper\'s 1 mm/s^2; '
     '0: a fixed tilt) [-]', schema.non_negative),
    ('track_keep', 0.0, 'tracking also holds a fixed set-point within this once the legs are '
     'done, the heading held in a current, instead of station keeping, which weathervanes but '
     'comes to rest (0: off) [m]',
     schema.non_negative),
    ('puck_tau', 60.0, 'a vehicle whose sway decays slower than this at 5 cm/s, and whose turn '
     'drift at keep_tilt carries it across keep_radius within it, is steered by the thrust '
     'direction; any other by the line-of-sight guidance (0: always the thrust direction) [s]',
     schema.non_negative),
    ('line_u_share', 0.75, 'line guidance: cruise speed as a share of the top speed [-]',
     schema.positive),
    ('line_munk_share', 0.3, "... and at most where the Munk moment of a sideslip line_beta "
     "takes this share of the yaw authority [-]", schema.positive),
    ('line_beta', 0.2, '... that sideslip [rad]', schema.positive),
    ('line_r_share', 0.5, '... yaw-rate limit as a share of the top yaw rate [-]',
     schema.positive),
    ('line_a_share', 0.25, '... acceleration limit as a share of the surge authority [-]',
     schema.positive),
    ('line_k_s', 0.6, '... along-track gain of the final leg [1/s]', schema.positive),
    ('line_align', 0.1, '... heading error that cuts the surge reference to 1/e: the speed '
     'waits for the bow, which the line guidance has no turn on the spot for [rad]',
     schema.positive),
    ('line_look', 3.0, '... LOS lookahead [vehicle lengths (m / 20 kg)^(1/3) m]',
     schema.positive),
    ('line_leg', 5.0, '... final leg length [vehicle lengths]', schema.positive),
    ('line_fade', 0.5, '... distance over which the LOS direction fades at the target '
     '[vehicle lengths]', schema.positive),
    ('line_c_tol', 0.01, '... lateral error at the target that calls for a re-approach, at '
     'most what keeps x and y within half their settling band [m]', schema.positive),
    ('line_n_re', 6.0, '... re-approaches at most [-]', schema.non_negative),
    ('line_tilt', 0.05, '... limit of the tilt of the bow that brakes the sway out [rad]',
     schema.non_negative),
    ('line_cur_share', 0.05, '... a current estimated past this share of the cruise speed '
     'turns the hold upstream [-]', schema.positive),
    ('line_cur_tau', 10.0, '... time constant of that estimate [s]', schema.positive),
)

GuidanceParams = namedtuple('GuidanceParams', [row[0] for row in PARAMETERS],  # type: ignore
                            defaults=[row[1] for row in PARAMETERS])
GuidanceParams.__doc__ = """Gains of the thrust-direction guidance: the fields of
:data:`PARAMETERS`, with its defaults and units. A named tuple of floats, so the compiled kernel
reads it directly."""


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
