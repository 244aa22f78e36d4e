"""The core's layers (``auv_afhsmc.core.LAYERS``), read from the sources' imports (ast): no
module imports from a layer above its own, nothing imports in a loop, and the core imports
nothing of ROS nor of the package above it."""
import ast
from pathlib import Path
import sys

import pytest

from auv_afhsmc.core import LAYERS

CORE = Path(__file__).resolve().parents[1] / 'auv_afhsmc' / 'core'


def _module(path):
    """'guidance.line' for core/guidance/line.py, 'guidance' for its __init__."""
    parts = list(path.relative_to(CORE).with_suffix('').parts)
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def _imports(path):
    """Every import of a file, function-level ones too: (core module or None, absolute name)."""
    mod = _module(path)
    package = mod.split('.') if path.name == '__init__.py' else mod.split('.')[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package[:len(package) - (node.level - 1)] if node.level > 1 else package
            if node.level - 1 > len(package):
                yield None, '..' + (node.module or '')          # out of the core
                continue
            target = base + (node.module.split('.') if node.module else [])
            names = [target + [a.name] for a in node.names] if not node.module else [target]
            for name in names:
                yield '.'.join(name), '.'.join(name)
        elif isinstance(node, ast.ImportFrom):
            yield None, node.module
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield None, a.name


def _graph():
    files = sorted(p for p in CORE.rglob('*.py') if '__pycache__' not in p.parts)
    modules = {_module(p) for p in files}
    graph, outside = {}, {}
    for p in files:
        mod = _module(p)
        deps = set()
        for inside, name in _imports(p):
            if inside is None:
                outside.setdefault(mod, set()).add(name)
                continue
            while inside and inside not in modules:             # from .x import a_function
                inside = inside.rpartition('.')[0]
            if inside and inside != mod:
                deps.add(inside)
        graph[mod] = deps
    return graph, outside


def _layer(mod):
    top = mod.split('.')[0]
    found = [k for k, layer in enumerate(LAYERS) if top in layer]
    assert len(found) == 1, f'core.{mod}: in {len(found)} layers of core.LAYERS'
    return found[0]


def test_every_core_module_is_in_one_layer_and_imports_none_above_it():
    graph, _ = _graph()
    up = [f'{m} (layer {_layer(m)}) imports {d} (layer {_layer(d)})'
          for m, deps in sorted(graph.items()) if m for d in sorted(deps) if d
          and _layer(d) > _layer(m)]
    assert not up, up


def test_the_core_imports_in_no_loop():
    graph, _ = _graph()
    state, loops = {}, []

    def visit(m, path):
        state[m] = 'open'
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 'open':
                loops.append(' -> '.join(path[path.index(d):] + [d]))
            elif d not in state:
                visit(d, path + [d])
        state[m] = 'done'
    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not loops, loops


def test_the_core_imports_nothing_of_ros_nor_of_the_package_above_it():
    _, outside = _graph()
    ros = ('rclpy', 'rosidl', 'rosbag2', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'sensor_msgs',
           'tf2_msgs', 'diagnostic_msgs', 'rosgraph_msgs', 'builtin_interfaces', 'std_srvs')
    bad = [f'{m}: {n}' for m, names in sorted(outside.items()) for n in sorted(names)
           if n.startswith('..') or n.startswith('auv_afhsmc') or n.split('.')[0] in ros]
    assert not bad, bad


@pytest.mark.parametrize('added,message', [
    ({'schema.py': 'from .simulation import simulate'}, 'imports simulation'),
    ({'schema.py': 'import rclpy'}, 'rclpy'),
    ({'schema.py': 'from .jit import njit', 'jit.py': 'from .schema import Param'},
     'jit -> schema -> jit'),
])
def test_the_checks_see_an_upward_import_a_ros_one_and_a_loop(tmp_path, monkeypatch, added,
                                                              message):
    """The same checks over a copy of the core with late imports added to it."""
    import shutil
    copy = tmp_path / 'core'
    shutil.copytree(CORE, copy, ignore=shutil.ignore_patterns('__pycache__'))
    for name, line in added.items():
        f = copy / name
        f.write_text(f.read_text() + f'\n\ndef _late():\n    {line}\n')
    monkeypatch.setattr(sys.modules[__name__], 'CORE', copy)
    failed = []
    for check in (test_every_core_module_is_in_one_layer_and_imports_none_above_it,
                  test_the_core_imports_in_no_loop,
                  test_the_core_imports_nothing_of_ros_nor_of_the_package_above_it):
        try:
            check()
        except AssertionError as exc:
            failed.append(str(exc))
    assert any(message in f for f in failed), failed


def _index_names(tree):
    """Names used in subscripts, alone or in an offset (``a[NAME]``, ``a[NAME + i]``,
    ``a[NAME:NAME + 3]``, ``a[NAME, i]``)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Subscript):
            for sub in ast.walk(node.slice):
                if isinstance(sub, ast.Name) and sub.id.lstrip('_').isupper():
                    out.add(sub.id)
    return out


def _literal_ints(tree):
    """Module-level names bound to integers typed in: ``A = 7``, ``A, B = 1, 2``,
    ``A, B = range(2)``."""
    out = {}
    for node in tree.body:
        if not isinstance(node, ast.Assign):
            continue
        for target in node.targets:
            names = [target] if isinstance(target, ast.Name) else \
                list(target.elts) if isinstance(target, ast.Tuple) else []
            value = node.value
            typed = (isinstance(value, ast.Constant) and type(value.value) is int) or \
                (isinstance(value, ast.Tuple) and all(
                    isinstance(v, ast.Constant) and type(v.value) is int for v in value.elts)) \
                or (isinstance(value, ast.Call) and getattr(value.func, 'id', '') == 'range') \
                or (isinstance(value, ast.BinOp) and any(
                    isinstance(v, ast.Constant) for v in (value.left, value.right)))
            if typed:
                out.update({n.id: node.lineno for n in names if isinstance(n, ast.Name)})
    return out


def test_no_index_into_a_packed_array_is_typed_by_hand():
    """Every index constant the kernels use comes from a :class:`core.layout.Layout`."""
    files = sorted(p for p in CORE.rglob('*.py') if '__pycache__' not in p.parts)
    trees = {p: ast.parse(p.read_text()) for p in files}
    used = set().union(*(_index_names(t) for t in trees.values()))
    typed = [f'core/{p.relative_to(CORE)}:{line} {name}' for p, t in trees.items()
             for name, line in sorted(_literal_ints(t).items()) if name in used]
    assert not typed, typed


def test_the_typed_index_check_sees_one(tmp_path, monkeypatch):
    import shutil
    copy = tmp_path / 'core'
    shutil.copytree(CORE, copy, ignore=shutil.ignore_patterns('__pycache__'))
    f = copy / 'dynamics.py'
    f.write_text(f.read_text() + '\n\n_X_HAND = 7\n\n\ndef _f(a):\n    return a[_X_HAND + 1]\n')
    monkeypatch.setattr(sys.modules[__name__], 'CORE', copy)
    with pytest.raises(AssertionError, match='dynamics.py:[0-9]+ _X_HAND'):
        test_no_index_into_a_packed_array_is_typed_by_hand()
