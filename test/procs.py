"""Stopping the node processes a test started, so none outlives it (a node left running
publishes into the next test's domain)."""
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
