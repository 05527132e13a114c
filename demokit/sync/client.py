"""A connection to the Rocket editor that never blocks and reconnects by itself.

:meth:`Client.poll` is called once per frame: it advances the connection (connect,
greet, read, write) using only non-blocking socket calls and returns what happened since
the last call: :class:`Connected`, :class:`Disconnected`, and the editor's messages.
After a failure it waits before the next attempt, doubling the wait up to a ceiling, so
a missing editor costs one failed ``connect`` every few seconds.
"""

from __future__ import annotations

import errno
import select
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass

from demokit.sync import protocol

#: Seconds before the first retry, and the longest wait between retries.
RETRY_FIRST, RETRY_MAX = 0.25, 2.0
#: Seconds an open connection may take to answer the greeting.
GREET_TIMEOUT = 2.0
#: Bytes read per poll at most (a frame never waits on a flood), and unsent bytes allowed.
READ_LIMIT = 1 << 20
SEND_LIMIT = 1 << 20


@dataclass(frozen=True)
class Connected:
    address: str


@dataclass(frozen=True)
class Disconnected:
    reason: str
    #: True when no connection was open (the attempt itself failed).
    attempt: bool = False
    #: True when the other end sent bytes that are not Rocket's protocol.
    malformed: bool = False


Event = Connected | Disconnected | protocol.Message


def parse_address(text: str | None) -> tuple[str, int]:
    """``HOST:PORT``, ``HOST`` or ``:PORT`` (defaults localhost and 1338); ValueError otherwise."""
    host, _, port = (text or "").rpartition(":") if ":" in (text or "") else (text or "", "", "")
    if port and not (port.isdigit() and 0 < int(port) < 65536):
        raise ValueError(f"port {port!r}: expected a number from 1 to 65535")
    return host or "localhost", int(port) if port else protocol.PORT


class Client:
    """The demo's end of a Rocket connection (see the module docstring)."""

    def __init__(self, host: str, port: int, now: Callable[[], float] = time.monotonic) -> None:
        self.address = f"{host}:{port}"
        self._target = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
        self.now = now
        self.connected = False
        self._sock: socket.socket | None = None
        self._greeting = b""
        self._sent_greeting = False
        self._decoder = protocol.Decoder()
        self._out = bytearray()
        self._retry_wait = RETRY_FIRST
        self._next_attempt = 0.0
        self._deadline = 0.0

    def send(self, data: bytes) -> None:
        """Queue bytes for the editor (dropped when not connected: they describe this session)."""
        if self.connected:
            self._out += data

    def poll(self) -> list[Event]:
        """Advance the connection without blocking; the events since the last poll."""
        events: list[Event] = []
        try:
            if self._sock is None and self.now() >= self._next_attempt:
                self._open()
            if self._sock is not None and not self.connected:
                self._handshake(events)
            if self.connected:
                self._read(events)
                self._write()
        except (OSError, protocol.ProtocolError) as e:
            events.append(self._fail(str(e) or type(e).__name__, isinstance(e, protocol.ProtocolError)))
        return events

    def close(self) -> None:
        if self._sock is not None:
            self._sock.close()
        self._sock, self.connected = None, False

    # -- steps ---------------------------------------------------------------------
    def _open(self) -> None:
        family, kind, proto, _, addr = self._target
        sock = socket.socket(family, kind, proto)
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock, self._greeting, self._decoder = sock, b"", protocol.Decoder()
        self._deadline = self.now() + GREET_TIMEOUT
        code = sock.connect_ex(addr)
        if code not in (0, errno.EINPROGRESS, errno.EWOULDBLOCK):
            raise OSError(code, f"cannot connect to {self.address}: {errno.errorcode.get(code, code)}")
        self._sent_greeting = False

    def _handshake(self, events: list[Event]) -> None:
        sock = self._sock
        assert sock is not None
        if not self._sent_greeting:
            if not select.select([], [sock], [], 0)[1]:
                self._check_deadline("the connection")
                return
            code = sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
            if code:
                raise OSError(code, f"cannot connect to {self.address}: {errno.errorcode.get(code, code)}")
            sock.send(protocol.CLIENT_GREET)  # 19 bytes always fit a fresh socket's buffer
            self._sent_greeting = True
        try:
            chunk = sock.recv(len(protocol.SERVER_GREET) - len(self._greeting))
        except BlockingIOError:
            self._check_deadline("the editor's greeting")
            return
        if not chunk:
            raise OSError(f"{self.address} closed the connection during the greeting")
        self._greeting += chunk
        if not protocol.SERVER_GREET.startswith(self._greeting):
            raise protocol.ProtocolError(f"{self.address} is not a Rocket editor (it greeted {self._greeting!r})")
        if self._greeting == protocol.SERVER_GREET:
            self.connected, self._out = True, bytearray()
            self._retry_wait = RETRY_FIRST
            events.append(Connected(self.address))

    def _check_deadline(self, what: str) -> None:
        if self.now() > self._deadline:
            raise OSError(f"{what} timed out after {GREET_TIMEOUT:g} s")

    def _read(self, events: list[Event]) -> None:
        sock = self._sock
        assert sock is not None
        total = 0
        while total < READ_LIMIT:
            try:
                chunk = sock.recv(65536)
            except BlockingIOError:
                return
            if not chunk:
                raise OSError("the editor closed the connection")
            total += len(chunk)
            events.extend(self._decoder.feed(chunk))

    def _write(self) -> None:
        if not self._out:
            return
        assert self._sock is not None
        try:
            sent = self._sock.send(self._out)
        except BlockingIOError:
            sent = 0
        del self._out[:sent]
        if len(self._out) > SEND_LIMIT:
            raise OSError("the editor stopped reading")

    def _fail(self, reason: str, malformed: bool) -> Disconnected:
        was_connected = self.connected
        self.close()
        self._next_attempt = self.now() + self._retry_wait
        self._retry_wait = min(self._retry_wait * 2, RETRY_MAX)
        return Disconnected(reason, attempt=not was_connected, malformed=malformed)
