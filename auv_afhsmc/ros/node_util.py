"""Helpers every node uses: schema-driven parameter declaration and validation, and main()."""
from __future__ import annotations

import faulthandler
import os
import signal
import sys
from typing import Any, Callable, Dict, List, Mapping, Optional

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ..core import schema


def _ros_value(v: Any) -> Any:
    """ROS parameter values (array.array, tuples) as plain Python values."""
    if hasattr(v, 'tolist'):
        return v.tolist()
    if isinstance(v, tuple):
        return list(v)
    return v


def declare_schema(node: Node, params: Mapping[str, schema.Param],
                   on_change: Optional[Callable[[Dict[str, Any]], Optional[str]]] = None
                   ) -> Dict[str, Any]:
    """Declare every parameter of a schema at once with its description, validate the start
    values, and install an on-set-parameters callback that refuses bad values with a reason.

    ``on_change(new_values)`` may refuse a change that passes the per-value checks (return a
    reason) or apply it (return None). Returns the validated start values.

    :raises ValueError: when a start value (from ``--params-file`` or ``-p``) is refused.
    """
    _bare_name_sections(node, params)
    decls = []
    for name, p in params.items():
        desc = ParameterDescriptor(description=p.description)
        default = p.default
        if isinstance(default, list) and not default:
            decls.append((name, Parameter.Type.STRING_ARRAY, desc))
        else:
            decls.append((name, default, desc))
    node.declare_parameters('', decls)
    values = {name: _start_value(node, name, p.default) for name, p in params.items()}
    for name, v in values.items():
        why = schema.check(params, name, v)
        if why:
            raise ValueError(f'parameter {name}: {why}')
        values[name] = schema.to_default_type(params[name].default, v)

    def callback(changes: List[Parameter]) -> SetParametersResult:
        new = dict(values)
        for c in changes:
            if c.name not in params:
                continue
            v = _ros_value(c.value)
            why = schema.check(params, c.name, v)
            if why:
                return SetParametersResult(successful=False, reason=f'{c.name}: {why}')
            new[c.name] = schema.to_default_type(params[c.name].default, v)
        if on_change is not None:
            why = on_change(new)
            if why:
                return SetParametersResult(successful=False, reason=why)
        values.update(new)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
    return values


#: the ROS arguments of the node being built in a container (``container.py``), else None:
#: then the process's own arguments are the node's
NODE_ARGS: Optional[List[str]] = None


def params_files(argv: Optional[List[str]] = None) -> List[str]:
    """The ``--params-file`` paths among the ROS arguments of ``argv`` (by default those of the
    node being built: :data:`NODE_ARGS` in a container, else sys.argv)."""
    if argv is None:
        argv = NODE_ARGS if NODE_ARGS is not None else sys.argv
    argv = list(argv)
    out = []
    ros = False
    for i, a in enumerate(argv):
        if a == '--ros-args':
            ros = True
        elif a == '--':
            ros = False
        elif ros and a == '--params-file' and i + 1 < len(argv):
            out.append(argv[i + 1])
    return out


def _bare_name_sections(node: Node, params: Mapping[str, schema.Param]) -> None:
    """Apply ``<node_name>: ros__parameters:`` sections of the --params-file files to a node that
    runs in a namespace (docs/interfaces.md writes ``plant: ros__parameters: ...`` for
    /auv/plant, but rcl matches such a section only to /plant).

    Only names that rcl did not already set (from a matching section or ``-p``) are filled, so
    ``-p`` and namespaced or wildcard sections keep their precedence.
    """
    if node.get_namespace() in ('', '/'):
        return                      # rcl has matched the bare name already
    from ..core.config import load_params_file
    overrides = node._parameter_overrides          # rclpy's start values of this node
    for path in params_files():
        try:
            section = load_params_file(path).get(node.get_name(), {})
        except (OSError, ValueError):
            continue                # rcl reports an unreadable file itself
        for name, value in section.items():
            if name in params and name not in overrides:
                why = schema.check(params, name, value)
                if why:
                    raise ValueError(f'parameter {name} ({path}): {why}')
                value = schema.to_default_type(params[name].default, value)
                overrides[name] = Parameter(name, value=value)


def _start_value(node: Node, name: str, default: Any) -> Any:
    """A declared parameter's value; an empty-list parameter left unset is its default."""
    try:
        return _ros_value(node.get_parameter(name).value)
    except ParameterUninitializedException:
        return default


#: wall time the rclpy teardown of a stopping node may take before the process exits [s]
TEARDOWN_TIMEOUT = 10.0


def _teardown(executor: Executor, nodes: List[Node], code: int) -> None:
    """Remove and destroy the nodes (their DDS entities leave the graph cleanly) and shut rclpy
    down.

    The EventsExecutor's own shutdown now and then never returned (about 1 in 4 short fleet
    runs here), stuck in C++ with the GIL held, so no Python watchdog could end it. Its nodes
    are gone by then and everything a node owes the outside (its statistics line, the
    recorder's file) is done, so with that executor the process ends here with its status,
    without calling the executor's shutdown or its destructor. faulthandler's native watchdog
    ends (status 1, stacks in the log) any other teardown stuck for TEARDOWN_TIMEOUT.
    """
    faulthandler.dump_traceback_later(TEARDOWN_TIMEOUT, exit=True)
    for node in nodes:
        executor.remove_node(node)
        node.destroy_node()
    if not isinstance(executor, SingleThreadedExecutor):
        rclpy.try_shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    executor.shutdown()
    rclpy.try_shutdown()
    faulthandler.cancel_dump_traceback_later()


def make_executor() -> Executor:
    """The executor of our nodes: rclpy's EventsExecutor where it exists, else the
    SingleThreadedExecutor; ``AUV_AFHSMC_EXECUTOR=single`` forces the latter.

    The EventsExecutor dispatches in C++ instead of rebuilding a Python wait set per callback.
    Measured here: four vehicles in real time at 100 Hz missed 82-97 % of their control periods
    with the SingleThreadedExecutor and 1-41 % with the EventsExecutor (five runs each); one
    vehicle's state to command latency fell from 1.7 to 1.1-1.3 ms (p50) in lockstep.
    """
    if os.environ.get('AUV_AFHSMC_EXECUTOR', 'events') != 'single':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor()
    return SingleThreadedExecutor()


class NodeFatal(RuntimeError):
    """A fault a node cannot run on (its storage failed): :func:`run_nodes` writes its message
    as one line, runs every ``on_shutdown`` and exits with status 1."""


def run_node(factory: Callable[[], Node], args: Optional[List[str]] = None) -> int:
    """Jazzy-safe main of one node: :func:`run_nodes` with it alone."""
    return run_nodes([factory], args)


def run_nodes(factories: List[Callable[[], Node]], args: Optional[List[str]] = None,
              late: Optional[List[Callable[[], Node]]] = None,
              late_when: Optional[Callable[[List[Node]], bool]] = None) -> int:
    """Jazzy-safe main: init, spin, clean shutdown on Ctrl-C, SIGTERM or external shutdown.

    The nodes of ``factories`` share one executor (and one DDS participant); those of ``late``
    are added once ``late_when(nodes so far)`` is true (checked every spin).

    SIGINT and SIGTERM only set a flag that the spin loop checks every 0.1 s. A
    KeyboardInterrupt raised inside rclpy's C++ message conversion would surface as a
    RuntimeError and a traceback, so signals never raise here. A node stopped by a supervisor
    therefore still runs its ``on_shutdown``; the recorder finalizes its file there. A node
    that refuses its start parameters logs one line and exits with status 2; one that raises
    :class:`NodeFatal` logs one line and exits with status 1. SIGXFSZ is ignored, so a write
    past a file-size limit fails with EFBIG, which the node can tell, instead of killing it.
    """
    stop = {'requested': False}

    def request_stop(signum: int, frame: Any) -> None:
        stop['requested'] = True

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, request_stop)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    # a supervisor that finds the node stuck asks for its stacks before it kills it
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    nodes: List[Node] = []
    pending = list(late or [])
    code = 0
    executor = make_executor()
    try:
        for factory in factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
        while not stop['requested'] and rclpy.ok():
            if pending and (late_when is None or late_when(nodes)):
                for factory in pending:
                    nodes.append(factory())
                    executor.add_node(nodes[-1])
                pending = []
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:
        sys.stderr.write(f'error: {exc}\n')
        code = 2
    except NodeFatal as exc:
        sys.stderr.write(f'error: {exc}\n')
        code = 1
    finally:
        for node in nodes:
            shutdown = getattr(node, 'on_shutdown', None)
            if shutdown is not None:
                shutdown()
        _teardown(executor, nodes, code)
    return code
