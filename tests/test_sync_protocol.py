"""The Rocket client and live session against a scripted editor (a socket server in the test).

The scripted editor speaks the protocol byte by byte as FIELD.md and the real editor's
source describe it; the player runs headless with a fixed clock, so every check is exact.
"""

import socket
import struct
import time

import numpy as np
import pytest

from demokit.player import Player
from demokit.player.clock import FixedClock
from demokit.script import load_demo
from demokit.sync import protocol
from demokit.sync.client import Client, Connected, Disconnected, parse_address
from demokit.sync.session import Session

SCRIPT = """\
title: rocket test
screen: {size: 48x32}
tempo: {bpm: 120, rows_per_beat: 4}
sync: demo.rocket
palette:
  - {range: [0, 255], gradient: ["#000000", "#ff0000", "#ffff00", "#0000ff"]}
clips:
  - {effect: plasma, name: sky, start: 0, end: 4:0, params: {speed: 1}}
  - {effect: solid, name: bar, start: 1:0, end: 2:0, layer: 1, params: {index: 200, top: 0.4, bottom: 0.6}}
"""
NAMES = ["sky:speed", "sky:scale", "sky:shift", "bar:index", "bar:top", "bar:bottom"]


def until(condition, step, what, timeout=5.0):
    """Call ``step`` until ``condition()`` holds; fail after ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            pytest.fail(f"timed out waiting for {what}")
        step()
        time.sleep(0.001)


class Editor:
    """A scripted editor: listens, greets, records GET_TRACK and SET_ROW, sends what a test says."""

    def __init__(self):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.server.setblocking(False)
        self.port = self.server.getsockname()[1]
        self.conn = None
        self.inbox = bytearray()

    def accept(self, greet=protocol.SERVER_GREET):
        try:
            conn, _ = self.server.accept()
        except BlockingIOError:
            return False
        conn.setblocking(True)
        conn.settimeout(5)
        got = b""
        while len(got) < len(protocol.CLIENT_GREET):
            got += conn.recv(64)
        assert got == protocol.CLIENT_GREET
        conn.sendall(greet)
        conn.setblocking(False)
        self.conn, self.inbox = conn, bytearray()
        return True

    def read(self):
        try:
            while chunk := self.conn.recv(65536):
                self.inbox += chunk
        except BlockingIOError:
            pass

    def requests(self):
        """The track names asked for, and the rows reported, so far (in order)."""
        self.read()
        names, rows, buf, pos = [], [], bytes(self.inbox), 0
        while pos < len(buf):
            if buf[pos] == protocol.GET_TRACK:
                (n,) = struct.unpack_from(">I", buf, pos + 1)
                if pos + 5 + n > len(buf):
                    break
                names.append(buf[pos + 5 : pos + 5 + n].decode())
                pos += 5 + n
            else:
                assert buf[pos] == protocol.SET_ROW
                if pos + 5 > len(buf):
                    break
                rows.append(struct.unpack_from(">I", buf, pos + 1)[0])
                pos += 5
        return names, rows

    def send(self, data, pieces=1):
        """Send bytes cut into ``pieces`` parts, each flushed on its own (split TCP reads)."""
        cuts = np.linspace(0, len(data), pieces + 1).astype(int)
        self.conn.setblocking(True)
        for a, b in zip(cuts, cuts[1:], strict=False):
            self.conn.sendall(data[a:b])
            time.sleep(0.002)
        self.conn.setblocking(False)

    def close(self):
        if self.conn:
            self.conn.close()
        self.server.close()


def set_key(track, row, value, kind):
    return struct.pack(">BIIfB", protocol.SET_KEY, track, row, value, kind)


def delete_key(track, row):
    return struct.pack(">BII", protocol.DELETE_KEY, track, row)


def set_row(row):
    return struct.pack(">BI", protocol.SET_ROW, row)


def pause(flag):
    return struct.pack(">BB", protocol.PAUSE, flag)


SAVE = bytes([protocol.SAVE_TRACKS])


@pytest.fixture
def editor():
    e = Editor()
    yield e
    e.close()


@pytest.fixture
def script(write_script):
    return write_script(SCRIPT)


def live_player(script, port):
    lines, warnings = [], []
    session = Session(Client("127.0.0.1", port), log=lines.append, warn=warnings.append)
    player = Player(
        session.bind(load_demo(script)),
        clock_for=lambda demo, t: FixedClock(30.0, t),
        watch_interval=0,
        log=lines.append,
        load=lambda p: session.bind(load_demo(p)),
        sync=session,
    )
    return player, session, lines, warnings


def connect(player, editor):
    until(editor.accept, player.step, "the player to connect")
    until(lambda: len(editor.requests()[0]) == len(NAMES), player.step, "the track requests")


def still(script, t):
    """The frame at ``t`` from the files alone, as ``demokit render`` draws it."""
    player = Player(load_demo(script), start=t, clock_for=lambda demo, t: FixedClock(30.0, t), watch_interval=0)
    player.step()
    return player.fb.pixels.copy(), player.fb.palette.copy()


def test_decoder_handles_every_split_of_a_stream():
    stream = set_key(3, 17, 0.25, 2) + delete_key(1, 9) + set_row(77) + pause(1) + SAVE + set_key(0, 0, -1.5, 0)
    whole = protocol.Decoder().feed(stream)
    assert whole == [
        protocol.SetKey(3, 17, 0.25, 2),
        protocol.DeleteKey(1, 9),
        protocol.SetRow(77),
        protocol.Pause(True),
        protocol.SaveTracks(),
        protocol.SetKey(0, 0, -1.5, 0),
    ]
    for cut in range(1, len(stream)):
        d = protocol.Decoder()
        assert d.feed(stream[:cut]) + d.feed(stream[cut:]) == whole
    d = protocol.Decoder()
    assert [m for b in stream for m in d.feed(bytes([b]))] == whole and d.pending == 0


def test_decoder_rejects_garbage():
    with pytest.raises(protocol.ProtocolError, match="unknown command byte 200"):
        protocol.Decoder().feed(set_row(1) + b"\xc8garbage")


def test_parse_address():
    assert parse_address(None) == ("localhost", 1338)
    assert parse_address("10.0.0.2:4000") == ("10.0.0.2", 4000)
    assert parse_address(":4000") == ("localhost", 4000)
    with pytest.raises(ValueError, match="port 'x'"):
        parse_address("host:x")


def test_no_editor_is_one_line_and_the_demo_plays(script):
    with socket.create_server(("127.0.0.1", 0)) as s:
        port = s.getsockname()[1]  # a port nobody listens on once closed
    player, _, lines, _ = live_player(script, port)
    end = time.monotonic() + 1.0
    while time.monotonic() < end:
        assert player.step()
        player.clock.tick()
    missing = [line for line in lines if line.startswith("rocket: no editor")]
    assert len(missing) == 1 and f"127.0.0.1:{port}" in missing[0]


def test_keys_rows_pause_and_save_match_the_files(script, editor, tmp_path):
    player, session, lines, warnings = live_player(script, editor.port)
    connect(player, editor)
    assert editor.requests()[0] == NAMES  # one request per parameter, never twice
    # Many keys at once, split into odd pieces: shift ramps over the demo, bottom steps.
    keys = b"".join(set_key(2, row, row / 64, row % 4) for row in range(0, 64, 2))
    keys += set_key(5, 16, 0.9, 0) + set_key(5, 20, 0.7, 1) + set_key(5, 24, 0.8, 0)
    editor.send(keys + set_row(18) + pause(1), pieces=7)
    until(lambda: player.t == player.demo.tempo.seconds_at_row(18), player.step, "the seek to row 18")
    assert player.paused
    until(lambda: session.slots["bar:bottom"].track is not None, player.step, "the keys")
    shown = player.fb.pixels.copy(), player.fb.palette.copy()
    assert player.demo.clips[1].values(player.demo.tempo.beats(player.t))["bottom"] == pytest.approx(
        0.9
    )  # step key at row 16
    editor.send(delete_key(5, 20))
    until(lambda: 20 not in session.keys["bar:bottom"], player.step, "the delete")
    editor.send(set_key(5, 20, 0.7, 1) + SAVE)
    until(lambda: any("saved" in line for line in lines), player.step, "the save")
    assert (tmp_path / "demo.rocket").read_text().count("<key ") == 35
    assert not warnings
    # Without an editor the files give the frame the connected session showed.
    pixels, palette = still(script, player.t)
    assert np.array_equal(pixels, shown[0]) and np.array_equal(palette, shown[1])
    # The player's own seeking moves the editor's cursor.
    player.step(["right"])
    player.step()
    until(lambda: editor.requests()[1][-1:] == [20], player.step, "SET_ROW 20 from the player")
    player.close()


def test_unknown_tracks_and_bad_keys_warn_and_play_on(script, editor):
    player, session, _, warnings = live_player(script, editor.port)
    connect(player, editor)
    editor.send(set_key(99, 0, 1.0, 1) + set_key(1, 0, float("nan"), 1) + set_key(1, 0, 2.0, 9) + set_key(1, 4, 2.0, 1))
    until(lambda: session.slots["sky:scale"].track is not None, player.step, "the good key")
    assert len(warnings) == 3 and "track number 99" in warnings[0]
    assert player.step()
    player.close()


def test_garbage_and_restarts_reconnect(script, editor):
    player, session, lines, warnings = live_player(script, editor.port)
    connect(player, editor)
    editor.send(set_key(0, 0, 3.0, 0))
    until(lambda: session.slots["sky:speed"].track is not None, player.step, "the first key")
    editor.send(b"\xffnot rocket")
    until(lambda: warnings, player.step, "the garbage to drop the connection")
    assert "unknown command byte 255" in warnings[0]
    assert session.slots["sky:speed"].track(0.0) == 3.0  # the editor's last keys stay
    until(editor.accept, player.step, "a reconnection after garbage")
    until(lambda: len(editor.requests()[0]) == len(NAMES), player.step, "fresh track requests")
    editor.conn.close()  # the editor quits
    until(lambda: any("went away" in line for line in lines), player.step, "the quit")
    until(editor.accept, player.step, "a reconnection after a restart")
    until(lambda: sum(line.startswith("rocket: connected") for line in lines) == 3, player.step, "the greeting")
    player.close()


def test_a_wrong_greeting_is_not_an_editor(editor):
    client = Client("127.0.0.1", editor.port)
    events = []
    until(lambda: editor.accept(greet=b"hello, world"), lambda: events.extend(client.poll()), "the connection")
    until(lambda: any(isinstance(e, Disconnected) for e in events), lambda: events.extend(client.poll()), "refusal")
    assert not any(isinstance(e, Connected) for e in events)
    assert "not a Rocket editor" in next(e for e in events if isinstance(e, Disconnected)).reason
    client.close()


def test_rows_past_the_end_clamp_without_fighting_the_cursor(script, editor):
    player, _, _, _ = live_player(script, editor.port)
    connect(player, editor)
    reported = len(editor.requests()[1])
    editor.send(set_row(500))  # the demo has 64 rows
    until(lambda: player.t > 7.9, player.step, "the clamped seek")
    for _ in range(5):
        player.step()
    assert editor.requests()[1][reported:] == []  # no SET_ROW echoed back over the editor's cursor
    player.close()


def test_extra_tracks_are_asked_for_after_the_parameters(tmp_path, editor):
    path = tmp_path / "demo.yaml"
    path.write_text(SCRIPT.replace("sync: demo.rocket", "sync: {file: demo.rocket, tracks: ['fx:flash', 'cam']}"))
    player, _, _, _ = live_player(path, editor.port)
    until(editor.accept, player.step, "the player to connect")
    until(lambda: len(editor.requests()[0]) == len(NAMES) + 2, player.step, "the track requests")
    assert editor.requests()[0] == NAMES + ["fx:flash", "cam"]
    player.close()


def test_a_bad_rocket_address_is_a_usage_error(script):
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "demokit", "play", str(script), "--rocket", "localhost:99999"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2 and "--rocket localhost:99999: port '99999'" in done.stderr
    assert "Traceback" not in done.stderr


def test_tracks_added_by_a_reload_are_asked_for_once(script, editor):
    player, session, lines, _ = live_player(script, editor.port)
    connect(player, editor)
    text = script.read_text().replace(
        "bottom: 0.6}}", "bottom: 0.6}}\n  - {effect: plasma, name: sea, start: 0, end: 1:0}"
    )
    script.write_text(text)
    player.reload()
    until(lambda: len(editor.requests()[0]) == len(NAMES) + 3, player.step, "the new clip's tracks")
    assert editor.requests()[0][len(NAMES) :] == ["sea:speed", "sea:scale", "sea:shift"]
    assert session.slots["sea:speed"].track is None
    player.close()


def test_a_save_without_a_sync_file_says_how_to_keep_the_keys(tmp_path, editor):
    path = tmp_path / "demo.yaml"
    path.write_text(SCRIPT.replace("sync: demo.rocket\n", ""))
    player, _, _, warnings = live_player(path, editor.port)
    connect(player, editor)
    editor.send(set_key(0, 0, 2.0, 1) + SAVE)
    until(lambda: warnings, player.step, "the warning")
    assert "no 'sync:' file" in warnings[0] and list(tmp_path.iterdir()) == [path]
    player.close()
