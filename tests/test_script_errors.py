"""Broken demo scripts: each gives its own file:line:column message, all at once, exit 1."""

import copy
import re

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from demokit.cli import main
from demokit.errors import InputErrors
from demokit.script import load_demo

CASES = {
    "yaml syntax": ("clips: [\n  {effect: solid\n", "3:1: invalid YAML: expected ',' or '}', but got '<stream end>'"),
    "not a mapping": (
        "- 1\n- 2\n",
        "1:1: the script: expected a mapping with keys title, screen, assets, palette, music, tempo, clips, palette_events, markers, duration, sync, got a list",
    ),
    "unknown key": (
        "tmepo: {bpm: 120}\n",
        "1:1: unknown key 'tmepo' in the script (did you mean 'tempo'?); valid keys: title, screen, assets, palette, music, tempo, clips, palette_events, markers, duration, sync",
    ),
    "duplicate key": ("title: a\ntitle: b\n", "2:1: duplicate key 'title' in the script"),
    "wrong type": ("tempo: {bpm: fast}\n", "1:14: tempo bpm: expected a number, got 'fast'"),
    "bpm range": ("tempo:\n  bpm: 0\n", "2:8: tempo bpm: 0 is out of range; expected a number above 0"),
    "int expected": ("tempo: {rows_per_beat: 2.5}\n", "1:24: tempo rows_per_beat: expected an integer, got '2.5'"),
    "unknown param": (
        "clips:\n  - effect: probe\n    start: 0\n    length: 1\n    params: {levle: 1}\n",
        "5:14: clip 1 (probe): unknown parameter 'levle' (did you mean 'level'?); valid parameters: level, count, pos, kind, image, label",
    ),
    "param range": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {level: 1.5}}\n",
        "2:58: clip 1 (probe) param 'level': 1.5 is out of range; expected a number between 0 and 1",
    ),
    "track key range": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {count: {keys: [[0, 1], [1b, 10]]}}}\n",
        "2:79: clip 1 (probe) param 'count' key 2 value: 10 is out of range; expected an integer between 1 and 9",
    ),
    "ends before start": (
        "clips:\n  - effect: solid\n    start: 4:0\n    end: 8b\n",
        "4:10: clip 1 (solid): ends at 8b (4s), not after its start 4:0 (8s)",
    ),
    "end and length": (
        "clips:\n  - {effect: solid, start: 0, end: 2, length: 1}\n",
        "2:5: clip 1 (solid): give exactly one of 'end' or 'length'",
    ),
    "missing music": (
        "music: nowhere.ogg\n",
        "1:8: music: file 'nowhere.ogg' not found (looked for {dir}/nowhere.ogg)",
    ),
    "missing path param": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {image: sky.png}}\n",
        "2:58: clip 1 (probe) param 'image': file 'sky.png' not found (looked for {dir}/sky.png)",
    ),
    "bad time": (
        "clips:\n  - {effect: solid, start: 16x, length: 1}\n",
        "2:28: clip 1 (solid) start: time '16x': expected seconds (12.5 or 12.5s), beats (16b), bars:beats (4:2) or rows (128r)",
    ),
    "beat outside bar": (
        "tempo: {beats_per_bar: 3}\nmarkers: {drop: 4:3}\n",
        "2:17: marker 'drop': bars:beats 4:3: the beat must be below beats_per_bar (3)",
    ),
    "bad colour": (
        "palette:\n  - {range: 7, colour: red}\n",
        "2:24: palette entry 1 colour: colour 'red': expected #rrggbb",
    ),
    "backwards range": (
        "clips:\n  - {effect: solid, start: 0, length: 1, palette: [200, 100]}\n",
        "2:51: clip 1 (solid) palette: range [200, 100] is backwards; expected first <= last",
    ),
    "index out of palette": (
        "palette:\n  - {range: [0, 256], colour: '#000000'}\n",
        "2:17: palette entry 1 range: 256 is out of range; expected an integer between 0 and 255",
    ),
    "mode typo": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {level: {keys: [[0, 0]], mode: smoth}}}\n",
        "2:81: clip 1 (probe) param 'level' mode: unknown value 'smoth' (did you mean 'smooth'?); valid choices: step, linear, smooth, ramp, cubic",
    ),
    "outside typo": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {level: {keys: [[0, 0]], outside: lop}}}\n",
        "2:84: clip 1 (probe) param 'level' outside: unknown value 'lop' (did you mean 'loop'?); valid choices: clamp, loop, pingpong",
    ),
    "keys out of order": (
        "clips:\n  - effect: probe\n    start: 0\n    length: 4b\n    params:\n      level:\n        keys:\n          - [2b, 0.1]\n          - [1b, 0.2]\n",
        "9:13: clip 1 (probe) param 'level' key 2: time '1b' is not after key 1's; key times must increase",
    ),
    "vec3 length": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {pos: [1, 2]}}\n",
        "2:56: clip 1 (probe) param 'pos': expected [x, y, z], got 2 values",
    ),
    "choice typo": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {kind: noize}}\n",
        "2:57: clip 1 (probe) param 'kind': unknown value 'noize' (did you mean 'noise'?); valid choices: wave, noise",
    ),
    "not keyframable": (
        "clips:\n  - {effect: probe, start: 0, length: 1, params: {label: {keys: [[0, 1]]}}}\n",
        "2:58: clip 1 (probe) param 'label': a str parameter cannot be keyframed; only float, int and vec3 can",
    ),
    "tempo changes order": (
        "tempo:\n  changes:\n    - {at: 8b, bpm: 100}\n    - {at: 1:0, bpm: 90}\n",
        "4:12: tempo change 2: a tempo change at beat 4 must come after the one before it (beat 8)",
    ),
    "duplicate clip name": (
        "clips:\n  - {effect: solid, name: a, start: 0, length: 1}\n  - {effect: solid, name: a, start: 1, length: 1}\n",
        "3:27: clip 'a': duplicate clip name 'a'",
    ),
    "event kinds": (
        "palette_events:\n  - {fade: '#000000', flash: '#ffffff', start: 0, length: 1}\n",
        "2:5: palette event 1: give exactly one of 'fade', 'flash', 'cycle'",
    ),
    "event key": (
        "palette_events:\n  - {cycle: [0, 15], start: 0, length: 1, to: 0.5}\n",
        "2:47: palette event 1: key 'to' does not apply to a cycle event",
    ),
    "screen size": (
        "screen: {size: 320by200}\n",
        "1:16: screen size: expected WIDTHxHEIGHT (e.g. 320x200) or [width, height] between 1 and 4096, got '320by200'",
    ),
    "missing effect": ("clips:\n  - {start: 0, length: 1}\n", "2:5: clip 1: missing key 'effect'"),
    "empty": ("", "1:1: the script is empty; expected a mapping with clips"),
}


@pytest.mark.parametrize("name", CASES)
def test_broken_script(check, tmp_path, name):
    text, expected = CASES[name]
    assert check(text) == [expected.replace("{dir}", str(tmp_path))]


def test_unknown_effect_suggests_the_closest(check):
    (line,) = check("clips:\n  - {effect: plasm, start: 0, length: 1}\n")
    assert line.startswith("2:14: clip 1: unknown effect 'plasm' (did you mean 'plasma'?); valid effects: ")
    assert "probe" in line and "solid" in line


def test_every_error_of_a_script_at_once(check):
    lines = check("""
        tmepo: 1
        tempo: {bpm: -5}
        clips:
          - {effect: probe, start: 0, end: 2b, params: {level: 7, kind: x}}
          - {effect: solid, start: 3b, end: 1b}
        markers: {a: zz}
    """)
    positions = [tuple(map(int, re.match(r"(\d+):(\d+):", s).groups())) for s in lines]
    assert len(lines) == 6
    assert positions == sorted(positions)
    assert [p[0] for p in positions] == [1, 2, 4, 4, 5, 6]


def test_missing_script_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.yaml")]) == 1
    assert capsys.readouterr().err == f"{tmp_path / 'none.yaml'}: demo script not found\n"


def test_broken_plugin_is_named_and_does_not_take_the_others_down(check, tmp_path, capsys):
    (tmp_path / "plugins" / "broken.py").write_text("import no_such_module_xyz\n")
    (line,) = check("clips:\n  - {effect: broken_fx, start: 0, length: 1}\n  - {effect: probe, start: 0, length: 1}\n")
    assert line.startswith("2:14: clip 1: unknown effect 'broken_fx'")
    assert line.endswith(
        f"note: plugin 'plugins/broken.py' ({tmp_path / 'plugins' / 'broken.py'}) failed to load: "
        "ModuleNotFoundError: No module named 'no_such_module_xyz'"
    )


def test_broken_plugin_is_a_warning_when_unused(tmp_path, capsys):
    (tmp_path / "plugins").mkdir()
    (tmp_path / "plugins" / "oops.py").write_text("raise RuntimeError('boom')\n")
    path = tmp_path / "demo.yaml"
    path.write_text("clips: [{effect: solid, start: 0, length: 1}]\n")
    assert main(["check", str(path)]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: plugin 'plugins/oops.py'") and "RuntimeError: boom" in err


KEYS = [
    "title",
    "screen",
    "size",
    "pixel_aspect",
    "tempo",
    "bpm",
    "changes",
    "at",
    "clips",
    "effect",
    "start",
    "end",
    "length",
    "params",
    "level",
    "pos",
    "keys",
    "mode",
    "outside",
    "palette",
    "range",
    "colour",
    "gradient",
    "palette_events",
    "fade",
    "cycle",
    "markers",
    "duration",
    "value",
    "tension",
    "kind",
    "count",
]
scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-300, 300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["4:2", "16b", "128r", "1.5s", "probe", "solid", "cubic", "#ff00ff", "loop", "x", "", "1e400"]),
)
documents = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(KEYS), inner, max_size=5),
    max_leaves=25,
)


def loads_or_reports_positions(path, doc) -> None:
    """Write ``doc`` as YAML: it must load, or fail with errors that all carry a position."""
    path.write_text(yaml.safe_dump(doc))
    try:
        load_demo(path)
    except InputErrors as e:
        assert e.errors and all(err.file == str(path) and err.line and err.column for err in e.errors)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(doc=st.dictionaries(st.sampled_from(KEYS), documents, max_size=6))
def test_any_document_gives_a_demo_or_positioned_errors(tmp_path, probe_plugin, doc):
    loads_or_reports_positions(tmp_path / "fuzz.yaml", doc)


VALID = yaml.safe_load("""
tempo: {bpm: 120, rows_per_beat: 8, changes: [{at: "4:0", bpm: 90}]}
screen: {size: [64, 40], pixel_aspect: "5:6"}
palette: [{range: [0, 15], gradient: ["#000000", "#ffffff"]}]
clips:
  - effect: probe
    start: "1:0"
    length: 8b
    palette: [0, 15]
    params:
      level: {keys: [[0b, 0.1, cubic], {at: 2b, value: 0.5, mode: cubic, tension: 0.5}, [4b, 0.2]], outside: loop}
      pos: {keys: [[0, [1, 2, 3]], [1, [4, 5, 6], smooth]]}
      kind: noise
      count: 3
palette_events: [{fade: "#000000", start: 0, length: 1b}, {cycle: [0, 15], start: 1, end: 2, speed: 2}]
markers: {a: 16r}
""")


def leaves(node, path=()):
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else None
    if items is None:
        return [path]
    return [path] + [p for k, v in items for p in leaves(v, path + (k,))]


PATHS = leaves(VALID)


def test_the_fuzzed_script_is_valid_to_begin_with(tmp_path, probe_plugin):
    (tmp_path / "ok.yaml").write_text(yaml.safe_dump(VALID))
    assert [c.effect for c in load_demo(tmp_path / "ok.yaml").clips] == ["probe"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.sampled_from(PATHS[1:]), value=documents)
def test_any_mutation_of_a_valid_script_gives_a_demo_or_positioned_errors(tmp_path, probe_plugin, where, value):
    doc = copy.deepcopy(VALID)
    parent = doc
    for k in where[:-1]:
        parent = parent[k]
    parent[where[-1]] = value
    loads_or_reports_positions(tmp_path / "fuzz.yaml", doc)
