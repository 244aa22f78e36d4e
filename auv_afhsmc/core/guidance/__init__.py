"""Guidance: the pose error turned into references for the actuated surge and yaw channels.

Which guidance steers is decided at start-up from the nominal model (``dispatch``;
docs/controller.md, "Any vehicle"):

- ``thrust``: the world-frame thrust direction, for a vehicle whose sway is near undamped
  (the paper's Table 3, a puck), with its modes in modules of their own: ``legs`` (a far
  fixed set-point reached in legs), ``tracking`` (a slowly moving set-point, or a fixed one
  with ``track_keep``), station keeping in ``thrust`` itself with ``current`` (the estimate
  that calls for its weathervane);
- ``line``: line-of-sight guidance for a vehicle whose sway is damped.

``params`` describes every parameter and design constant once, ``layout`` names the state's
slots, ``model`` takes the pivot point, the turn drift and the lever from the nominal model.
"""
from .dispatch import guidance_kernel, ThrustDirectionGuidance
from .layout import N_OUT, N_STATE
from .line import line_constants, LineConstants
from .model import lever_floor, pivot_point, steers_by_line, sway_mass, turn_drift
from .params import CONSTANTS, floats, guidance_params, GuidanceOutput, GuidanceParams, \
    output_of, PARAMETERS
from .thrust import may_rest_kernel, note_wrench_kernel

__all__ = ['CONSTANTS', 'floats', 'guidance_kernel', 'guidance_params', 'GuidanceOutput',
           'GuidanceParams', 'lever_floor', 'line_constants', 'LineConstants', 'may_rest_kernel',
           'N_OUT', 'N_STATE', 'note_wrench_kernel', 'output_of', 'PARAMETERS', 'pivot_point',
           'steers_by_line', 'sway_mass', 'ThrustDirectionGuidance', 'turn_drift']
