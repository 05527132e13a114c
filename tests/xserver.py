"""An X server for real-window tests: Xvfb on a display number it picks, openbox on it, both stopped by PID."""

import os
import subprocess
import time

import pytest

#: The Xvfb screen: 4:3, so a 320x200 demo scales by whole numbers with black bars.
SCREEN = (1024, 768)


def wait_for(predicate, what: str, timeout: float = 30.0):
    """The predicate's first true result, polled every 50 ms; an AssertionError naming ``what`` after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        result = predicate()
        if result:
            return result
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def stop(proc: subprocess.Popen) -> None:
    """End a process this test started: terminate, then kill if it is still there after 5 s."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def start(request: pytest.FixtureRequest) -> str:
    """DISPLAY of a fresh Xvfb with openbox running on it, both stopped when the test ends."""
    read, write = os.pipe()
    xvfb = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", f"{SCREEN[0]}x{SCREEN[1]}x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    request.addfinalizer(lambda: stop(xvfb))
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    assert number.isdigit(), "Xvfb did not report its display number"
    display = f":{number}"
    env = dict(os.environ, DISPLAY=display)
    wm = subprocess.Popen(["openbox"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    request.addfinalizer(lambda: stop(wm))

    def ready() -> bool:
        return subprocess.run(["xdotool", "get_num_desktops"], env=env, capture_output=True).returncode == 0

    wait_for(ready, "openbox to manage the screen")
    return display
