"""MAVLink connections for the bridge: connection strings, signing keys, the tlog."""

from __future__ import annotations

import hashlib
import re
import socket
import struct
import time
from pathlib import Path

from pymavlink import mavutil  # the package's __init__ has asked for MAVLink 2
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from stringnet.inputs import read_input

URL_PATTERN = re.compile(r"^(udpin|udpout|tcpin|tcp):([A-Za-z0-9_.\-]+|\[[0-9a-fA-F:]+\]):(\d{1,5})$")
BRIDGE_SCHEMES = ("udpin", "udpout", "tcp")
CONNECT_RETRY = 0.1  # wall seconds between attempts to open a tcp: link that is refused


class BridgeInputError(ValueError):
    """Bad input to the bridge: one line, exit status 2, before anything arms."""


class LinkLost(ConnectionError):
    """A connection closed or reset by the other end, or refused: the vehicle is gone."""


def check_url(url: str, schemes: tuple[str, ...] = BRIDGE_SCHEMES) -> str:
    """A pymavlink connection string of one of `schemes` (the bridge's: udpin:, udpout:
    or tcp: HOST:PORT)."""
    m = URL_PATTERN.match(url)
    if not m or m.group(1) not in schemes or not 0 < int(m.group(3)) < 65536:
        forms = ", ".join(f"{scheme}:HOST:PORT" for scheme in schemes)
        raise BridgeInputError(f"{url!r}: not a connection string ({forms})")
    return url


def is_loopback(url: str) -> bool:
    """Whether a checked connection string stays on this host (127.0.0.0/8, ::1, localhost)."""
    host = URL_PATTERN.match(url).group(2).strip("[]")
    return host == "localhost" or host == "::1" or host.startswith("127.")


def unsigned_warning(urls: list[str], signed: bool) -> str | None:
    """One warning for links that leave this host without MAVLink 2 signing: any host that
    reaches such a port can steer the vehicle (as with ArduPilot itself)."""
    exposed = [u for u in urls if not is_loopback(u)]
    if signed or not exposed:
        return None
    return (f"warning: unsigned MAVLink on {', '.join(exposed)}: any host that reaches these ports can steer the "
            "vehicles; sign with --signing-key")


def read_signing_key(path: str | Path) -> bytes:
    """The 32-byte MAVLink 2 signing key in FILE: 32 raw bytes, 64 hexadecimal characters,
    or any other text, a passphrase hashed with SHA-256 (as MAVProxy's `signing setup` does)."""
    try:
        data = read_input(path, BridgeInputError, limit=1 << 20)  # a regular file: not /dev/zero or a FIFO
    except BridgeInputError as exc:
        raise BridgeInputError(f"--signing-key {exc}") from None
    if len(data) == 32:
        return data
    text = data.decode("utf-8", errors="replace").strip()
    if not text:
        raise BridgeInputError(f"--signing-key {path}: the file is empty")
    if re.fullmatch(r"[0-9a-fA-F]{64}", text):
        return bytes.fromhex(text)
    return hashlib.sha256(text.encode()).digest()


class TLog:
    """All traffic in pymavlink's tlog format: an 8-byte big-endian microsecond
    timestamp before each raw packet (what mavlogdump.py reads)."""

    def __init__(self, path: str | Path):
        self.file = open(path, "wb")

    def write(self, packet: bytes) -> None:
        self.file.write(struct.pack(">Q", int(time.time() * 1e6)) + bytes(packet))

    def close(self) -> None:
        self.file.close()


class TcpClient(mavutil.mavtcp):
    """pymavlink's tcp: client without its reconnect. Reconnecting blocks for seconds, and
    in the bridge's one control loop that starves every other vehicle: here an end of
    stream or a reset raises LinkLost instead, and close() works in any state. Connecting
    is one attempt of at most `connect_timeout` (pymavlink's has no limit on a host that
    does not answer)."""

    def __init__(self, address: str, connect_timeout: float, source_system: int, source_component: int):
        self.connect_timeout = connect_timeout
        super().__init__(address, source_system=source_system, source_component=source_component)

    def do_connect(self):
        self.port = socket.create_connection(self.destination_addr, timeout=self.connect_timeout)
        self.port.setblocking(False)
        self.port.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def handle_eof(self):
        raise LinkLost("connection closed by the vehicle")

    def handle_disconnect(self):
        raise LinkLost("connection reset")

    def reconnect(self):  # pymavlink calls it when the socket is gone
        raise LinkLost("not connected")

    def close(self):
        port, self.port = self.port, None
        if port is not None:
            port.close()


def reason(exc: OSError) -> str:
    """What happened to a connection, in words: 'connection refused', 'broken pipe', ..."""
    return exc.strerror.lower() if exc.strerror else str(exc)


class Link:
    """One vehicle's connection. Once bound to a system id (given, or adopted from the first
    HEARTBEAT), messages from other systems are dropped (HEARTBEATs from other autopilots are
    counted in `others`); before that, only HEARTBEATs pass. With signing, unsigned or wrongly
    signed input is dropped. Everything is mirrored to the tlog.

    Sending and receiving never block and never raise: a connection that fails (closed,
    reset, any socket error) makes the link lost, `lost` says why, and from then on sends
    are dropped and nothing is received."""

    def __init__(self, url: str, source_system: int = 255, signing_key: bytes | None = None, tlog: TLog | None = None,
                 sysid: int | None = None, connect_timeout: float = 0.0):
        self.url = check_url(url)
        self.sysid = sysid
        self.tlog = tlog
        self.lost: str | None = None
        self.others: set[int] = set()
        self.conn = None
        self.conn = self._open(source_system, connect_timeout)
        self.mav = self.conn.mav
        if signing_key is not None:  # sign everything; drop unsigned or wrongly signed input
            self.conn.setup_signing(signing_key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)

    def _open(self, source_system: int, connect_timeout: float):
        """The pymavlink connection; a refused tcp: one is tried again every CONNECT_RETRY
        for `connect_timeout` wall seconds (a SITL that is still starting), then LinkLost."""
        if not self.url.startswith("tcp:"):
            return mavutil.mavlink_connection(self.url, source_system=source_system, source_component=190,
                                              dialect="ardupilotmega")
        mavutil.set_dialect("ardupilotmega")
        deadline = time.monotonic() + connect_timeout
        while True:
            try:
                return TcpClient(self.url[4:], max(deadline - time.monotonic(), CONNECT_RETRY), source_system, 190)
            except OSError as exc:
                if time.monotonic() >= deadline:
                    raise LinkLost(f"{reason(exc)} (for {connect_timeout:g} s)") from None
                time.sleep(CONNECT_RETRY)

    def _lose(self, exc: OSError) -> None:
        self.lost = self.lost or reason(exc)

    def send(self, msg) -> None:
        if self.lost is not None:
            return
        try:
            self.mav.send(msg)
        except OSError as exc:
            self._lose(exc)
            return
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())

    def recv(self):
        """The next message from this link's vehicle, or None."""
        while self.lost is None:
            try:
                msg = self.conn.recv_match(blocking=False)
            except OSError as exc:
                self._lose(exc)
                return None
            if msg is None:
                return None
            if msg.get_type() == "BAD_DATA":
                continue
            if self.tlog is not None:
                self.tlog.write(msg.get_msgbuf())
            if self.sysid is None:
                if msg.get_type() == "HEARTBEAT":
                    return msg  # whose it is decides which system this link flies
                continue
            if msg.get_srcSystem() != self.sysid:  # a system this link does not fly
                if msg.get_type() == "HEARTBEAT" and msg.type != mavlink.MAV_TYPE_GCS:
                    self.others.add(msg.get_srcSystem())
                continue
            return msg
        return None

    def loss(self) -> tuple[int, int]:
        """(lost, received): packets from the other end, as the gaps in their MAVLink sequence
        numbers count them (pymavlink's per-connection counters)."""
        conn = self.conn
        return (conn.mav_loss, conn.mav_count) if conn is not None else (0, 0)

    def close(self) -> None:
        """Never raises: the link may be lost, half-open, never connected or closed already."""
        conn, self.conn = self.conn, None
        self.lost = self.lost or "closed"
        if conn is not None:
            try:
                conn.close()
            except OSError:
                pass
