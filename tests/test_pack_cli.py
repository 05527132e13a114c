"""`demokit pack` on the command line, and play/render/check reading a packed demo."""

import zipfile
from pathlib import Path

import pytest
from test_pack_collect import SCRIPT, break_demo, make_demo, make_png

from demokit.cli import main


@pytest.fixture
def demo(tmp_path: Path) -> tuple[Path, Path]:
    return make_demo(tmp_path)


def test_pack_then_check_and_render_the_archive_like_the_script(demo, tmp_path, capsys):
    script, extra = demo
    out = tmp_path / "sunrise.zip"
    assert main(["pack", str(script), "--assets", str(extra), "-o", str(out)]) == 0
    assert capsys.readouterr().out == f"wrote {out}: 5 files, {sum_sizes(script, extra)} bytes unpacked, 2 effects\n"
    assert main(["check", str(out)]) == 0
    assert "ok: 3 clips" in capsys.readouterr().out
    assert main(["render", str(out), "-o", str(tmp_path / "packed"), "--fps", "4"]) == 0
    assert main(["render", str(script), "--assets", str(extra), "-o", str(tmp_path / "plain"), "--fps", "4"]) == 0
    plain = sorted((tmp_path / "plain").glob("*.png"))
    assert len(plain) == 8
    for frame in plain:
        assert (tmp_path / "packed" / frame.name).read_bytes() == frame.read_bytes()


def sum_sizes(script: Path, extra: Path) -> int:
    root = script.parent
    files = [script, root / "song.wav", root / "data" / "sky.png", extra / "far.png", root / "plugins" / "bands.py"]
    return sum(f.stat().st_size for f in files)


def test_problems_are_one_line_each_exit_1_and_nothing_written(demo, tmp_path, capsys):
    script, extra = demo
    break_demo(script, tmp_path)
    out = tmp_path / "sunrise.zip"
    assert main(["pack", str(script), "--assets", str(extra), "-o", str(out)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 4, err
    assert "missing.png" in err[0] and "absolute path" in err[1] and "no_such_module_xyz" in err[2]
    assert err[3] == "demokit pack: 3 problem(s); nothing written"
    assert not out.exists() and not list(tmp_path.glob(".sunrise.zip.*"))


@pytest.mark.parametrize(
    ("output", "message"),
    [("demo.mp4", "expected a name ending in .zip"), ("old.zip", "already exists; add --force")],
)
def test_bad_outputs_are_usage_errors(demo, capsys, output, message):
    script, extra = demo
    (script.parent / "old.zip").write_bytes(b"an earlier archive")
    assert main(["pack", str(script), "--assets", str(extra), "-o", str(script.parent / output)]) == 2
    assert message in capsys.readouterr().err


def test_an_input_is_never_overwritten_even_with_force(demo, capsys, tmp_path):
    script, extra = demo
    zipped = extra / "far.zip"
    (extra / "far.png").rename(zipped)
    script.write_text(SCRIPT.replace("far.png", "far.zip").replace(", fit: contain", ""))
    make_png(zipped, 2)
    code = main(["pack", str(script), "--assets", str(extra), "-o", str(zipped), "--force"])
    err = capsys.readouterr().err
    assert code == 2 and "is one of the demo's files" in err
    assert zipped.read_bytes()[:4] == b"\x89PNG"


def test_force_replaces_an_earlier_archive(demo, tmp_path):
    script, extra = demo
    out = tmp_path / "sunrise.zip"
    out.write_bytes(b"old")
    assert main(["pack", str(script), "--assets", str(extra), "-o", str(out), "--force"]) == 0
    assert zipfile.is_zipfile(out)


def test_an_archive_needing_an_uninstalled_plugin_package_names_it(demo, tmp_path, capsys):
    from demokit.pack import Collection, write_archive

    script, _ = demo
    script.write_text("clips:\n  - {effect: stripes, start: 0, end: 1}\n")
    c = Collection("demo.yaml", {"demo.yaml": script})
    c.effects = {"stripes": {"plugin": "stripes", "package": "demokit-stripes", "version": "0.3"}}
    write_archive(c, tmp_path / "needs.zip")
    assert main(["check", str(tmp_path / "needs.zip")]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "'stripes' from package 'demokit-stripes' (pip install 'demokit-stripes==0.3')" in err[0]


def test_a_hostile_archive_is_one_line_exit_1(tmp_path, capsys):
    evil = tmp_path / "evil.zip"
    with zipfile.ZipFile(evil, "w") as zf:
        zf.writestr("../../escape.txt", "x")
    assert main(["play", str(evil)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"{evil}: refused to open packed demo")


def test_the_readme_ship_it_section_shows_both_commands_and_real_options():
    import re

    from demokit.pack.app import parser

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme.split("## Ship it", 1)[1].split("\n## ", 1)[0]
    assert "demokit pack demo.yaml -o sunrise.zip" in section
    assert "demokit pack demo.yaml --exe -o sunrise/" in section
    assert "docs/ship.md" in section
    options = {a for action in parser("x")._actions for a in action.option_strings}
    ship = (Path(__file__).resolve().parents[1] / "docs" / "ship.md").read_text()
    for option in set(re.findall(r"sunrise/sunrise (--[a-z]+)", section + ship)):
        assert option in options


def test_exe_never_replaces_a_folder_it_did_not_write(tmp_path, capsys):
    precious = tmp_path / "sunrise"
    precious.mkdir()
    (precious / "thesis.tex").write_text("years of work")
    assert main(["pack", "--exe", "-o", str(precious), "--force"]) == 2
    assert "never replaced" in capsys.readouterr().err
    assert (precious / "thesis.tex").read_text() == "years of work"
    (precious / "thesis.tex").unlink()
    (precious / "_internal").mkdir()
    (precious / "sunrise").write_text("an earlier build")
    assert main(["pack", "--exe", "-o", str(precious)]) == 2
    assert "add --force" in capsys.readouterr().err


def test_an_archive_that_cannot_be_written_is_one_line(demo, capsys, tmp_path):
    script, extra = demo
    out = tmp_path / "nodir" / "sunrise.zip"
    code = main(["pack", str(script), "--assets", str(extra), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and err == f"{out}: cannot write here: folder {out.parent} does not exist\n"
    assert not out.parent.exists()
