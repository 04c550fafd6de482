"""The link between operator and robot (seed 000: "low-bandwidth, high latency, and intermittent communications").

A simulated, lossy, delayed channel in both directions — each packet is delayed by `latency` ± `jitter`
(uniform) and lost with probability `drop`, or always during an outage — with a small reliable protocol on
top, so the operator's history arrives complete, in order and without duplicates once the link comes back:

- every message gets a sequence number per direction and is kept until acknowledged; acknowledgements are
  cumulative (``a``: the highest sequence number received in order) and ride on every packet;
- an unacknowledged message is sent again when its timer runs out (`rto`, doubled on every retry up to
  `MAX_RTO`); the receiver delivers in order, buffers what comes early and drops what it has already delivered;
- both ends send a heartbeat (a bare acknowledgement) every `HEARTBEAT` seconds, so each can tell whether the
  link is up: it is *down* when nothing has arrived for `LINK_TIMEOUT` seconds.

Messages are JSON values — the operator's command texts one way, the session's events the other (whose reports
are sentences in the controlled language) — sent as compact JSON: ``{"s": 7, "a": 3, "m": "pick up the
block"}``. The link runs on
the caller's clock (`advance(now)`), so tests simulate hours of latency without sleeping, and the robot keeps
executing whatever the link does: only messages wait.
"""
from __future__ import annotations

import heapq
import json
import random
from dataclasses import dataclass, field
from typing import Callable, NamedTuple

HEARTBEAT = 0.25
"""Seconds between heartbeats of an end that has nothing else to send."""

LINK_TIMEOUT = 1.0
"""Seconds without any packet from the other end after which the link is shown down (plus the round trip the
settings promise)."""

MAX_RTO = 4.0
"""Longest wait (s) before a message is sent again: backing off further would leave a recovered link idle."""


class LinkSettings(NamedTuple):
    """Latency and jitter in seconds, drop probability, random seed, and outages ((start, end) in seconds)."""

    latency: float = 0.0
    jitter: float = 0.0
    drop: float = 0.0
    seed: int = 0
    outages: tuple[tuple[float, float], ...] = ()

    @property
    def rto(self) -> float:
        """First retransmission timeout: a round trip at the worst jitter, and some slack."""
        return 2 * (self.latency + self.jitter) + 0.1

    def down_at(self, t: float) -> bool:
        return any(a <= t < b for a, b in self.outages)


class _Packet(NamedTuple):
    arrive: float
    order: int
    to: str
    wire: str


@dataclass(eq=False)
class Endpoint:
    """One end of the link: its sender (unacknowledged messages and their timers) and its receiver."""

    name: str
    deliver: Callable[[object], None]
    next_seq: int = 1
    unacked: dict = field(default_factory=dict)          # seq → [message, due time, current timeout]
    expected: int = 1
    early: dict = field(default_factory=dict)            # seq → message that arrived before its turn
    last_heard: float = 0.0
    last_sent: float = -1e9
    owe_ack: bool = False
    sent_bytes: int = 0
    sent_packets: int = 0


class Link:
    """The simulated link between an ``operator`` end and a ``robot`` end (see the module docstring)."""

    def __init__(self, settings: LinkSettings, to_robot: Callable[[object], None],
                 to_operator: Callable[[object], None]):
        self.settings = settings
        self._random = random.Random(settings.seed)
        self.ends = {"operator": Endpoint("operator", to_operator), "robot": Endpoint("robot", to_robot)}
        self._flight: list[_Packet] = []
        self._order = 0
        self.now = 0.0

    def send(self, end: str, message: object) -> int:
        """Queue a message at `end` ("operator" or "robot"); it is sent now and again until acknowledged.
        Returns the size in bytes of one transmission of it."""
        e = self.ends[end]
        seq = e.next_seq
        e.next_seq += 1
        e.unacked[seq] = [message, self.now, self.settings.rto]
        return len(self._transmit(e, seq, message).encode("utf-8"))

    def _other(self, e: Endpoint) -> Endpoint:
        return self.ends["robot" if e.name == "operator" else "operator"]

    def _transmit(self, e: Endpoint, seq: int | None, message: object) -> str:
        packet: dict = {"a": e.expected - 1}
        if seq is not None:
            packet = {"s": seq, "a": e.expected - 1, "m": message}
            slot = e.unacked[seq]
            slot[1] = self.now + slot[2]
            slot[2] = min(MAX_RTO, slot[2] * 2)
        wire = json.dumps(packet, ensure_ascii=False, separators=(",", ":"))
        e.sent_bytes += len(wire.encode("utf-8"))
        e.sent_packets += 1
        e.last_sent = self.now
        e.owe_ack = False
        s = self.settings
        if s.down_at(self.now) or self._random.random() < s.drop:
            return wire
        delay = max(0.0, s.latency + (self._random.uniform(-s.jitter, s.jitter) if s.jitter else 0.0))
        if s.down_at(self.now + delay):
            return wire
        self._order += 1
        heapq.heappush(self._flight, _Packet(self.now + delay, self._order, self._other(e).name, wire))
        return wire

    def advance(self, now: float) -> None:
        """Move the link's clock to `now`: deliver what has arrived, resend what timed out, send heartbeats."""
        self.now = max(self.now, now)
        while self._flight and self._flight[0].arrive <= self.now:
            packet = heapq.heappop(self._flight)
            self._arrive(self.ends[packet.to], packet.wire)
        for e in self.ends.values():
            for seq, (message, due, _) in sorted(e.unacked.items()):
                if due <= self.now:
                    self._transmit(e, seq, message)
            if e.owe_ack or self.now - e.last_sent >= HEARTBEAT:
                self._transmit(e, None, None)

    def _arrive(self, e: Endpoint, wire: str) -> None:
        packet = json.loads(wire)
        e.last_heard = self.now
        for seq in [s for s in e.unacked if s <= packet["a"]]:     # the other end has these of ours
            del e.unacked[seq]
        seq = packet.get("s")
        if seq is None:
            return
        e.owe_ack = True
        if seq >= e.expected:
            e.early[seq] = packet["m"]
        while e.expected in e.early:
            e.deliver(e.early.pop(e.expected))
            e.expected += 1

    # ------------------------------------------------------------------------------------------ state

    def up(self, end: str) -> bool:
        """Whether `end` has heard from the other end recently enough to call the link up."""
        s = self.settings
        return self.now - self.ends[end].last_heard <= LINK_TIMEOUT + 2 * (s.latency + s.jitter)

    @property
    def quiet(self) -> bool:
        """Every message sent has been acknowledged (and so delivered)."""
        return not any(e.unacked for e in self.ends.values())

    def unacked(self, end: str) -> int:
        return len(self.ends[end].unacked)

    def stats(self) -> dict:
        """Messages, packets and bytes sent by each end so far."""
        return {name: {"messages": e.next_seq - 1, "packets": e.sent_packets, "bytes": e.sent_bytes}
                for name, e in self.ends.items()}
