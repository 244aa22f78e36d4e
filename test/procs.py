"""The node processes a test starts and its tester node: none outlives the test (a node left
running publishes into the next test's domain), and the domain is put back."""
import contextlib
import os
import subprocess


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
