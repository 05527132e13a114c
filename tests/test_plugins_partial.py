"""A package whose one module is broken keeps its other effects and is named in the failure."""

import sys

import demokit_effects

from demokit import plugins
from demokit.cli import main

HALF_BROKEN = """
from demokit import Effect, hookimpl

class Good(Effect):
    name = "good_one"
    def draw(self, frame):
        pass

@hookimpl
def register_effects(register):
    register(Good)
    raise ImportError("module two is broken")
"""


def test_effects_registered_before_an_error_are_kept(tmp_path):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "half.py").write_text(HALF_BROKEN)
    reg = plugins.registry(tmp_path)
    assert "good_one" in reg.effects and "plasma" in reg.effects
    (failure,) = reg.failures
    assert failure.plugin == "plugins/half.py" and "module two is broken" in failure.error


def test_a_broken_builtin_module_is_named_and_the_rest_still_load(monkeypatch, tmp_path):
    broken = tmp_path / "zz_broken_effect.py"
    broken.write_text("import no_such_module_for_demokit\n")
    monkeypatch.setattr(demokit_effects, "__path__", [*demokit_effects.__path__, str(tmp_path)])
    monkeypatch.delitem(sys.modules, "demokit_effects.zz_broken_effect", raising=False)
    reg = plugins.registry()
    assert "plasma" in reg.effects and "solid" in reg.effects
    (failure,) = [f for f in reg.failures if f.plugin == "builtin"]
    assert "zz_broken_effect" in failure.error and "no_such_module_for_demokit" in failure.error


def test_a_plugin_whose_commands_fail_is_named_and_the_cli_still_works(monkeypatch, capsys):
    class BadCommands:
        @plugins.hookspecs.hookimpl
        def register_commands(self, subparsers):
            raise RuntimeError("bad parser")

    pm = plugins.manager()
    bad = BadCommands()
    pm.register(bad, name="badcommands")
    try:
        assert main([]) == 2
    finally:
        pm.unregister(bad)
    err = capsys.readouterr().err
    assert "badcommands" in err and "bad parser" in err
