"""What `demokit render -o` promises: one picture for .png, no overwrite without --force,
nothing half-written after a signal or a failed write, one clear line for a bad output."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from sound import write_tone
from test_export import SCRIPT as EXPORT_SCRIPT

from demokit import export, pngio
from demokit.cli import main
from demokit.errors import InputError
from demokit.framebuffer import Framebuffer
from demokit.runner import Runner
from demokit.script import load_demo

#: The renderer tests' script with its music, its clips ending at END seconds.
SCRIPT = EXPORT_SCRIPT.replace("MUSIC", "music: song.wav").replace("end: 2", "end: END")

#: Fills the screen, then fails from 0.5 s on: a render that breaks part-way.
FAILING_PLUGIN = '''
from demokit import Effect, hookimpl

class Breaks(Effect):
    """Fails from half a second in, but not at the times its kernels are prepared at
    (the clip's start, middle and end), so the render gets part-way first."""
    name = "breaks"
    def draw(self, frame):
        if 0.5 <= frame.t < 0.9:
            raise RuntimeError("broke at half a second")
        frame.fb.pixels[:] = 7

@hookimpl
def register_effects(register):
    register(Breaks)
'''


def make_script(folder: Path, end: float = 2.0) -> Path:
    write_tone(folder / "song.wav", seconds=3.0)
    path = folder / "demo.yaml"
    path.write_text(SCRIPT.replace("END", str(end)))
    return path


@pytest.fixture
def script(tmp_path):
    return make_script(tmp_path)


def frame_at(script: Path, t: float) -> Framebuffer:
    fb = Framebuffer(32, 20)
    Runner(load_demo(script)).render(t, fb)
    return fb


def test_a_png_output_is_one_picture_of_the_frame_at_the_time(script, tmp_path, capsys):
    out = tmp_path / "one.png"
    assert main(["render", str(script), "-o", str(out), "--at", "1.5"]) == 0
    pixels, palette = pngio.read_indexed(out)
    fb = frame_at(script, 1.5)
    assert np.array_equal(pixels, fb.pixels) and np.array_equal(palette, fb.palette)
    assert "wrote 1 frame to" in capsys.readouterr().out
    single = tmp_path / "range.png"
    assert main(["render", str(script), "-o", str(single), "--start", "1.5", "--end", "1.51"]) == 0
    assert single.read_bytes() == out.read_bytes()


def test_a_png_output_refuses_a_range_of_several_frames(script, tmp_path, capsys):
    out = tmp_path / "one.png"
    assert main(["render", str(script), "-o", str(out), "--start", "78", "--end", "78.02"]) == 2
    err = capsys.readouterr().err
    assert "one picture" in err and "2 frames" in err and "--at" in err and len(err.strip().splitlines()) == 1
    assert main(["render", str(script), "-o", str(out)]) == 2  # the whole demo is not one picture
    assert main(["render", str(script), "-o", str(out), "--at", "1", "--start", "1"]) == 2
    assert not out.exists()


@pytest.mark.parametrize("name", ["old.mp4", "old.png", "frames"])
def test_an_existing_output_is_replaced_only_with_force(script, tmp_path, capsys, name):
    out = tmp_path / name
    at = ["--at", "0.5"] if name.endswith(".png") else ["--end", "0.2", "--fps", "10"]
    assert main(["render", str(script), "-o", str(out), *at]) == 0
    before = {p: p.read_bytes() for p in ([out] if out.is_file() else sorted(out.iterdir()))}
    assert main(["render", str(script), "-o", str(out), *at]) == 2
    assert "add --force to replace" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in before} == before
    assert main(["render", str(script), "-o", str(out), *at, "--force"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["demo.yaml", "song.wav", name])


def test_an_empty_folder_is_filled_without_force(script, tmp_path):
    (tmp_path / "frames").mkdir()
    assert export.render(load_demo(script), tmp_path / "frames", fps=10, end=0.3, progress=None) == 3
    assert [p.name for p in sorted((tmp_path / "frames").iterdir())] == [f"frame_{k:06d}.png" for k in range(3)]


def test_force_never_makes_an_input_an_output(script, tmp_path):
    assert main(["render", str(script), "-o", str(tmp_path / "song.wav"), "--force"]) == 2
    assert main(["render", str(script), "-o", str(script), "--force"]) == 2
    assert script.read_text().startswith("screen")


def test_a_render_that_fails_part_way_keeps_the_earlier_frames(script, tmp_path):
    out = tmp_path / "frames"
    export.render(load_demo(script), out, fps=10, progress=None)
    old = {p.name: p.read_bytes() for p in out.iterdir()}
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "plugins").mkdir()
    (broken / "plugins" / "breaks.py").write_text(FAILING_PLUGIN)
    write_tone(broken / "song.wav")
    (broken / "demo.yaml").write_text(
        SCRIPT.replace("plasma", "breaks").replace(", params: {speed: 2}", "").replace("END", "2")
    )
    with pytest.raises(InputError, match="effect draw failed at t=0.500s.*half a second"):
        export.render(load_demo(broken / "demo.yaml"), out, fps=10, force=True, progress=None)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken", "demo.yaml", "frames", "song.wav"]


def _start_render(script: Path, out: Path, *extra: str) -> subprocess.Popen:
    """A render started as a terminal's foreground job: with SIGINT (Ctrl+C) at its default.

    Were pytest itself started in the background by a script (``pytest &`` in a
    non-interactive shell), it and every child would inherit SIGINT ignored, as POSIX has
    it for background jobs, and the render would rightly ignore the SIGINT sent below.
    """
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    cmd = [sys.executable, "-m", "demokit", "render", str(script), "-o", str(out), "--size", "640x400", *extra]
    return subprocess.Popen(
        cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=_default_interrupt
    )


def _default_interrupt() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_temporary(folder: Path, proc: subprocess.Popen, timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while not any(p.name.startswith(".") for p in folder.iterdir()):
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"render never started writing: {proc.stderr.read().decode()}")  # type: ignore[union-attr]
        time.sleep(0.05)
    time.sleep(0.3)  # a few frames into the video


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_signal_during_a_video_render_leaves_nothing_and_keeps_the_old_video(tmp_path, signum):
    script = make_script(tmp_path, end=600.0)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = out_dir / "demo.mp4"
    out.write_bytes(b"the earlier video")
    proc = _start_render(script, out, "--force")
    _wait_for_temporary(out_dir, proc)
    proc.send_signal(signum)
    assert proc.wait(timeout=30) == 128 + signum
    assert [p.name for p in out_dir.iterdir()] == ["demo.mp4"] and out.read_bytes() == b"the earlier video"
    assert b"Traceback" not in proc.stderr.read()  # type: ignore[union-attr]


def test_a_missing_folder_is_one_clear_error(script, tmp_path, capsys):
    for name in ["nodir/x.mp4", "nodir/x.png", "nodir/frames"]:
        at = ["--at", "0.5"] if name.endswith(".png") else ["--end", "0.2"]
        assert main(["render", str(script), "-o", str(tmp_path / name), *at]) == 1
        err = capsys.readouterr().err.strip()
        assert err == f"{tmp_path / name}: cannot write here: folder {tmp_path / 'nodir'} does not exist"
    assert not (tmp_path / "nodir").exists()


@pytest.fixture
def mount_tmpfs(tmp_path):
    """Mount a tmpfs with the given options (root only; skips where mounting is not allowed)."""
    mounted: list[Path] = []

    def mount(name: str, options: str) -> Path:
        folder = tmp_path / name
        folder.mkdir()
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)], capture_output=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {proc.stderr.decode().strip()}")
        mounted.append(folder)
        return folder

    yield mount
    for folder in mounted:
        subprocess.run(["umount", str(folder)], check=True)


@pytest.mark.parametrize("name", ["x.mp4", "x.png", "frames"])
def test_a_read_only_folder_is_one_clear_error(script, mount_tmpfs, capsys, name):
    folder = mount_tmpfs("ro", "ro")
    at = ["--at", "0.5"] if name.endswith(".png") else ["--end", "0.2"]
    assert main(["render", str(script), "-o", str(folder / name), *at]) == 1
    assert capsys.readouterr().err.strip() == f"{folder / name}: cannot write: the file system is read-only"


def test_a_full_disk_during_png_frames_is_one_clear_error_and_keeps_the_old_set(mount_tmpfs, tmp_path, capsys):
    script = make_script(tmp_path, end=30.0)
    disk = mount_tmpfs("full", "size=256k")
    out = disk / "frames"
    export.render(load_demo(script), out, fps=10, end=0.3, progress=None)
    old = {p.name: p.read_bytes() for p in out.iterdir()}
    big = ["--size", "320x200", "--fps", "30"]  # ~30 KB a frame: the disk fills within a second
    assert main(["render", str(script), "-o", str(out), *big, "--force"]) == 1
    assert capsys.readouterr().err.strip() == f"{out}: cannot write: no space left on the device"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == old
    assert [p.name for p in disk.iterdir()] == ["frames"]


def test_write_errors_name_the_output_not_a_temporary():
    err = export.atomic.write_error(OSError(28, "No space left on device", "/x/.f.tmp123"), Path("/x/f"))
    assert isinstance(err, InputError) and str(err) == "/x/f: cannot write: no space left on the device"
