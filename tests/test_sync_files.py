""".rocket and .track files: reading with positions, script sources, check errors, convert both ways."""

import struct
import subprocess
import sys

import numpy as np
import pytest

from demokit.errors import InputError, InputErrors
from demokit.script import load_demo
from demokit.sync import files

SCRIPT = """\
screen: {size: 32x20}
tempo: {bpm: 120, rows_per_beat: 4}
sync: demo.rocket
clips:
  - {effect: plasma, name: sky, start: 0, end: 4:0}
  - {effect: solid, name: bar, start: 1:0, end: 2:0, layer: 1, params: {top: 0.25, bottom: BOTTOM}}
"""
ROCKET = """<sync rows="64"><tracks>
<track name="sky:shift"><key row="0" value="0" interpolation="1"/><key row="16" value="0.5" interpolation="0"/></track>
</tracks></sync>
"""


def write(tmp_path, rocket=ROCKET, bottom="0.75"):
    (tmp_path / "demo.rocket").write_text(rocket)
    (tmp_path / "demo.yaml").write_text(SCRIPT.replace("BOTTOM", bottom))
    return tmp_path / "demo.yaml"


def errors(path):
    with pytest.raises(InputErrors) as e:
        load_demo(path)
    return [str(x) for x in e.value.errors]


def test_sync_file_keys_replace_the_scripts(tmp_path):
    demo = load_demo(write(tmp_path))
    sky = demo.clips[0]
    assert sky.values(2.0)["shift"] == 0.25  # row 8 of a linear 0 → 0.5 over rows 0..16
    assert sky.values(5.0)["shift"] == 0.5
    assert demo.sync.file == tmp_path / "demo.rocket" and demo.sync.file in demo.watch_files


def test_unmatched_track_names_say_where_and_suggest(tmp_path):
    rocket = ROCKET.replace("sky:shift", "sky:shfit")
    (message,) = errors(write(tmp_path, rocket))
    assert message.startswith(f"{tmp_path / 'demo.rocket'}:2:1: track 'sky:shfit' matches no parameter")
    assert "did you mean 'sky:shift'?" in message


@pytest.mark.parametrize(
    "key, expected",
    [
        ('row="-1" value="0" interpolation="1"', "row='-1'; expected a whole number"),
        ('row="4" value="oops" interpolation="1"', "value='oops'; expected a finite number"),
        ('row="4" value="1" interpolation="7"', "interpolation='7'; expected a whole number from 0 to 3"),
        ('row="0" value="1" interpolation="1"', "row 0 is not after row 0"),
    ],
)
def test_bad_keys_give_file_line_column(tmp_path, key, expected):
    rocket = ROCKET.replace('<key row="16" value="0.5" interpolation="0"/>', f"\n  <key {key}/>")
    (message,) = errors(write(tmp_path, rocket))
    assert message.startswith(f"{tmp_path / 'demo.rocket'}:3:3:") and expected in message


def test_malformed_xml_and_doctype(tmp_path):
    assert ":2:" in errors(write(tmp_path, "<sync>\n<tracks></sync>"))[0]
    assert "DOCTYPE is not allowed" in errors(write(tmp_path, '<!DOCTYPE x [<!ENTITY a "b">]><sync/>'))[0]


def test_per_parameter_source_and_track_files(tmp_path):
    data = struct.pack("<i", 2) + struct.pack("<ifB", 4, 0.5, 1) + struct.pack("<ifB", 8, 1.0, 0)
    name = files.track_file_name("sync", "bar:bottom")
    assert name == "sync_bar-3Abottom.track"
    (tmp_path / name).write_bytes(data)
    demo = load_demo(write(tmp_path, bottom=f"{{rocket: {name}}}"))
    bar = demo.clips[1]
    assert bar.values(1.5)["bottom"] == 0.75  # row 6: halfway from 0.5 to 1.0
    assert files.track_name_of(tmp_path / name) == "bar:bottom"
    (tmp_path / name).write_bytes(data[:-1])
    assert "bytes for 2 keys" in errors(tmp_path / "demo.yaml")[0]


def test_per_parameter_source_names_a_missing_track(tmp_path):
    msg = errors(write(tmp_path, bottom="{rocket: demo.rocket, track: 'sky:shif'}"))[0]
    assert "has no track 'sky:shif' (did you mean 'sky:shift'?)" in msg and ":6:" in msg


def test_write_read_round_trip_keeps_float32(tmp_path):
    tracks = {"a:b": [(0, 0.1, 1), (3, -2.5e-7, 3)], "c": []}
    files.write_rocket(tmp_path / "x.rocket", tracks, 16)
    back = files.read_rocket(tmp_path / "x.rocket")
    assert back.rows == 16 and [t.name for t in back.tracks] == ["a:b", "c"]
    assert [(k.row, k.value, k.type) for k in back.tracks[0].keys] == [
        (0, float(np.float32(0.1)), 1),
        (3, float(np.float32(-2.5e-7)), 3),
    ]
    with pytest.raises(InputError, match="no element found"):
        files.parse_rocket(b"", tmp_path / "e.rocket")


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "demokit", *args], cwd=cwd, capture_output=True, text=True)


def test_convert_both_ways_gives_the_same_frames(tmp_path):
    script = write(tmp_path)
    done = run("convert", "demo.rocket", "demo.yaml", "-o", "keys.yaml", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    keys = (tmp_path / "keys.yaml").read_text()
    assert "[16r, 0.5, step]" in keys and "sky:" in keys
    # The keys pasted into the script (no sync file) give the sync file's values.
    pasted = SCRIPT.replace("BOTTOM", "0.75").replace("sync: demo.rocket\n", "")
    pasted = pasted.replace("end: 4:0}", "end: 4:0, params: {shift: {keys: [[0r, 0.0, linear], [16r, 0.5, step]]}}}")
    (tmp_path / "pasted.yaml").write_text(pasted)
    a, b = load_demo(script).clips[0], load_demo(tmp_path / "pasted.yaml").clips[0]
    for beat in (0.0, 1.3, 2.0, 3.9, 4.0, 7.5):
        assert a.values(beat)["shift"] == pytest.approx(b.values(beat)["shift"], abs=1e-7)
    done = run("convert", "demo.yaml", "--tracks", "-o", "back.rocket", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    back = files.read_rocket(tmp_path / "back.rocket").by_name()
    assert [(k.row, k.value, k.type) for k in back["sky:shift"].keys] == [(0, 0.0, 1), (16, 0.5, 0)]
    assert back["bar:bottom"].keys == [] and "sky:speed" in back
    again = run("convert", "demo.yaml", "--tracks", "-o", "back.rocket", cwd=tmp_path)
    assert again.returncode == 2 and "--force" in again.stderr


def test_check_reports_rocket_errors(tmp_path):
    write(tmp_path, ROCKET.replace("sky:shift", "sky:nope"))
    done = run("check", "demo.yaml", cwd=tmp_path)
    assert done.returncode == 1 and "demo.rocket:2:1: track 'sky:nope' matches no parameter" in done.stderr
    assert "Traceback" not in done.stderr


def test_rows_follow_tempo_changes_and_vec3_components(tmp_path):
    from demokit.effect import Param
    from demokit.sync.params import RocketParam, Slot, bind, rocket_track
    from demokit.timeline import Clip

    text = SCRIPT.replace(
        "tempo: {bpm: 120, rows_per_beat: 4}", "tempo: {bpm: 120, rows_per_beat: 4, changes: [{at: 4b, bpm: 60}]}"
    )
    (tmp_path / "demo.rocket").write_text(ROCKET)
    (tmp_path / "demo.yaml").write_text(text.replace("BOTTOM", "0.75"))
    demo = load_demo(tmp_path / "demo.yaml")
    track = rocket_track([(0, 0.0, 1), (16, 0.5, 0)])
    for t in (0.5, 1.9, 2.5, 4.0, 5.5):  # beat 4 is at 2 s; then a beat lasts 1 s
        beat = demo.tempo.beats(t)
        assert demo.clips[0].values(beat)["shift"] == track(demo.tempo.rows(t))
    clip = Clip("obj", "x", 2.0, 6.0, params={"pos": (1.0, 2.0, 3.0)}, specs={"pos": Param("vec3")}, start_beat=4.0)
    bound = bind(clip, {"obj:pos.y": Slot(rocket_track([(16, 5.0, 0)]))}, 4)
    assert isinstance(bound.params["pos"], RocketParam)
    assert bound.values(5.0)["pos"] == (1.0, 5.0, 3.0)  # x and z keep the script's value


def test_import_matches_a_pattern_and_the_sync_file_wins(tmp_path):
    old = ROCKET.replace('value="0.5"', 'value="0.25"').replace(
        "</tracks>", '<track name="bar:top"><key row="0" value="0.1" interpolation="0"/></track>\n</tracks>'
    )
    (tmp_path / "old.rocket").write_text(old)
    write(tmp_path)
    text = (tmp_path / "demo.yaml").read_text()
    imported = "sync: {file: demo.rocket, import: [{file: old.rocket, match: 'bar:*'}]}"
    (tmp_path / "demo.yaml").write_text(text.replace("sync: demo.rocket", imported))
    demo = load_demo(tmp_path / "demo.yaml")
    assert demo.clips[1].values(5.0)["top"] == pytest.approx(0.1)  # imported: bar:* only
    assert demo.clips[0].values(5.0)["shift"] == 0.5  # sky:shift from the sync file, not old.rocket
    (tmp_path / "demo.yaml").write_text(text.replace("sync: demo.rocket", imported.replace("bar:*", "*")))
    demo = load_demo(tmp_path / "demo.yaml")
    assert demo.clips[0].values(5.0)["shift"] == 0.5  # the sync file still wins over an import


def test_import_reads_the_players_track_files(tmp_path):
    (tmp_path / "export").mkdir()
    key = struct.pack("<i", 1) + struct.pack("<ifB", 0, 0.125, 0)
    (tmp_path / "export" / files.track_file_name("sync", "bar:top")).write_bytes(key)
    write(tmp_path)
    text = (tmp_path / "demo.yaml").read_text()
    imported = "sync: {file: demo.rocket, import: [{file: 'export/sync_*.track'}]}"
    (tmp_path / "demo.yaml").write_text(text.replace("sync: demo.rocket", imported))
    assert load_demo(tmp_path / "demo.yaml").clips[1].values(5.0)["top"] == 0.125
    (tmp_path / "demo.yaml").write_text(text.replace("sync: demo.rocket", imported.replace("export", "nowhere")))
    assert "no file matches 'nowhere/sync_*.track'" in errors(tmp_path / "demo.yaml")[0]
