"""The packed executable: built with PyInstaller, it renders the same frames as `demokit render`,
run from a temp folder in an environment without Python, demokit or the venv on the path."""

import os
import subprocess
from pathlib import Path

import pytest

from demokit.cli import main

#: Four frames around the cut into the 3D hall: 2D effects, a transition and the numba 3D engine.
RANGE = ["--start", "66", "--end", "74", "--fps", "0.5"]


def clean_env(home: Path) -> dict[str, str]:
    """What a machine without Python has: system PATH only, a fresh home (so numba's cache starts cold)."""
    keep = {k: os.environ[k] for k in ("LANG", "TZ") if k in os.environ}
    return {**keep, "PATH": "/usr/bin:/bin", "HOME": str(home), "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}


@pytest.mark.slow
def test_the_executable_renders_what_demokit_render_does(tmp_path, capsys):
    exe_dir = tmp_path / "sunrise"
    assert main(["pack", "--exe", "-o", str(exe_dir)]) == 0
    assert f"wrote {exe_dir / 'sunrise'}" in capsys.readouterr().out
    exe = exe_dir / "sunrise"
    assert os.access(exe, os.X_OK)
    assert not list(exe_dir.rglob("demokit-pack-*"))  # nothing unpacked inside the bundle

    run_dir = tmp_path / "elsewhere"
    run_dir.mkdir()
    home = tmp_path / "home"
    for attempt in ("cold", "warm"):
        proc = subprocess.run(
            [str(exe), "--render", f"frames-{attempt}", *RANGE],
            cwd=run_dir,
            env=clean_env(home),
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert proc.returncode == 0, proc.stderr
        assert "wrote 4 frames" in proc.stdout
    assert list((home / ".cache").rglob("*.nbi")), "numba's kernel cache belongs in the user's cache folder"
    assert not list(exe_dir.rglob("*.nbi")), "and never inside the bundle"

    packed = tmp_path / "sunrise.zip"
    assert main(["pack", "-o", str(packed)]) == 0
    assert main(["render", str(packed), "-o", str(tmp_path / "reference"), *RANGE]) == 0
    reference = sorted((tmp_path / "reference").glob("*.png"))
    assert len(reference) == 4
    for attempt in ("cold", "warm"):
        for ref in reference:
            assert (run_dir / f"frames-{attempt}" / ref.name).read_bytes() == ref.read_bytes(), (attempt, ref.name)


def test_the_frozen_entry_plays_fullscreen_to_the_end_by_default_and_passes_render_options():
    from demokit.pack.app import command, parser

    zip_path = Path("/bundle/demo.zip")
    assert command(parser("x").parse_args([]), zip_path) == ["play", str(zip_path), "--exit-at-end"]
    assert command(parser("x").parse_args(["--window", "--start", "8:0"]), zip_path) == [
        "play", str(zip_path), "--exit-at-end", "--window", "--start", "8:0"
    ]  # fmt: skip
    assert command(parser("x").parse_args(["--render", "out.mp4", "--end", "4b", "--fps", "30"]), zip_path) == [
        "render", str(zip_path), "-o", "out.mp4", "--fps", "30", "--end", "4b"
    ]  # fmt: skip


def test_the_frozen_entry_renders_the_archive_in_its_bundle(tmp_path, monkeypatch, capsys):
    """The entry the executable runs, unfrozen: it finds demo.zip in its bundle folder."""
    from demokit.pack import app

    bundle = tmp_path / "bundle"
    bundle.mkdir()
    assert main(["pack", "-o", str(bundle / app.ARCHIVE)]) == 0
    monkeypatch.setattr(app, "bundle_dir", lambda: bundle)
    assert app.main(["--render", str(tmp_path / "frames"), "--end", "0.1", "--fps", "20"]) == 0
    assert "wrote 2 frames" in capsys.readouterr().out
    assert main(["render", "-o", str(tmp_path / "reference"), "--end", "0.1", "--fps", "20"]) == 0
    for ref in sorted((tmp_path / "reference").glob("*.png")):
        assert (tmp_path / "frames" / ref.name).read_bytes() == ref.read_bytes()


def test_a_plugin_files_imports_go_into_the_executable(tmp_path):
    """plugins/ files are loaded from the archive at run time, so PyInstaller must be told what they import."""
    from test_pack_collect import make_demo

    from demokit.pack import collect
    from demokit.pack.exe import pyinstaller_args

    script, extra = make_demo(tmp_path)  # its plugin imports numpy
    args = pyinstaller_args("sunrise", tmp_path / "demo.zip", tmp_path, collect(script, [extra]), video=False)
    hidden = [args[i + 1] for i, a in enumerate(args) if a == "--hidden-import"]
    assert "numpy" in hidden
    assert args[args.index("--name") + 1] == "sunrise"
    assert (
        "imageio_ffmpeg" == args[args.index("imageio_ffmpeg")]
        and args[args.index("imageio_ffmpeg") - 1] == "--exclude-module"
    )
    assert (tmp_path / "src" / "demokit_effects" / "__init__.py").is_file()  # found under its import name
