"""``demokit bench``: output shape with a tiny option set (timings are not asserted)."""

import json

import numpy as np
import pytest

from demokit import cli
from demokit.bench import raster as bench
from demokit.raster import SHADINGS

KEYS = {"scene", "size", "shading", "triangles", "pixels", "ms_median", "ns_per_pixel"}


def test_json_lists_one_object_per_size_and_shading(capsys):
    code = cli.main(
        ["bench", "--json", "--size", "64x40", "48x32", "--shading", "flat", "phong", "--runs", "1", "--threads", "3"]
    )
    assert code == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["size"], r["shading"]) for r in rows] == [
        ("64x40", "flat"),
        ("64x40", "phong"),
        ("48x32", "flat"),
        ("48x32", "phong"),
    ]
    for r in rows:
        assert KEYS <= set(r)
        assert r["scene"] == bench.SCENE and r["triangles"] == 5000
        assert r["pixels"] > 0 and r["ms_median"] > 0 and r["ns_per_pixel"] > 0
        assert r["threads"] == 3


def test_table_has_a_row_per_case_and_the_startup_line(capsys, monkeypatch):
    monkeypatch.setattr(bench, "startup", lambda shadings: (0.5, 0.4))
    assert cli.main(["bench", "--size", "32x24", "--shading", "texture_gouraud", "--runs", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:3] == ["scene", "size", "shading"]
    assert sum("texture_gouraud" in line for line in lines[:-1]) == 1
    assert "fresh process, first frame (texture_gouraud)" in lines[-1]


def test_scene_has_overdraw_about_two_at_every_size():
    for width, height in bench.SIZES:
        r = bench.measure(bench.scene(width, height), "flat", runs=1)
        assert 1.7 < r["pixels"] / (width * height) < 2.3
        assert r["triangles"] == 5000


def test_scene_supplies_every_shading():
    sc = bench.scene(80, 50)
    assert all(bench.measure(sc, s, runs=1)["pixels"] > 0 for s in SHADINGS)


@pytest.mark.parametrize("argv", [["--size", "64"], ["--size", "0x10"], ["--runs", "0"]])
def test_bad_options_are_usage_errors(argv, capsys):
    assert cli.main(["bench", *argv]) == 2
    err = capsys.readouterr().err
    assert "bench" in err and "\n" == err[-1] and err.count("\n") == 1


def test_unknown_shading_is_rejected_with_the_choices(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["bench", "--shading", "wireframe"])
    assert e.value.code == 2
    assert "texture_gouraud" in capsys.readouterr().err


def test_startup_measures_a_fresh_process():
    wall, inner = bench.startup(["flat"])
    assert wall >= inner > 0
    assert np.isfinite(wall)


def test_suites_report_their_numbers_as_json(capsys):
    assert cli.main(["bench", "--suite", "timeline", "--suite", "present", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["suite"] for r in rows] == ["timeline", "present"]
    timeline, present = rows
    assert timeline["clips"] == 200 and timeline["keys"] == 5000 and timeline["ms_per_frame"] > 0
    assert present["direct_ms"] > 0 and present["sdl_ms"] > 0 and present["headless"] == 1.0
