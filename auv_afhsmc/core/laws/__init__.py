"""The registry of control laws, by the name the ``law`` parameter gives.

It lies in the laws' layer above the modules that hold them (``control``: the base class and
the PID; ``sliding``: the sliding-mode laws), so that neither of those imports the other back.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional

from .. import schema
from ..control import ControlLaw, controller_schema, PidLaw
from ..sliding import HsmcLaw, SlidingLaw, SmcLaw
from ..vehicle import VehicleParams

#: every law by name
LAWS: Dict[str, type] = {'pid': PidLaw, 'afhsmc': SlidingLaw, 'hsmc': HsmcLaw, 'smc': SmcLaw}


def laws() -> Dict[str, type]:
    """The available laws by name."""
    return dict(LAWS)


def make_law(params: Optional[Mapping[str, Any]] = None) -> ControlLaw:
    """Build the law named by ``law`` from controller parameters (defaults for the rest).

    :raises ValueError: on a bad or unknown parameter.
    """
    p = schema.resolve(controller_schema(), params or {})
    model = VehicleParams.from_dict(schema.section(p, 'model'))
    if p['law'] not in LAWS:
        raise ValueError(f"parameter law: {p['law']!r} is not available")
    return LAWS[p['law']](model, p, 1.0 / p['rate'])
