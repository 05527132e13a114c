"""Asset folders (--assets, assets:) and bundled demo names for SCRIPT arguments."""

import numpy as np
import pytest

from demokit import assets, scriptargs
from demokit.cli import main
from demokit.effect import Context
from demokit.errors import InputError, InputErrors
from demokit.script import load_demo

SCRIPT = """
music: song.wav
clips:
  - {effect: image, start: 0, end: 1, params: {image: sky.png}}
"""


def make_png(path):
    from demokit.pngio import write_indexed

    write_indexed(path, np.zeros((4, 4), dtype=np.uint8), np.zeros((256, 3), dtype=np.uint8))


def test_resolve_prefers_earlier_folders_and_falls_back_to_the_last(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    (b / "x.txt").write_text("b")
    assert assets.resolve("x.txt", [a, b]) == b / "x.txt"
    (a / "x.txt").write_text("a")
    assert assets.resolve("x.txt", [a, b]) == a / "x.txt"
    assert assets.resolve("missing.txt", [a, b]) == b / "missing.txt"
    assert assets.resolve(tmp_path / "abs", [a, b]) == tmp_path / "abs"


def test_assets_folder_is_searched_before_the_script_folder(tmp_path):
    script = tmp_path / "demo.yaml"
    script.write_text(SCRIPT)
    (tmp_path / "song.wav").write_bytes(b"RIFF")
    data = tmp_path / "data"
    data.mkdir()
    make_png(data / "sky.png")
    with pytest.raises(InputErrors, match="sky.png"):
        load_demo(script)
    demo = load_demo(script, assets=[data])
    assert demo.music == tmp_path / "song.wav"
    assert demo.clips[0].params["image"] == data / "sky.png"
    assert demo.assets == [data.resolve()]


def test_assets_key_in_the_script_is_relative_to_the_script(tmp_path):
    (tmp_path / "song.wav").write_bytes(b"RIFF")
    (tmp_path / "data").mkdir()
    make_png(tmp_path / "data" / "sky.png")
    script = tmp_path / "demo.yaml"
    script.write_text("assets: data\n" + SCRIPT)
    assert load_demo(script).clips[0].params["image"] == tmp_path / "data" / "sky.png"
    script.write_text("assets: [nowhere]\n" + SCRIPT)
    with pytest.raises(InputErrors) as e:
        load_demo(script)
    assert str(e.value.errors[0]).startswith(f"{script}:1:10: assets: folder 'nowhere' not found")


def test_missing_assets_folder_on_the_command_line(tmp_path, capsys):
    script = tmp_path / "demo.yaml"
    script.write_text("clips: []\n")
    assert main(["check", str(script), "--assets", str(tmp_path / "nope")]) == 1
    assert "assets folder not found" in capsys.readouterr().err


def test_context_asset_uses_the_same_search(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "t.bmp").write_bytes(b"")
    ctx = Context(8, 8, base_dir=tmp_path, asset_folders=[data])
    assert ctx.asset("t.bmp") == data / "t.bmp"
    assert ctx.asset("other.bmp") == tmp_path / "other.bmp"


def test_bundled_demos_by_name():
    demos = scriptargs.bundled()
    assert {"default", "classic1998"} <= set(demos)
    assert scriptargs.script_path(None) == demos["default"]
    assert scriptargs.script_path("classic1998") == demos["classic1998"]
    with pytest.raises(InputError, match="bundled demos: .*classic1998"):
        scriptargs.script_path("no_such_demo")


def test_check_runs_the_bundled_classic_demo_with_the_article_files(shared_data, capsys):
    folder = shared_data / "pcu_199809"
    assert main(["check", "classic1998", "--assets", str(folder)]) == 0
    assert "ok:" in capsys.readouterr().out
