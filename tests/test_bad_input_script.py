"""Scripts that used to end in a traceback, a hang or gigabytes: now one check line each."""

import re

import pytest

from demokit.cli import main
from demokit.script import load_demo
from demokit.yamlnodes import MAX_ALIASED_VALUES, MAX_DEPTH

BIG = "9" * 400


PLASMA = "clips:\n  - {{effect: plasma, start: 0, end: 1{extra}}}\n"


@pytest.mark.parametrize(
    "text, expected",
    [
        ("tempo: {bpm: !!float abc}\n", "1:14: tempo bpm: expected a number, got 'abc' (not a valid !!float)"),
        ("tempo: {bpm: !!int abc}\n", "1:14: tempo bpm: expected a number, got 'abc' (not a valid !!int)"),
        (
            "clips:\n  - {effect: image, start: 0, end: 1, params: {tile: !!bool maybe}}\n",
            "2:54: clip 1 (image) param 'tile': expected true or false, got 'maybe' (not a valid !!bool)",
        ),
        (f"tempo: {{bpm: {BIG}}}\n", "1:14: tempo bpm: 99999999999999999999… (400 digits) is too large for a number"),
        (
            PLASMA.format(extra=f", layer: {BIG}"),
            "2:47: clip 1 (plasma) layer: 99999999999999999999… (400 digits) is too large for an integer",
        ),
        (
            PLASMA.format(extra=f", palette: [0, {BIG}]"),
            "2:53: clip 1 (plasma) palette: 99999999999999999999… (400 digits) is too large for an integer",
        ),
        (
            PLASMA.format(extra=f", params: {{speed: {BIG}}}"),
            "2:56: clip 1 (plasma) param 'speed': 99999999999999999999… (400 digits) is too large for a number",
        ),
        (
            f"screen: {{size: [{BIG}, 200]}}\n",
            "1:17: screen size: 99999999999999999999… (400 digits) is too large for an integer",
        ),
        (
            f"markers: {{a: {BIG}}}\n",
            "1:14: marker 'a': '99999999999999999999' is too large; expected at most 1e+06 of its unit",
        ),
        (f"screen: {{size: {'9' * 5000}x1}}\n", "1:16: screen size: expected WIDTHxHEIGHT"),
        (f'markers: {{a: "{BIG}:0"}}\n', "1:14: marker 'a': '99999999999999999999' is too large"),
        ("clips: " + "[" * 500 + "]" * 500 + "\n", f"1:{7 + MAX_DEPTH}: invalid YAML: nested more than 64 levels"),
    ],
    ids=[
        "float abc",
        "int abc",
        "bool maybe",
        "bpm",
        "layer",
        "palette",
        "param",
        "size",
        "marker",
        "5000 digits",
        "bar",
        "nest",
    ],
)
def test_bad_values_are_positioned(check, text, expected):
    lines = check(text)
    assert lines[0].startswith(expected), lines


def test_aliases_cannot_multiply_the_work(check):
    """83 KB: one 1,000-key mapping aliased 10,000 times took `check` 88 s and 3.5 GB."""
    block = "{" + ", ".join(f"k{i}: {i}" for i in range(1000)) + "}"
    text = "base: &c " + block + "\nclips:\n" + "  - *c\n" * 10_000
    lines = check(text)
    over = MAX_ALIASED_VALUES // 2001 + 2  # each alias stands for 2,001 values
    assert lines == [
        f"{over + 1}:5: invalid YAML: aliases expand the document to more than 100000 extra values; "
        "write the values out or share fewer of them"
    ]


def test_modest_aliases_still_work(tmp_path):
    path = tmp_path / "demo.yaml"
    clips = "".join(f"  - {{effect: plasma, start: {i}, end: {i + 1}, params: *p}}\n" for i in range(1, 200))
    path.write_text("clips:\n  - {effect: plasma, start: 0, end: 1, params: &p {speed: 2, scale: 3}}\n" + clips)
    demo = load_demo(path)
    assert len(demo.clips) == 200 and all(c.params["speed"] == 2.0 for c in demo.clips)


def test_twenty_thousand_clips_are_named_like_one(tmp_path):
    """Unnamed clips get their effect's name, then -2, -3…, skipping names already taken."""
    path = tmp_path / "many.yaml"
    clips = ["  - {effect: plasma, start: 0, end: 1, name: plasma-3}\n"]
    clips += [f"  - {{effect: plasma, start: {i % 97}, end: {i % 97 + 1}}}\n" for i in range(20_000)]
    path.write_text("clips:\n" + "".join(clips))
    names = [c.name for c in load_demo(path).clips]
    assert len(set(names)) == len(names) == 20_001
    assert names[:5] == ["plasma-3", "plasma", "plasma-2", "plasma-4", "plasma-5"]
    assert names[-1] == "plasma-20001"


def test_no_yaml_tag_runs_code(tmp_path, capsys):
    """Held: python tags are never constructed, wherever they stand."""
    marker = tmp_path / "ran"
    call = f'!!python/object/apply:os.system ["touch {marker}"]'
    for where in (f"title: {call}\n", f"tempo: {{bpm: {call}}}\n", PLASMA.format(extra=f", params: {{speed: {call}}}")):
        path = tmp_path / "demo.yaml"
        path.write_text(where)
        main(["check", str(path)])
        assert "Traceback" not in capsys.readouterr().err
    keys = tmp_path / "cam.keys"
    keys.write_text(f"camera:\n  position: [0, -10, 0]\n  target: {call}\n")
    assert main(["convert", str(keys), "-o", str(tmp_path / "x.vue")]) == 1
    assert not marker.exists()


def test_key_file_numbers_and_frames_are_bounded(tmp_path, capsys):
    keys = tmp_path / "cam.keys"
    for body, message in [
        (
            f"camera:\n  position: [0, -10, {BIG}]\n  target: [0, 0, 0]\n",
            "2:22: camera position: 99999999999999999999… (400 digits) is too large",
        ),
        ("camera:\n  position: [0, -10, !!float x]\n  target: [0, 0, 0]\n", "(not a valid !!float)"),
        ("frames: [0, 5000000]\ncamera:\n  position: [0, -10, 0]\n  target: [0, 0, 0]\n", "more than 100000 frames"),
        (
            "camera:\n  position: [{frame: 0, value: [0, 0, 0]}, {frame: 9000000, value: [1, 1, 1]}]\n  target: [0, 0, 0]\n",
            "more than 100000 frames",
        ),
        ("camera:\n  position: [0, 0, 0]\n  target: [0, 0, 0]\n", "camera position equals its target"),
    ]:
        keys.write_text(body)
        assert main(["convert", str(keys), "-o", str(tmp_path / "x.vue")]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"{keys}:") and message in err and "Traceback" not in err, err
    assert not (tmp_path / "x.vue").exists()


@pytest.mark.parametrize(
    "bad, where",
    [
        ("speed: 1", "speed: !!float abc"),
        ("speed: 1", f"speed: {BIG}"),
        ("clips:", "deep: " + "[" * 500 + "]" * 500 + "\nclips:"),
    ],
    ids=["tag", "digits", "nesting"],
)
def test_the_players_error_box_shows_the_position(write_script, bad, where):
    """The player shows what a failed reload raised; check errors make it point at the spot."""
    from test_player import SCRIPT, headless, with_bar

    script = write_script(with_bar())
    player, lines = headless(script)
    player.step()
    write_script(with_bar(text=SCRIPT.replace(bad, where, 1)))
    player.step()
    assert player.errors and all(re.match(rf"{re.escape(str(script))}:\d+:\d+: ", e) for e in player.errors), (
        player.errors
    )
    assert lines[-1].startswith("reload failed: ")


def test_bytes_that_are_not_utf8_and_control_characters_are_positioned(check, tmp_path, capsys):
    assert check("clips:\n  - \x03\n") == ["2:5: invalid YAML: character #x0003 (control characters are not allowed)"]
    path = tmp_path / "latin.yaml"
    path.write_bytes(b"title: caf\xe9\n")
    assert main(["check", str(path)]) == 1
    assert capsys.readouterr().err == f"{path}:1:11: not UTF-8 text: byte 0xe9 (invalid continuation byte)\n"
    keys = tmp_path / "cam.keys"
    keys.write_bytes(b"camera: \xff\n")
    assert main(["convert", str(keys), "-o", str(tmp_path / "x.vue")]) == 1
    assert capsys.readouterr().err == f"{keys}:1:9: not UTF-8 text: byte 0xff (invalid start byte)\n"
