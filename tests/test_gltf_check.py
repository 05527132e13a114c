"""`demokit check` on scripts that use glTF/OBJ scenes and font files: bad paths and
wrong file types are file:line:column errors; --setup loads the files themselves."""

from __future__ import annotations

import json

import pytest
from test_font_text import DEJAVU
from test_gltf_files import quad_builder

from demokit.cli import main

SCRIPT = """title: t
screen:
  size: 320x200
clips:
  - effect: text
    start: 0
    end: 2
    palette: [240, 250]
    params: {{text: "Grüße", font: {font}}}
  - effect: scene3d
    start: 0
    end: 2
    palette: [1, 100]
    params:
      scene: {scene}
"""


def check(tmp_path, capsys, *extra, **files):
    script = tmp_path / "d.yaml"
    script.write_text(SCRIPT.format(**files), encoding="utf-8")
    code = main(["check", str(script), *extra])
    return code, capsys.readouterr().err.strip().splitlines()


def test_wrong_types_and_missing_files_point_at_the_script(tmp_path, capsys):
    (tmp_path / "pic.png").write_bytes(b"x")
    code, err = check(tmp_path, capsys, font="pic.png", scene="gone.glb")
    assert code == 1
    assert any(line.startswith(f"{tmp_path / 'd.yaml'}:9:35: ") and "expected .ttf, .otf" in line for line in err)
    assert any(line.startswith(f"{tmp_path / 'd.yaml'}:15:14: ") and "'gone.glb' not found" in line for line in err)


def test_a_valid_script_with_a_gltf_scene_checks_and_sets_up(tmp_path, capsys, shared_data):
    if not DEJAVU.is_file():
        pytest.skip(f"{DEJAVU} not found: apt-get install fonts-dejavu-core")
    code, err = check(tmp_path, capsys, "--setup", font=DEJAVU, scene=shared_data / "gltf" / "BoxAnimated.gltf")
    assert code == 0, err


def test_setup_reports_a_broken_gltf_with_its_json_path(tmp_path, capsys):
    path = quad_builder().gltf(tmp_path / "m.gltf")
    doc = json.loads(path.read_text())
    doc["accessors"][0]["count"] = 99
    path.write_text(json.dumps(doc))
    code, err = check(tmp_path, capsys, "--setup", font=DEJAVU, scene="m.gltf")
    assert code == 1
    assert len(err) == 1 and "m.gltf: accessors[0]" in err[0], err
