"""``container``: the nodes of several vehicles in one process, on one executor.

rclpy's answer to C++ component containers: the plant, trajectory and controller nodes of the
vehicles in a spec file are built in this process, each with its own ROS arguments, and spun
by one executor. They share one DDS participant, so the messages between them are delivered
inside the process, and one executor thread wakes for all of them. On this 2-core machine a
wake-up costs about 0.2 ms, and with every node in its own process eight vehicles at 100 Hz
missed about 45 % of their control periods; ``bringup --vehicles N`` therefore groups a
fleet's vehicles into as many containers as there are cores (docs/interfaces.md).

Usage: ``python -m auv_afhsmc.ros.container SPEC.json`` where the spec is
``{"nodes": [{"node": "plant", "args": ["--params-file", "f.yaml", "-r", "__ns:=/auv1"]},
...]}`` (the ROS arguments of each node, as after ``--ros-args``). The controllers are added
once every plant publisher has a subscriber and, when the spec names a ``"go_file"``, that
file exists: ``bringup`` writes it once its recorder has logged a match of every plant topic. A
publisher can see a subscriber before that subscriber has matched the publisher, and a state
sent in between is lost to it; so a recording misses none of a lockstep run's first state, as
in the one-process-per-node graph.
"""
from __future__ import annotations

import json
import os
import sys
from typing import Any, Callable, Dict, List, Optional

from rclpy.node import Node

from . import node_util
from .controller_node import ControllerNode
from .plant_node import PlantNode
from .trajectory_node import TrajectoryNode

NODES: Dict[str, type] = {'plant': PlantNode, 'trajectory': TrajectoryNode,
                          'controller': ControllerNode}


def load_spec(path: str) -> Dict[str, Any]:
    """A spec file: its node list under ``nodes`` and, if any, its ``go_file``.

    :raises ValueError: on an unreadable or malformed spec, or an unknown node.
    """
    try:
        with open(path) as fh:
            spec = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ValueError(f'container spec {path}: {exc}') from None
    nodes = spec.get('nodes') if isinstance(spec, dict) else None
    if not isinstance(nodes, list) or not nodes:
        raise ValueError(f'container spec {path}: needs a non-empty "nodes" list')
    for entry in nodes:
        if not isinstance(entry, dict) or entry.get('node') not in NODES or \
                not all(isinstance(a, str) for a in entry.get('args', [])):
            raise ValueError(f'container spec {path}: bad entry {entry!r} (node one of '
                             f'{", ".join(NODES)}, args a list of strings)')
    if not isinstance(spec.get('go_file', ''), str):
        raise ValueError(f'container spec {path}: "go_file" must be a path')
    return spec


def _factory(entry: Dict[str, Any]) -> Callable[[], Node]:
    args = list(entry.get('args', []))

    def build() -> Node:
        node_util.NODE_ARGS = ['--ros-args', *args]
        try:
            return NODES[entry['node']](cli_args=['--ros-args', *args],
                                        use_global_arguments=False)
        finally:
            node_util.NODE_ARGS = None
    return build


def plants_matched(nodes: List[Node], go_file: str = '') -> bool:
    """Every publisher of every plant here has a subscriber, and ``go_file`` (if named)
    exists."""
    if go_file and not os.path.exists(go_file):
        return False
    plants = [n for n in nodes if isinstance(n, PlantNode)]
    return all(p.get_subscription_count() > 0 for n in plants for p in n.pubs.values())


def main(args: Optional[list] = None) -> int:
    """Run the nodes of a spec file in this process."""
    argv = sys.argv[1:] if args is None else args
    if len(argv) != 1:
        sys.stderr.write('usage: python -m auv_afhsmc.ros.container SPEC.json\n')
        return 2
    try:
        spec = load_spec(argv[0])
    except ValueError as exc:
        sys.stderr.write(f'error: {exc}\n')
        return 2
    nodes, go_file = spec['nodes'], spec.get('go_file', '')
    early = [_factory(e) for e in nodes if e['node'] != 'controller']
    late = [_factory(e) for e in nodes if e['node'] == 'controller']
    return node_util.run_nodes(early, args=[], late=late,
                               late_when=lambda built: plants_matched(built, go_file))


if __name__ == '__main__':
    sys.exit(main())
