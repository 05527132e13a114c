"""The command line as a whole: help, exit codes, packaging of every subpackage."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from demokit.cli import command_modules, main

ROOT = Path(__file__).resolve().parents[1]


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    for mod in command_modules():
        assert mod.__name__.rsplit(".", 1)[1].replace("_", "-") in out


def test_every_command_has_a_docstring_and_run():
    for mod in command_modules():
        assert (mod.__doc__ or "").strip(), mod.__name__
        assert callable(mod.add_arguments) and callable(mod.run)


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_unknown_command_is_a_usage_error():
    with pytest.raises(SystemExit) as e:
        main(["no-such-command"])
    assert e.value.code == 2


def test_python_dash_m_runs_the_cli():
    r = subprocess.run([sys.executable, "-m", "demokit", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.startswith("demokit ")


def test_every_package_folder_is_packaged():
    """A subpackage missing from pyproject.toml would vanish from the wheel."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = set()
    for name, folder in config["package-dir"].items():
        for init in (ROOT / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / folder)
            found.add(".".join([name, *rel.parts]))
    assert found <= listed, f"unlisted packages: {sorted(found - listed)}"
