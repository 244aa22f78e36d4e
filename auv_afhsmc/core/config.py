"""Run configuration: ROS 2 parameters files merged into one set per node.

Layers, later ones winning: the schema defaults, the vehicle file (``config/vehicles/<name>.yaml``
or a path; ``paper``, Table 3, by default: the plant's vehicle and the controller's nominal model
alike), the case file (``config/<case>.yaml`` or a
path), then each ``--params-file``. A parameters file is the standard ROS 2 form
``node_name: {ros__parameters: {...}}`` (``/**`` applies to every node); nested keys are
flattened to dotted names. ``auv-afhsmc sim`` and ``bringup`` both use :func:`run_config`, so
the two run the same numbers.
"""
from __future__ import annotations

import copy
import os
from pathlib import Path
import sys
from typing import Any, Dict, Iterable, Mapping, Optional, Tuple

import yaml

from . import schema
from .estimator import SCHEMA as ESTIMATOR
from .laws import controller_schema
from .plant import SCHEMA as PLANT
from .trajectory import TRAJECTORY
from .vehicle import VehicleParams

NODES = ('plant', 'controller', 'trajectory', 'estimator', 'recorder', 'player')
CASES = ('case1', 'case2')
#: the vehicle of the paper's Table 3, the default
DEFAULT_VEHICLE = 'paper'


def node_schemas() -> Dict[str, Dict[str, schema.Param]]:
    """The parameter schema of each node that the run configuration fills in."""
    return {'plant': PLANT, 'controller': controller_schema(), 'trajectory': TRAJECTORY,
            'estimator': ESTIMATOR}


def config_dir() -> Path:
    """The package's ``config`` folder: installed share (ament or prefix) or the source tree."""
    candidates = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix) / 'share' / 'auv_afhsmc' / 'config')
    candidates.append(Path(sys.prefix) / 'share' / 'auv_afhsmc' / 'config')
    candidates.append(Path(__file__).resolve().parents[2] / 'config')
    for c in candidates:
        if (c / 'vehicles' / f'{DEFAULT_VEHICLE}.yaml').is_file():
            return c
    raise FileNotFoundError('auv_afhsmc config folder (vehicles/paper.yaml) not found in '
                            + ', '.join(map(str, candidates)))


#: parsed parameters files by (path, size, mtime): a study's runs read the same files
_PARSED: Dict[Tuple[str, int, int], Dict[str, Dict[str, Any]]] = {}


def load_params_file(path: str) -> Dict[str, Dict[str, Any]]:
    """Parse a ROS 2 parameters file into ``{node: {dotted_name: value}}`` (a fresh copy; a
    file parsed before and unchanged since is not parsed again).

    :raises ValueError: when the file is not a parameters file.
    """
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ValueError(f'{path}: cannot read ({exc.strerror})') from None
    key = (os.path.abspath(path), st.st_size, st.st_mtime_ns)
    if key not in _PARSED:
        if len(_PARSED) > 64:
            _PARSED.clear()
        _PARSED[key] = _parse_params_file(path)
    return copy.deepcopy(_PARSED[key])


def read_yaml(path: str) -> Any:
    """A YAML file's tree.

    :raises ValueError: naming the file when it cannot be read or is not YAML.
    """
    try:
        return yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f'{path}: cannot read ({exc.strerror})') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'{path}: not valid YAML ({exc})') from None


def _parse_params_file(path: str) -> Dict[str, Dict[str, Any]]:
    """:func:`load_params_file` without the cache."""
    tree = read_yaml(path)
    if tree is None:
        return {}
    if not isinstance(tree, dict):
        raise ValueError(f'{path}: not a ROS 2 parameters file (top level is not a mapping)')
    out: Dict[str, Dict[str, Any]] = {}
    for node, body in tree.items():
        name = str(node).strip('/').split('/')[-1]
        if not isinstance(body, dict) or 'ros__parameters' not in body:
            raise ValueError(f'{path}: node {node!r} has no ros__parameters')
        out.setdefault(name, {}).update(schema.flatten(body['ros__parameters'] or {}))
    return out


def merge(layers: Iterable[Mapping[str, Mapping[str, Any]]]) -> Dict[str, Dict[str, Any]]:
    """Merge node parameter layers; ``**`` entries apply to every node."""
    out: Dict[str, Dict[str, Any]] = {n: {} for n in NODES}
    for layer in layers:
        for node, values in layer.items():
            targets = NODES if node == '**' else (node,)
            for t in targets:
                out.setdefault(t, {}).update(values)
    return out


def case_file(case: str) -> Path:
    """``case1``/``case2`` -> the shipped case file; anything else is a path."""
    if case in CASES:
        return config_dir() / f'{case}.yaml'
    return Path(case)


def vehicles() -> Tuple[str, ...]:
    """The names of the shipped vehicle files (``config/vehicles/<name>.yaml``)."""
    return tuple(sorted(f.stem for f in (config_dir() / 'vehicles').glob('*.yaml')))


def vehicle_file(vehicle: str) -> Path:
    """A shipped vehicle's name -> its file; anything else is a path.

    :raises ValueError: when it is neither.
    """
    f = config_dir() / 'vehicles' / f'{vehicle}.yaml'
    if f.is_file():
        return f
    if Path(vehicle).is_file():
        return Path(vehicle)
    raise ValueError(f'vehicle {vehicle!r}: no such vehicle (shipped: '
                     f'{", ".join(vehicles())}) or file')


def run_config(case: Optional[str] = 'case1', params_files: Iterable[str] = (),
               overrides: Optional[Mapping[str, Mapping[str, Any]]] = None,
               vehicle: Optional[str] = None) -> Dict[str, Dict[str, Any]]:
    """The merged, validated parameters of every node for one run.

    :param vehicle: a shipped vehicle's name or a vehicle file (default ``paper``).
    :raises ValueError: naming the node and parameter of the first bad value.
    """
    layers = [load_params_file(str(vehicle_file(vehicle or DEFAULT_VEHICLE)))]
    if case:
        f = case_file(case)
        if not f.is_file():
            raise ValueError(f'case {case!r}: no such case or file')
        layers.append(load_params_file(str(f)))
    layers.extend(load_params_file(p) for p in params_files)
    if overrides:
        layers.append(overrides)
    merged = merge(layers)
    _follow(merged)
    schemas = node_schemas()
    for node, values in merged.items():
        if node in schemas:
            try:
                merged[node] = schema.resolve(schemas[node], values, strict=False)
            except ValueError as exc:
                raise ValueError(f'{node}: {exc}') from None
            unknown = sorted(set(values) - set(schemas[node]) - {'use_sim_time'})
            if unknown:
                raise ValueError(f'{node}: unknown parameter {unknown[0]!r}'
                                 + _constant_hint(unknown[0]))
    return merged


def _constant_hint(key: str) -> str:
    """Why a ``guidance.<name>`` that is one of the guidance's design constants is refused."""
    from .guidance.params import DESIGN
    name = key[len('guidance.'):] if key.startswith('guidance.') else ''
    return (f': {name} is a design constant of the guidance, not a parameter '
            '(docs/parameters.md)') if name in DESIGN else ''


def _follow(merged: Dict[str, Dict[str, Any]]) -> None:
    """The estimator's parameters its section leaves out that follow the run: its nominal
    model is the controller's (``model.*``), its step the control period, its prior the
    plant's initial pose."""
    est = merged.setdefault('estimator', {})
    try:
        ctrl = schema.resolve(controller_schema(), merged.get('controller', {}), strict=False)
        plant = schema.resolve(PLANT, merged.get('plant', {}), strict=False)
    except ValueError:
        return                  # the checks of run_config name the bad value
    for k, v in ctrl.items():
        if k.startswith('model.'):
            est.setdefault(k, v)
    est.setdefault('period', plant['control_period'])
    est.setdefault('initial_pose', plant['initial_pose'])


def plant_vehicle(config: Mapping[str, Mapping[str, Any]]) -> VehicleParams:
    """The plant's vehicle of a run configuration (its actuator limits, for one)."""
    return VehicleParams.from_dict(schema.section(config['plant'], 'vehicle'))


def unflatten(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Dotted names back to nested mappings (the layout rcl's YAML parser reads)."""
    tree: Dict[str, Any] = {}
    for name, v in values.items():
        *head, last = name.split('.')
        node = tree
        for h in head:
            node = node.setdefault(h, {})
        node[last] = v
    return tree


def to_params_yaml(config: Mapping[str, Mapping[str, Any]]) -> str:
    """Serialize a run configuration as one ROS 2 parameters file.

    Each node's section is keyed ``/**/<node>``, so it applies in any namespace (the nodes run
    in ``/auv`` by default and a fleet remaps it); a bare ``plant:`` would only match a node in
    the root namespace and be silently ignored. Empty lists are left out: their type cannot be
    told from the YAML.
    """
    tree = {f'/**/{node}': {'ros__parameters': unflatten(
        {k: v for k, v in values.items() if not (isinstance(v, list) and not v)})}
        for node, values in config.items() if values}
    return yaml.safe_dump(tree, sort_keys=False)
