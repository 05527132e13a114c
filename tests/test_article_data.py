"""Scripts that name the 1998 article's data say which --assets folder a missing file needs."""

import shutil
import subprocess
import sys

import pytest

HINT = "give their folder with --assets DIR (the DATA folder of PC Underground's 199809.zip)"


def demokit(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "demokit", *args], capture_output=True, text=True, timeout=120, cwd=cwd
    )


@pytest.mark.parametrize("command", [["check"], ["render", "-o", "out.mp4"], ["play", "--window"]])
def test_the_bundled_classic1998_without_assets_names_the_folder_it_needs(tmp_path, command):
    done = demokit(command[0], "classic1998", *command[1:], cwd=tmp_path)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert lines and all(HINT in line and "classic1998.yaml:" in line for line in lines), done.stderr
    assert any("'LUDWIG.VUE' not found" in line for line in lines)
    assert not (tmp_path / "out.mp4").exists()


def test_a_missing_texture_found_only_at_setup_is_named_at_its_clip(tmp_path, shared_data):
    folder = tmp_path / "DATA"
    shutil.copytree(shared_data / "pcu_199809", folder)
    (folder / "TEXTURE.BMP").unlink()
    done = demokit("check", "classic1998", "--assets", str(folder), "--setup")
    assert done.returncode == 1
    (line,) = done.stderr.splitlines()
    assert "classic1998.yaml:" in line and "clip 'ludwig' (scene3d): " in line and "TEXTURE.BMP: no such file" in line
    assert HINT in line


def test_a_users_script_naming_the_articles_file_gets_the_hint_and_others_do_not(tmp_path):
    (tmp_path / "demo.yaml").write_text(
        "screen: {size: 32x20}\nclips:\n"
        "  - {effect: scene3d, start: 0, end: 1, params: {scene: LUDWIG.ASC}}\n"
        "  - {effect: image, start: 0, end: 1, params: {image: mine.png}}\n"
    )
    done = demokit("check", "demo.yaml", cwd=tmp_path)
    assert done.returncode == 1
    ludwig, mine = sorted(done.stderr.splitlines(), key=lambda line: "mine.png" in line)
    assert "'LUDWIG.ASC' not found" in ludwig and HINT in ludwig
    assert "'mine.png' not found" in mine and "--assets" not in mine
