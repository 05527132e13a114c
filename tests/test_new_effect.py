"""`demokit new-effect` writes a plugin package that installs, lists and passes its own test."""

import os
import subprocess
import sys
import tomllib

import pytest

from demokit.cli import main


def test_writes_a_package(tmp_path, capsys):
    target = tmp_path / "pkg"
    assert main(["new-effect", "star-field", str(target)]) == 0
    files = sorted(p.relative_to(target).as_posix() for p in target.rglob("*") if p.is_file())
    assert files == ["README.md", "demokit_star_field.py", "pyproject.toml", "tests/test_star_field.py"]
    meta = tomllib.loads((target / "pyproject.toml").read_text())
    assert meta["project"]["name"] == "demokit-star-field"
    assert meta["project"]["entry-points"]["demokit"] == {"star_field": "demokit_star_field"}
    source = (target / "demokit_star_field.py").read_text()
    assert "class StarField(Effect):" in source and 'name = "star_field"' in source
    compile(source, "demokit_star_field.py", "exec")
    assert "wrote " in capsys.readouterr().out


def test_refuses_to_overwrite(tmp_path, capsys):
    (tmp_path / "keep.txt").write_text("mine")
    assert main(["new-effect", "stars", str(tmp_path)]) == 1
    assert "already exists and is not empty; not overwriting it" in capsys.readouterr().err
    assert (tmp_path / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("name", ["9lives", "has space", "über", ""])
def test_bad_names_are_usage_errors(tmp_path, name, capsys):
    assert main(["new-effect", name, str(tmp_path / "x")]) == 2
    assert "expected letters, digits and underscores" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def run(*args, cwd=None):
    env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1")
    return subprocess.run(args, capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


@pytest.mark.slow
def test_pip_install_lists_it_and_its_test_passes(tmp_path):
    name = "nefx_selftest"
    target = tmp_path / "demokit-nefx-selftest"
    assert main(["new-effect", name, str(target)]) == 0
    pip = run(sys.executable, "-m", "pip", "install", "-q", "--no-deps", "-e", str(target))
    assert pip.returncode == 0, pip.stderr
    try:
        listing = run(sys.executable, "-m", "demokit", "effects")
        assert listing.returncode == 0, listing.stderr
        assert f"{name}  (plugin {name}: demokit-nefx-selftest 0.1.0)" in listing.stdout
        assert "    bands          int     default 8  range 1..64" in listing.stdout
        tests = run(sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests", cwd=target)
        assert tests.returncode == 0, tests.stdout + tests.stderr
        assert "3 passed" in tests.stdout
    finally:
        run(sys.executable, "-m", "pip", "uninstall", "-y", "-q", "demokit-nefx-selftest")
    assert name not in run(sys.executable, "-m", "demokit", "effects").stdout
