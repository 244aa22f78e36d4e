"""The node processes a test starts and its tester node: none outlives the test (a node left
running publishes into the next test's domain), and the domain is put back."""
import contextlib
import os
import select
import subprocess
import time


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> None:
    """SIGTERM, and SIGKILL if the process has not ended within ``timeout`` [s]."""
    if proc.poll() is not None:
        return
    proc.terminate()
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout)


def wait_output(proc: subprocess.Popen, needle: str, timeout: float = 30.0) -> str:
    """Read ``proc``'s stdout until ``needle`` appears; returns what was read.

    Ends on the child's exit (its stdout at its end) or after ``timeout`` [s], whichever comes
    first, with an AssertionError quoting what it printed: a wait that cannot hang.
    """
    fd = proc.stdout.fileno()
    out = b''
    deadline = time.monotonic() + timeout
    while needle.encode() not in out:
        left = deadline - time.monotonic()
        if left <= 0:
            raise AssertionError(f'no {needle!r} within {timeout:.0f} s: '
                                 f'{out.decode(errors="replace")[-2000:]}')
        ready, _, _ = select.select([fd], [], [], min(left, 0.5))
        if ready:
            chunk = os.read(fd, 65536)
            if not chunk:
                code = proc.wait(10)
                raise AssertionError(f'exited with status {code} before {needle!r}: '
                                     f'{out.decode(errors="replace")[-2000:]}')
            out += chunk
    return out.decode(errors='replace')


def call(node, client, request, timeout: float = 30.0, resend: float = 3.0):
    """Send ``request`` on ``client`` and spin ``node`` until the answer; returns the response.

    The request is sent again when no answer came within ``resend`` [s]: a service found by
    ``wait_for_service`` may not yet be matched both ways, and Fast DDS then drops the request
    or the response (ros2/rmw_fastrtps#238; a server waits 100 ms for the client's response
    reader before it gives up). Sent again, a refused parameter, a pause or a reset does the
    same; a split whose answer was lost would split twice, which its test sees (three files).
    Fails after ``timeout`` [s] naming the service.
    """
    import rclpy
    deadline = time.monotonic() + timeout
    sent = 0
    while time.monotonic() < deadline:
        fut = client.call_async(request)
        sent += 1
        rclpy.spin_until_future_complete(
            node, fut, timeout_sec=min(resend, max(deadline - time.monotonic(), 0.0)))
        if fut.done():
            return fut.result()
        client.remove_pending_request(fut)
    raise AssertionError(f'{client.srv_name}: no answer within {timeout:.0f} s '
                         f'({sent} requests sent)')


def start_recorder(out, env, *params, preexec_fn=None) -> subprocess.Popen:
    """A recorder process writing ``out`` (``params``: more ``-p name:=value``), once it has
    said it is ready; its stdout (with stderr) stays a pipe for the test to read."""
    import sys
    proc = subprocess.Popen([sys.executable, '-m', 'auv_afhsmc.ros.recorder_node', '--ros-args',
                             '-p', f'output:={out}', *params], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, preexec_fn=preexec_fn)
    try:
        wait_output(proc, 'ready', 30)
    except AssertionError:
        stop(proc)
        raise
    return proc


def spin_until(node, cond, timeout: float = 30.0, what: str = 'the event') -> None:
    """Spin ``node`` until ``cond()`` holds: the event a test waits for, not a fixed time, so a
    loaded machine cannot flake it; an AssertionError after ``timeout`` wall seconds."""
    import rclpy
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, f'{what}: not within {timeout:.0f} s'
        rclpy.spin_once(node, timeout_sec=0.02)


@contextlib.contextmanager
def ros_tester(domain: int, name: str):
    """A tester node in DDS domain ``domain`` (rclpy initialized for it), torn down after."""
    import rclpy
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init()
    node = rclpy.create_node(name)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if old is not None:
            os.environ['ROS_DOMAIN_ID'] = old
