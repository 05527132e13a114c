"""GNU Rocket's wire protocol: big-endian messages on TCP port 1338.

The demo greets with ``hello, synctracker!`` and the editor answers ``hello, demo!``.
The demo asks for tracks by name (GET_TRACK) and reports its row (SET_ROW); the editor
sends keys (SET_KEY, DELETE_KEY, with the track's index in the order it was asked for),
rows, pause and save. TCP may split or join messages anywhere, so :class:`Decoder`
keeps the incomplete tail of what it was fed until the rest arrives.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

PORT = 1338
CLIENT_GREET = b"hello, synctracker!"
SERVER_GREET = b"hello, demo!"

SET_KEY, DELETE_KEY, GET_TRACK, SET_ROW, PAUSE, SAVE_TRACKS = range(6)
#: Interpolation types as numbered on the wire and in .rocket files.
KEY_TYPES = ("step", "linear", "smooth", "ramp")


class ProtocolError(Exception):
    """The editor sent bytes that are not a message: the stream cannot be trusted any more."""


@dataclass(frozen=True)
class SetKey:
    track: int
    row: int
    value: float
    type: int


@dataclass(frozen=True)
class DeleteKey:
    track: int
    row: int


@dataclass(frozen=True)
class SetRow:
    row: int


@dataclass(frozen=True)
class Pause:
    paused: bool


@dataclass(frozen=True)
class SaveTracks:
    pass


Message = SetKey | DeleteKey | SetRow | Pause | SaveTracks

# Editor → demo: the command byte, then a body of fixed size read by struct.
_BODIES = {
    SET_KEY: struct.Struct(">IIfB"),
    DELETE_KEY: struct.Struct(">II"),
    SET_ROW: struct.Struct(">I"),
    PAUSE: struct.Struct(">B"),
    SAVE_TRACKS: struct.Struct(">"),
}


def _message(command: int, fields: tuple) -> Message:
    if command == SET_KEY:
        return SetKey(*fields)
    if command == DELETE_KEY:
        return DeleteKey(*fields)
    if command == SET_ROW:
        return SetRow(*fields)
    if command == PAUSE:
        return Pause(bool(fields[0]))
    return SaveTracks()


class Decoder:
    """Editor messages from a byte stream fed in arbitrary pieces."""

    def __init__(self) -> None:
        self._buffer = bytearray()

    def feed(self, data: bytes) -> list[Message]:
        """The complete messages so far; an incomplete one waits for more bytes.

        Raises :class:`ProtocolError` on a byte that starts no known message (the
        messages decoded before it are lost with the stream: the caller reconnects).
        """
        buf = self._buffer
        buf += data
        out: list[Message] = []
        pos = 0
        while pos < len(buf):
            command = buf[pos]
            body = _BODIES.get(command)
            if body is None:
                del buf[:]
                raise ProtocolError(f"unknown command byte {command} after {len(out)} messages")
            if pos + 1 + body.size > len(buf):
                break
            out.append(_message(command, body.unpack_from(buf, pos + 1)))
            pos += 1 + body.size
        del buf[:pos]
        return out

    @property
    def pending(self) -> int:
        """Bytes of an incomplete message waiting for the rest."""
        return len(self._buffer)


def get_track(name: str) -> bytes:
    """GET_TRACK: ask the editor for a track (it answers with the keys it holds)."""
    data = name.encode("utf-8")
    return struct.pack(">BI", GET_TRACK, len(data)) + data


def set_row(row: int) -> bytes:
    """SET_ROW: the demo's current row, so the editor's cursor follows."""
    return struct.pack(">BI", SET_ROW, row)
