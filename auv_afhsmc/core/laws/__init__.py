"""The control laws, one module each, and their registry.

A law is a :class:`control.ControlLaw` subclass with its name, its kernel (compiled for
:data:`control.LAW_SIGNATURE`), its parameters (``PARAMETERS``, a section of the controller's
schema) and the layout of its own constants (``CONSTANTS``). Adding one is its module and its
line in :data:`LAWS`: the schema, the ``law`` choice, the compiled loop and the nodes take it
from here.
"""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional

from .. import schema
from ..control import ControlLaw, CONTROLLER
from ..vehicle import VehicleParams
from .ismc import IsmcLaw
from .pid import PidLaw
from .sliding import HsmcLaw, SlidingLaw, SmcLaw

#: every law by name, the default first
LAWS: Dict[str, type] = {law.name: law for law in (SlidingLaw, HsmcLaw, SmcLaw, PidLaw, IsmcLaw)}


def laws() -> Dict[str, type]:
    """The available laws by name."""
    return dict(LAWS)


def controller_schema() -> Dict[str, schema.Param]:
    """All controller parameters: the choice of law, the parameters every law has, each law's
    own, and the nominal model ``model.*``."""
    names = ', '.join(LAWS)
    out = {'law': schema.Param(next(iter(LAWS)), f'control law: {names}',
                               schema.one_of(*LAWS))}
    out.update(CONTROLLER)
    for law in LAWS.values():
        out.update(law.PARAMETERS)
    out.update({f'model.{k}': v for k, v in schema.VEHICLE.items()})
    return out


def make_law(params: Optional[Mapping[str, Any]] = None) -> ControlLaw:
    """Build the law named by ``law`` from controller parameters (defaults for the rest).

    :raises ValueError: on a bad or unknown parameter.
    """
    p = schema.resolve(controller_schema(), params or {})
    model = VehicleParams.from_dict(schema.section(p, 'model'))
    if p['law'] not in LAWS:
        raise ValueError(f"parameter law: {p['law']!r} is not available")
    return LAWS[p['law']](model, p, 1.0 / p['rate'])
