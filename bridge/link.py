"""MAVLink connections for the bridge: connection strings, signing keys, the tlog."""

from __future__ import annotations

import hashlib
import re
import struct
import time
from pathlib import Path

from pymavlink import mavutil  # the package's __init__ has asked for MAVLink 2

from stringnet.inputs import read_input

URL_PATTERN = re.compile(r"^(udpin|udpout|tcp):([A-Za-z0-9_.\-]+|\[[0-9a-fA-F:]+\]):(\d{1,5})$")


class BridgeInputError(ValueError):
    """Bad input to the bridge: one line, exit status 2, before anything arms."""


def check_url(url: str) -> str:
    """A pymavlink connection string the bridge accepts: udpin:, udpout: or tcp: HOST:PORT."""
    m = URL_PATTERN.match(url)
    if not m or not 0 < int(m.group(3)) < 65536:
        raise BridgeInputError(f"{url!r}: not a connection string (udpin:HOST:PORT, udpout:HOST:PORT or tcp:HOST:PORT)")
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


class Link:
    """One vehicle's connection. Incoming messages from other systems, and (with signing)
    unsigned or wrongly signed ones, are dropped; everything is mirrored to the tlog."""

    def __init__(self, url: str, source_system: int = 255, signing_key: bytes | None = None, tlog: TLog | None = None,
                 sysid: int | None = None):
        self.url = check_url(url)
        self.sysid = sysid
        self.tlog = tlog
        self.conn = mavutil.mavlink_connection(url, source_system=source_system, source_component=190,
                                               dialect="ardupilotmega", autoreconnect=True)
        self.mav = self.conn.mav
        if signing_key is not None:  # sign everything; drop unsigned or wrongly signed input
            self.conn.setup_signing(signing_key, sign_outgoing=True, allow_unsigned_callback=lambda mav, msg_id: False)

    def send(self, msg) -> None:
        self.mav.send(msg)
        if self.tlog is not None:
            self.tlog.write(msg.get_msgbuf())

    def recv(self):
        """The next message from this link's vehicle, or None."""
        while True:
            msg = self.conn.recv_match(blocking=False)
            if msg is None:
                return None
            if msg.get_type() == "BAD_DATA":
                continue
            if self.tlog is not None:
                self.tlog.write(msg.get_msgbuf())
            if self.sysid is not None and msg.get_srcSystem() != self.sysid:
                continue  # a system this link does not fly
            return msg

    def close(self) -> None:
        try:
            self.conn.close()
        except OSError:
            pass
