"""Plugins: entry points (built-ins the same way), the allow-list, failures that stay contained."""

import pytest

from demokit import plugins
from demokit.cli import main

GOOD = '''
from demokit import Effect, Param, hookimpl

class Fizz(Effect):
    """Fizzes."""
    name = "fizz"
    params = {"rate": Param(float, default=2.0, min=0.0, max=10.0, doc="fizz per beat")}
    def draw(self, frame):
        frame.fb.pixels[:] = 3

@hookimpl
def register_effects(register):
    register(Fizz)
'''

PLUGINS = {
    "fizzpkg": GOOD,
    "brokenpkg": "import no_such_dependency_abc\n",
    "typopkg": "from demokit import hookimpl\n\n@hookimpl\ndef register_effect(register):\n    pass\n",
    "notaneffect": "from demokit import hookimpl\n\n@hookimpl\ndef register_effects(register):\n    register(object)\n",
    "zclash": "from demokit import hookimpl\nfrom fizzpkg import Fizz\n\n@hookimpl\ndef register_effects(register):\n    register(Fizz)\n",
}


@pytest.fixture
def installed(tmp_path, monkeypatch):
    """Fake installed distributions with entry points in group demokit (a dist-info each)."""
    for name, source in PLUGINS.items():
        (tmp_path / f"{name}.py").write_text(source)
        info = tmp_path / f"{name}-1.2.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.2\n")
        (info / "entry_points.txt").write_text(f"[demokit]\n{name} = {name}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv(plugins.ENV, raising=False)
    plugins.reset()
    yield tmp_path
    monkeypatch.undo()
    plugins.reset()


def test_builtin_effects_come_through_the_entry_point():
    reg = plugins.registry()
    for name in ("solid", "plasma"):
        info = reg.effects[name]
        assert info.plugin == plugins.BUILTIN
        assert info.origin.startswith("demokit ")
        assert info.cls.__module__.startswith("demokit_effects.")
    plugins.manager().check_pending()


def test_third_party_plugin_and_contained_failures(installed):
    reg = plugins.registry()
    assert reg.effects["fizz"].origin == "fizzpkg 1.2"
    assert "solid" in reg.effects  # the broken ones did not take the others down
    failures = {f.plugin: f for f in reg.failures}
    assert set(failures) == {"brokenpkg", "typopkg", "notaneffect", "zclash"}
    assert str(failures["brokenpkg"]) == (
        "plugin 'brokenpkg' (brokenpkg 1.2) failed to load: ModuleNotFoundError: No module named 'no_such_dependency_abc'"
    )
    assert "register_effect" in failures["typopkg"].error  # check_pending caught the misspelled hook
    assert "expects an Effect subclass" in failures["notaneffect"].error
    assert "already registered by plugin 'fizzpkg' (fizzpkg 1.2)" in failures["zclash"].error


@pytest.mark.parametrize(
    "allow, present, absent",
    [("", {"solid"}, {"fizz"}), ("fizzpkg", {"solid", "fizz"}, set()), (" other , fizzpkg ", {"fizz"}, set())],
)
def test_allow_list(installed, monkeypatch, allow, present, absent):
    monkeypatch.setenv(plugins.ENV, allow)
    plugins.reset()
    reg = plugins.registry()
    assert present <= set(reg.effects) and not absent & set(reg.effects)
    assert "brokenpkg" not in {f.plugin for f in reg.failures}  # not allowed, so never imported


def test_effects_command_lists_origin_and_parameters(installed, capsys):
    assert main(["effects"]) == 0
    out, err = capsys.readouterr()
    assert "fizz  (plugin fizzpkg: fizzpkg 1.2)\n  Fizzes.\n" in out
    assert "    rate           float   default 2.0  range 0..10  keyframable  - fizz per beat" in out
    assert "solid  (plugin builtin: demokit " in out
    assert "warning: plugin 'brokenpkg' (brokenpkg 1.2) failed to load" in err
    assert "Traceback" not in out + err


def test_folder_plugin_is_reloaded_when_edited(tmp_path):
    folder = tmp_path / "plugins"
    folder.mkdir()
    (folder / "_private.py").write_text("raise SystemExit('never imported')\n")
    (folder / "fx.py").write_text(GOOD)
    assert plugins.registry(tmp_path).effects["fizz"].cls.params["rate"].default == 2.0
    (folder / "fx.py").write_text(GOOD.replace("default=2.0", "default=4.0"))
    assert plugins.registry(tmp_path).effects["fizz"].cls.params["rate"].default == 4.0
    assert plugins.folder_files(tmp_path) == [folder / "fx.py"]


def test_folder_plugin_syntax_error_is_named(tmp_path):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "bad.py").write_text("def (:\n")
    reg = plugins.registry(tmp_path)
    (failure,) = reg.failures
    assert failure.plugin == "plugins/bad.py" and failure.error.startswith("SyntaxError")
    assert "plasma" in reg.effects
