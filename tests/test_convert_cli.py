"""demokit convert: output safety (never an input, --force, atomic) and the importer registry."""

import os
from pathlib import Path

import pytest

from demokit import atomic, cli, plugins
from demokit.convert import importers, output
from demokit.convert.importers import Imported, Importer, registry
from demokit.convert.run import convert
from demokit.errors import InputError, UsageError
from demokit.formats.model import Vue
from demokit.hookspecs import hookimpl

KEYS = "camera:\n  position: [0, -10, 0]\n  target: [0, 0, 0]\n"


@pytest.fixture
def keys(tmp_path) -> Path:
    p = tmp_path / "cam.keys"
    p.write_text(KEYS)
    return p


def test_refuses_an_existing_output_unless_forced(tmp_path, keys, capsys):
    out = tmp_path / "cam.vue"
    out.write_text("keep me")
    assert cli.main(["convert", str(keys), "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err and out.read_text() == "keep me"
    assert cli.main(["convert", str(keys), "-o", str(out), "--force"]) == 0
    assert out.read_bytes().startswith(b"VERSION 201\r\n\r\nframe 0\r\ncamera 0 -10 0 0 0 0 0 50\r\n")


def test_never_overwrites_an_input_even_with_force(tmp_path, keys, capsys):
    assert cli.main(["convert", str(keys), "-o", str(keys), "--force"]) == 2
    assert "input" in capsys.readouterr().err and keys.read_text() == KEYS
    link = tmp_path / "link.vue"
    os.symlink(keys, link)
    with pytest.raises(UsageError, match="also an input"):
        convert([keys], link, force=True)


def test_a_failed_write_leaves_nothing_behind(tmp_path, monkeypatch):
    out = tmp_path / "x.vue"

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic.os, "replace", boom)
    with pytest.raises(InputError, match="cannot write: disk full"):
        output.write_atomic(out, "text")
    assert list(tmp_path.iterdir()) == []


def test_unknown_input_and_output_kinds_are_usage_errors(tmp_path, keys, capsys):
    other = tmp_path / "scene.lwo"
    other.write_text("v 0 0 0")
    assert cli.main(["convert", str(other), "-o", str(tmp_path / "o.vue")]) == 2
    assert "no importer for .lwo" in capsys.readouterr().err
    assert cli.main(["convert", str(keys), "-o", str(tmp_path / "o.png")]) == 2
    assert cli.main(["convert", str(keys), "-o", str(tmp_path / "o.asc")]) == 2  # a key file has no meshes
    assert not list(tmp_path.glob("o.*"))


class FakeImporter(Importer):
    name = "fake"
    description = "a plugin's importer"
    suffixes = (".fake",)

    def read(self, paths, options):
        vue = importers.load_keyfile(paths[0], options.fps)
        return Imported(vue=Vue(vue.frames * 2, version=201), notes=["fake: doubled"])


class FakePlugin:
    @hookimpl
    def register_importers(self, register):
        register(FakeImporter)


def test_a_plugin_importer_is_found_by_suffix(tmp_path, capsys):
    pm = plugins.manager()
    plugin = FakePlugin()
    pm.register(plugin, name="fake-importer")
    try:
        assert list(registry())[:3] == ["asc", "3ds", "keys"] and "fake" in registry()
        src = tmp_path / "cam.fake"
        src.write_text(KEYS)
        assert cli.main(["convert", str(src), "-o", str(tmp_path / "cam.vue")]) == 0
        assert "fake: doubled" in capsys.readouterr().err
        assert (tmp_path / "cam.vue").read_bytes().count(b"frame 0") == 2
        assert cli.main(["convert", "--list"]) == 0
        assert "fake" in capsys.readouterr().out
    finally:
        pm.unregister(plugin)
    assert "fake" not in registry()
