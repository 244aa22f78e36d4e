"""A study file: what to run, as factors and a design, expanded into seeded runs.

A study (``docs/studies.md``) names its factors, each a list of levels:

- ``vehicles``: a shipped vehicle (``paper``, ``remus100``, ...), ``{file: PATH}``,
  ``{family: N, seed: S}`` (N fixed vehicles of vehicles.md's envelope, ``core/family.py``),
  ``envelope`` (a new envelope vehicle drawn for each run) or ``{perturbed: P}`` (the paper's
  vehicle, plant mass, inertia, added mass and damping each scaled by U(1 - P, 1 + P) per run,
  the nominal model unchanged);
- ``setpoints``: ``case1``, ``[x, y, z, psi]`` [m, m, m, rad], ``{random: R}`` (within R m,
  any heading, depth 1-10 m, per run) or ``{around_case1: {xy: 2, z: 1, psi: 0.2}}`` (case 1
  moved by uniform draws, per run);
- ``currents``: a speed [m/s] (towards 0 rad), ``{speed: S, direction: D}``,
  ``{speed: S, directions: K}`` (K directions evenly spaced) or ``{random: MAX}`` (a speed
  U(0, MAX) towards a uniform direction, per run);
- ``waves``: ``off`` or the plant's ``waves.*`` parameters as a mapping;
- ``laws``: every run is run by each law, on the same draws (a paired comparison);
- ``params``: parameters of the plant, controller or trajectory node for every run, over what
  the levels set (``{controller: {guidance.line_cur_share: 0.08}}``).

The design is ``factorial`` (every combination of the levels, ``replicates`` times) or
``random`` (``runs`` draws, each picking a level of every factor at random). Run ``i`` draws
everything from ``numpy.random.default_rng([seed, i])`` and seeds the plant's random processes
with :func:`plant_seed`, so a run is the same wherever and whenever it runs. A run here is a
plain mapping (picklable, JSON-able): the evaluation needs nothing else.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

from ..core.family import as_overrides, family, random_setpoint, random_vehicle
from ..core.trajectory import CASE1

#: the paper vehicle's parameters a ``perturbed`` level scales (name, Table 3 value)
PERTURBED = (('m', 18.5), ('I_z', 1.57), ('Y_v_dot', -0.85), ('N_r_dot', -2.15),
             ('X_u', 6.53), ('Y_v', 0.08), ('N_r', -12.32))
FACTORS = ('vehicles', 'setpoints', 'currents', 'waves')
DESIGNS = ('factorial', 'random')
#: the keys of a study file's ``study:`` mapping, with their defaults
DEFAULTS: Dict[str, Any] = {
    'name': 'study', 'duration': 120.0, 'seed': 0, 'design': 'random', 'runs': 20,
    'replicates': 1, 'laws': ['afhsmc'], 'vehicles': ['paper'], 'setpoints': ['case1'],
    'currents': [0.0], 'waves': ['off'], 'params': {},
}


class StudyError(ValueError):
    """A study file that cannot be run; the message names the key."""


def plant_seed(seed: int, index: int) -> int:
    """The plant's ``seed`` of run ``index`` (its noise, waves and current variation)."""
    return int(np.random.SeedSequence([seed, index, 1]).generate_state(1)[0] & 0x7FFFFFFF)


def _number(where: str, v: Any, lo: float = -math.inf) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < lo:
        raise StudyError(f'{where}: expected a finite number >= {lo}, got {v!r}')
    return float(v)


def _count(where: str, v: Any, lo: int = 1) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise StudyError(f'{where}: expected an integer >= {lo}, got {v!r}')
    return v


def _one_key(where: str, entry: Mapping[str, Any], keys: Sequence[str]) -> str:
    known = [k for k in entry if k in keys]
    if len(known) != 1:
        raise StudyError(f'{where}: expected one of {", ".join(keys)}, got {dict(entry)!r}')
    return known[0]


Levels = Optional[List[Dict[str, Any]]]


def _levels(factor: str, entries: Sequence[Any], parse: Callable[[str, Any], Levels],
            expected: str) -> List[Dict[str, Any]]:
    """Every entry of a factor's list as its levels; ``parse(where, entry)`` gives them, or
    None for an entry of no known form (refused, naming ``expected``)."""
    out: List[Dict[str, Any]] = []
    for n, e in enumerate(entries):
        where = f'{factor}[{n}]'
        got = parse(where, e)
        if got is None:
            raise StudyError(f'{where}: expected {expected}, got {e!r}')
        out.extend(got)
    return out


def _vehicle(where: str, e: Any) -> Levels:
    from ..core.config import vehicle_file, vehicles
    if e == 'envelope':
        return [{'kind': 'envelope', 'label': 'envelope'}]
    if isinstance(e, str):
        if e not in vehicles():
            raise StudyError(f'{where}: no shipped vehicle {e!r} (shipped: '
                             f'{", ".join(vehicles())}); a file goes as {{file: PATH}}')
        return [{'kind': 'shipped', 'label': e, 'vehicle': e}]
    if not isinstance(e, Mapping):
        return None
    key = _one_key(where, e, ('file', 'family', 'perturbed'))
    if key == 'file':
        try:
            path = str(vehicle_file(str(e['file'])))
        except ValueError as exc:
            raise StudyError(f'{where}: {exc}') from None
        return [{'kind': 'shipped', 'label': Path(path).stem, 'vehicle': path}]
    if key == 'family':
        k = _count(where + '.family', e['family'])
        s = _count(where + '.seed', e.get('seed', 0), 0)
        return [{'kind': 'fixed', 'label': f'family{s}:{j}', 'params': v}
                for j, v in enumerate(family(k, s))]
    return [{'kind': 'perturbed', 'label': 'perturbed',
             'spread': _number(where + '.perturbed', e['perturbed'], 0.0)}]


def _setpoint(where: str, e: Any) -> Levels:
    if e == 'case1':
        return [{'kind': 'case1'}]
    if isinstance(e, (list, tuple)):
        if len(e) != 4:
            raise StudyError(f'{where}: a set-point is [x, y, z, psi], got {e!r}')
        return [{'kind': 'fixed',
                 'setpoint': [_number(f'{where}[{i}]', v) for i, v in enumerate(e)]}]
    if not isinstance(e, Mapping):
        return None
    if _one_key(where, e, ('random', 'around_case1')) == 'random':
        return [{'kind': 'random', 'radius': _number(where + '.random', e['random'], 1.0)}]
    a = dict({'xy': 2.0, 'z': 1.0, 'psi': 0.2}, **(e['around_case1'] or {}))
    return [{'kind': 'around_case1',
             **{k: _number(f'{where}.{k}', a[k], 0.0) for k in ('xy', 'z', 'psi')}}]


def _current(where: str, e: Any) -> Levels:
    if isinstance(e, (int, float)) and not isinstance(e, bool):
        return [{'kind': 'fixed', 'speed': _number(where, e, 0.0), 'direction': 0.0}]
    if isinstance(e, Mapping) and 'random' in e:
        return [{'kind': 'random', 'max': _number(where + '.random', e['random'], 0.0)}]
    if not (isinstance(e, Mapping) and 'speed' in e):
        return None
    s = _number(where + '.speed', e['speed'], 0.0)
    if 'directions' in e:
        k = _count(where + '.directions', e['directions'])
        return [{'kind': 'fixed', 'speed': s, 'direction': 2.0 * math.pi * j / k}
                for j in range(k)]
    return [{'kind': 'fixed', 'speed': s,
             'direction': _number(where + '.direction', e.get('direction', 0.0))}]


def _waves(where: str, e: Any) -> Levels:
    if e == 'off' or e is False:
        return [{'label': 'off', 'params': {}}]
    if isinstance(e, Mapping):
        return [{'label': json.dumps(dict(e), sort_keys=True),
                 'params': {f'waves.{k}': v for k, v in e.items()}}]
    return None


def vehicle_levels(entries: Sequence[Any]) -> List[Dict[str, Any]]:
    """The levels of the ``vehicles`` factor (module docstring)."""
    return _levels('vehicles', entries, _vehicle, 'a vehicle name, envelope or a mapping')


def setpoint_levels(entries: Sequence[Any]) -> List[Dict[str, Any]]:
    """The levels of the ``setpoints`` factor (module docstring)."""
    return _levels('setpoints', entries, _setpoint, 'case1, [x, y, z, psi] or a mapping')


def current_levels(entries: Sequence[Any]) -> List[Dict[str, Any]]:
    """The levels of the ``currents`` factor (module docstring)."""
    return _levels('currents', entries, _current,
                   'a speed, {speed, direction}, {speed, directions} or {random: MAX}')


def wave_levels(entries: Sequence[Any]) -> List[Dict[str, Any]]:
    """The levels of the ``waves`` factor: ``off`` or plant ``waves.*`` values."""
    return _levels('waves', entries, _waves, 'off or a mapping of waves.* parameters')


def _params(tree: Any) -> Dict[str, Dict[str, Any]]:
    """The ``params`` key: parameters of the plant, controller or trajectory node for every
    run (``{controller: {guidance.line_cur_share: 0.08}}``), checked against the nodes' schemas
    when the runs are built."""
    if not isinstance(tree, Mapping):
        raise StudyError(f'params: expected a mapping of node -> parameters, got {tree!r}')
    out: Dict[str, Dict[str, Any]] = {}
    for node, values in tree.items():
        if node not in ('plant', 'controller', 'trajectory') or not isinstance(values, Mapping):
            raise StudyError(f'params.{node}: expected plant, controller or trajectory with a '
                             'mapping of parameters')
        out[str(node)] = {str(k): v for k, v in values.items()}
    try:                    # a bad name or value is refused now, not in a worker
        from ..core.config import run_config
        run_config('case1', overrides=out)
    except ValueError as exc:
        raise StudyError(f'params: {exc}') from None
    return out


class Study:
    """A parsed study (module docstring): its settings and the levels of its factors.

    :param spec: the ``study:`` mapping of a study file (keys of :data:`DEFAULTS`).
    :raises StudyError: naming the first bad key.
    """

    def __init__(self, spec: Mapping[str, Any]) -> None:
        unknown = sorted(set(spec) - set(DEFAULTS))
        if unknown:
            raise StudyError(f'unknown study keys {unknown} (known: {sorted(DEFAULTS)})')
        s = dict(copy.deepcopy(DEFAULTS), **copy.deepcopy(dict(spec)))
        self.spec = s
        self.name = str(s['name'])
        self.duration = _number('duration', s['duration'], 1e-3)
        self.seed = _count('seed', s['seed'], 0)
        if s['design'] not in DESIGNS:
            raise StudyError(f'design: one of {", ".join(DESIGNS)}, got {s["design"]!r}')
        self.design = s['design']
        self.runs = _count('runs', s['runs'])
        self.replicates = _count('replicates', s['replicates'])
        for f in FACTORS + ('laws',):
            if not isinstance(s[f], list) or not s[f]:
                raise StudyError(f'{f}: expected a non-empty list, got {s[f]!r}')
        from ..core.laws import LAWS
        bad = [law for law in s['laws'] if law not in LAWS]
        if bad:
            raise StudyError(f'laws: unknown {bad} (known: {", ".join(LAWS)})')
        self.laws: List[str] = [str(x) for x in s['laws']]
        self.params = _params(s['params'])
        self.levels = {'vehicles': vehicle_levels(s['vehicles']),
                       'setpoints': setpoint_levels(s['setpoints']),
                       'currents': current_levels(s['currents']),
                       'waves': wave_levels(s['waves'])}

    @property
    def n_runs(self) -> int:
        """Runs of the design (each is run by every law)."""
        if self.design == 'random':
            return self.runs
        return self.replicates * math.prod(len(v) for v in self.levels.values())

    def fingerprint(self) -> str:
        """A digest of everything that decides the table (a resumed study must match it)."""
        body = json.dumps({'spec': self.spec, 'levels': self.levels}, sort_keys=True,
                          default=str)
        return hashlib.sha256(body.encode()).hexdigest()[:16]

    def run(self, index: int) -> Dict[str, Any]:
        """Run ``index`` of the design: its draws, overrides and input columns."""
        if not 0 <= index < self.n_runs:
            raise IndexError(f'run {index} of a study of {self.n_runs}')
        rng = np.random.default_rng([self.seed, index])
        if self.design == 'factorial':
            sizes = [len(self.levels[f]) for f in FACTORS]
            picks = list(np.unravel_index(index // self.replicates, sizes))
        else:       # a factor of one level draws nothing for its pick
            picks = [int(rng.integers(len(self.levels[f]))) if len(self.levels[f]) > 1 else 0
                     for f in FACTORS]
        lv = {f: self.levels[f][int(k)] for f, k in zip(FACTORS, picks)}
        run = _draw(rng, index, self.seed, self.duration, lv)
        for node, values in self.params.items():       # the study's own settings last
            run['overrides'][node].update(values)
        return run

    def all_runs(self) -> List[Dict[str, Any]]:
        """Every run of the design, in order."""
        return [self.run(i) for i in range(self.n_runs)]


def _draw(rng: np.random.Generator, index: int, seed: int, duration: float,
          lv: Mapping[str, Dict[str, Any]]) -> Dict[str, Any]:
    """One run from its levels, drawing in the order vehicle, set-point, current."""
    v, sp, cu, wv = lv['vehicles'], lv['setpoints'], lv['currents'], lv['waves']
    plant: Dict[str, Any] = {}
    controller: Dict[str, Any] = {}
    vehicle = None
    if v['kind'] == 'shipped':
        vehicle = v['vehicle']
    elif v['kind'] in ('fixed', 'envelope'):
        over = as_overrides(v['params'] if v['kind'] == 'fixed' else random_vehicle(rng))
        plant.update(over['plant'])
        controller.update(over['controller'])
    else:
        p = v['spread']
        plant.update({f'vehicle.{k}': val * float(rng.uniform(1 - p, 1 + p))
                      for k, val in PERTURBED})
    if sp['kind'] == 'case1':
        target = list(CASE1)
    elif sp['kind'] == 'fixed':
        target = list(sp['setpoint'])
    elif sp['kind'] == 'random':
        target = random_setpoint(rng)
        r = math.hypot(target[0], target[1])        # vehicles.md's 1-30 m, scaled to R
        if sp['radius'] != 30.0 and r > 0.0:
            target[0] *= sp['radius'] / 30.0
            target[1] *= sp['radius'] / 30.0
    else:
        target = [CASE1[0] + rng.uniform(-sp['xy'], sp['xy']),
                  CASE1[1] + rng.uniform(-sp['xy'], sp['xy']),
                  CASE1[2] + rng.uniform(-sp['z'], sp['z']),
                  CASE1[3] + rng.uniform(-sp['psi'], sp['psi'])]
    if cu['kind'] == 'random':
        speed = float(rng.uniform(0, cu['max']))
        direction = float(rng.uniform(-math.pi, math.pi))
    else:
        speed, direction = cu['speed'], cu['direction']
    plant.update({'current.speed': speed, 'current.direction': direction,
                  'seed': plant_seed(seed, index)}, **wv['params'])
    target = [float(x) for x in target]
    trajectory = ({} if sp['kind'] == 'case1'
                  else {'case': 'setpoint', 'setpoint': target})
    return {'run': index, 'vehicle': vehicle, 'duration': duration,
            'overrides': {'plant': plant, 'controller': controller, 'trajectory': trajectory},
            'case1': sp['kind'] == 'case1',
            'inputs': {'vehicle': v['label'], 'setpoint_x': target[0], 'setpoint_y': target[1],
                       'setpoint_z': target[2], 'setpoint_psi': target[3],
                       'current_speed': speed, 'current_direction': direction,
                       'waves': wv['label'], 'seed': seed}}


def load(path: str, overrides: Optional[Mapping[str, Any]] = None) -> Study:
    """A study file (YAML with a top-level ``study:`` mapping); ``overrides`` replace keys.

    :raises StudyError: when the file is missing, not YAML, or a key is bad.
    """
    from ..core.config import read_yaml
    try:
        tree = read_yaml(path)
    except ValueError as exc:
        raise StudyError(str(exc)) from None
    if not isinstance(tree, dict) or not isinstance(tree.get('study'), dict):
        raise StudyError(f'{path}: a study file has a top-level "study:" mapping')
    spec = dict(tree['study'])
    spec.update(overrides or {})
    try:
        return Study(spec)
    except StudyError as exc:
        raise StudyError(f'{path}: {exc}') from None


def shorthand(runs: int, laws: Sequence[str], seed: int = 0, duration: float = 120.0,
              spread: float = 0.2, current_max: float = 0.2, family_draws: bool = False
              ) -> Study:
    """The study of ``sweep``'s flags: ``runs`` random draws of the paper's vehicle perturbed
    by ``spread`` around case 1 (or, with ``family_draws``, an envelope vehicle and a set-point
    within 30 m), a current up to ``current_max``."""
    if family_draws:
        vehicles: List[Any] = ['envelope']
        setpoints: List[Any] = [{'random': 30.0}]
    else:
        vehicles, setpoints = [{'perturbed': spread}], [{'around_case1': {}}]
    return Study({'name': 'sweep', 'design': 'random', 'runs': runs, 'seed': seed,
                  'duration': duration, 'laws': list(laws), 'vehicles': vehicles,
                  'setpoints': setpoints, 'currents': [{'random': current_max}]})


def batches(indices: Sequence[int], size: int) -> List[List[int]]:
    """``indices`` in consecutive batches of ``size`` (the engine's tasks)."""
    it = iter(indices)
    return [list(b) for b in iter(lambda: list(itertools.islice(it, size)), [])]
