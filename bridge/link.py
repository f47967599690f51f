"""MAVLink connections for the bridge: connection strings, signing keys, the tlog.

A link reads a bounded amount per call (READ_PACKETS packets or READ_WALL of wall time,
whichever ends first), so that one link flooded with traffic, junk or unsigned input
cannot starve the others in the bridge's single loop: what it leaves waits in the socket
for the next read, and what overflows the socket is dropped by the kernel. Everything
it drops itself is counted by kind (`dropped`), as are the reads it had to cut short.

Once bound to a system id and to the component of its autopilot (the one whose
HEARTBEAT answered the pre-flight), a link passes only that component's messages:
another component of the same system (a companion computer, a gimbal) is noted in
`components`, never taken for the vehicle.
"""

from __future__ import annotations

import hashlib
import math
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
READ_PACKETS = 64    # packets parsed per read at most (a quiet link has a few; a 0.3 s host pause, 30)
READ_WALL = 0.004    # wall seconds a read may take at most (a flooded link fills its share, then waits)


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
    if m.group(2).startswith("["):  # pymavlink splits HOST:PORT at every colon
        raise BridgeInputError(f"{url!r}: an IPv6 host, which pymavlink's udp and tcp links cannot open "
                               "(give an IPv4 address or a host name)")
    return url


def check_address(url: str) -> None:
    """That a checked connection string can be opened: its host resolves and, for one that
    listens (udpin:, tcpin:), this host has the address (a probe socket is bound and closed
    again). LinkLost says why not (what pymavlink would raise, leaving its socket open)."""
    scheme, host, port = URL_PATTERN.match(url).groups()
    kind = socket.SOCK_DGRAM if scheme.startswith("udp") else socket.SOCK_STREAM
    listens = scheme in ("udpin", "tcpin")
    try:
        family, _, _, _, address = socket.getaddrinfo(host.strip("[]"), int(port), type=kind)[0]
        if listens:
            with socket.socket(family, kind) as probe:
                probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                probe.bind(address)
    except OSError as exc:
        raise LinkLost(f"cannot {'listen' if listens else 'send'} there ({reason(exc)})") from None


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


def is_autopilot(heartbeat) -> bool:
    """Whether a HEARTBEAT is an autopilot's: a ground station, a companion computer or a
    gimbal sends MAV_AUTOPILOT_INVALID."""
    return heartbeat.autopilot != mavlink.MAV_AUTOPILOT_INVALID


class TLog:
    """All traffic in pymavlink's tlog format: an 8-byte big-endian microsecond
    timestamp before each raw packet (what mavlogdump.py reads).

    Writing never raises: the first error (a full disk) closes the file, keeps the reason
    in `error` and tells `on_error` once, and nothing more is recorded. The tlog is a
    record: it must never be what stops the vehicles being commanded."""

    def __init__(self, path: str | Path, on_error=None):
        self.path, self.on_error, self.error = Path(path), on_error, None
        try:
            self.file = open(self.path, "wb")
        except OSError as exc:
            raise BridgeInputError(f"--tlog {self.path}: cannot write it ({reason(exc)})") from None

    def write(self, packet: bytes) -> None:
        if self.file is not None:
            try:
                self.file.write(struct.pack(">Q", int(time.time() * 1e6)) + bytes(packet))
            except OSError as exc:
                self._stop(exc, "nothing more is recorded there")

    def _stop(self, exc: OSError | None, what: str) -> None:
        file, self.file = self.file, None
        try:
            file.close()
        except OSError as late:  # the buffered end could not be written either
            exc = exc or late
        if exc is not None:
            self.error = reason(exc)
            if self.on_error is not None:
                self.on_error(f"warning: --tlog {self.path}: {self.error}: {what}")

    def close(self) -> None:
        if self.file is not None:
            self._stop(None, "its last packets are missing")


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
    are dropped and nothing is received. Opening it raises LinkLost when it cannot be
    opened at all (an address no interface has, a tcp: vehicle that never answers)."""

    def __init__(self, url: str, source_system: int = 255, signing_key: bytes | None = None, tlog: TLog | None = None,
                 sysid: int | None = None, connect_timeout: float = 0.0):
        self.url = check_url(url)
        self.sysid = sysid
        self.tlog = tlog
        self.component: int | None = None  # the autopilot's, once the pre-flight has heard it
        self.lost: str | None = None
        self.others: set[int] = set()
        self.components: dict[int, str] = {}  # other components of its system heard: MAV_TYPE name
        self.dropped = {"bad_data": 0, "other_systems": 0, "other_components": 0}
        self.cut_short = 0  # reads that stopped at READ_PACKETS or READ_WALL with input still waiting
        self.heard = -math.inf  # wall time (time.monotonic) of the last message taken from its vehicle
        self.conn = None
        self.conn = self._open(source_system, connect_timeout)
        self.mav = self.conn.mav
        if signing_key is not None:  # sign everything; drop unsigned or wrongly signed input
            self.conn.setup_signing(signing_key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)

    def _open(self, source_system: int, connect_timeout: float):
        """The pymavlink connection; a refused tcp: one is tried again every CONNECT_RETRY
        for `connect_timeout` wall seconds (a SITL that is still starting), then LinkLost."""
        if not self.url.startswith("tcp:"):
            try:
                return mavutil.mavlink_connection(self.url, source_system=source_system, source_component=190,
                                                  dialect="ardupilotmega")
            except OSError as exc:  # an address that no interface has, a name that does not resolve
                verb = "listen" if self.url.startswith("udpin:") else "send"
                raise LinkLost(f"cannot {verb} there ({reason(exc)})") from None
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

    def read(self, packets: int = READ_PACKETS, wall: float = READ_WALL, first: bool = False) -> list:
        """The messages waiting from this link's vehicle (only the first, with `first`),
        parsing at most `packets` packets and for at most `wall` seconds."""
        out = []
        deadline = time.monotonic() + wall
        for _ in range(packets):
            if self.lost is not None:
                return out
            try:
                msg = self.conn.recv_match(blocking=False)
            except OSError as exc:
                self._lose(exc)
                return out
            if msg is None:
                return out
            msg = self._take(msg)
            if msg is not None:
                out.append(msg)
                if first:
                    return out
            if time.monotonic() > deadline:
                break
        self.cut_short += 1
        return out

    def socket(self):
        """The connection's socket, for select(); None when it has none (closed)."""
        return getattr(self.conn, "port", None) if self.conn is not None else None

    def buffered(self) -> bool:
        """Whether bytes already received wait in pymavlink's parser: a read cut short
        leaves them there, and no select() on the socket shows them."""
        return self.conn is not None and self.conn.mav.buf_len() > 0

    def recv(self):
        """The next message from this link's vehicle, or None (read's bounds apply)."""
        got = self.read(first=True)
        return got[0] if got else None

    def _take(self, msg):
        """The message if it is this link's vehicle's (the tlog gets whatever decoded)."""
        kind = msg.get_type()
        if kind == "BAD_DATA":  # not MAVLink, a bad checksum, or unsigned or wrongly signed with signing
            self.dropped["bad_data"] += 1
            return None
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())
        if self.sysid is None:
            return msg if kind == "HEARTBEAT" else None  # whose it is decides which system this link flies
        if msg.get_srcSystem() != self.sysid:  # a system this link does not fly
            if kind == "HEARTBEAT" and is_autopilot(msg):
                self.others.add(msg.get_srcSystem())
            self.dropped["other_systems"] += 1
            return None
        component = msg.get_srcComponent()
        if self.component is not None and component != self.component:
            if kind == "HEARTBEAT" and component not in self.components:
                entry = mavlink.enums["MAV_TYPE"].get(msg.type)
                self.components[component] = entry.name if entry else f"MAV_TYPE {msg.type}"
            self.dropped["other_components"] += 1
            return None
        self.heard = time.monotonic()
        return msg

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
