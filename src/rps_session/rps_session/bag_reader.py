"""Reading a session bag as far as it is valid.

A bag closed cleanly is read with rosbags.  A bag cut short (recorder killed with SIGKILL,
disk full) has no metadata.yaml and an MCAP file without its summary: its records are then
streamed with the ``mcap`` library up to the first damaged one, and the caller is told.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_typestore


class BagReadError(ValueError):
    """Not a bag, or nothing in it can be read; the message says why."""


WALL_CLOCK_S = 1e8  # s: a first message later than this (1973) is on wall-clock time, not simulated


@dataclass
class BagContents:
    """Decoded messages of the wanted topics, and what was wrong with the bag."""

    messages: dict[str, list[tuple[float, object]]]  # topic -> [(t s, message)]
    problems: list[str] = field(default_factory=list)
    complete: bool = True
    t0: float = 0.0  # s subtracted from every time: the first message's, for a wall-clock bag

    def __post_init__(self) -> None:
        """A live session runs on wall-clock time (ROS time since 1970), a simulated one from 0:
        a wall-clock bag's times are made to count from its first message, as a simulated one's do."""
        first = min((m[0][0] for m in self.messages.values() if m), default=0.0)
        if first > WALL_CLOCK_S:
            self.t0 = first
            self.messages = {t: [(s - first, m) for s, m in ms] for t, ms in self.messages.items()}

    def values(self, topic: str) -> list[tuple[float, object]]:
        """(t, ``data``) of each message on ``topic``; multi-array data as float arrays."""

        def value(d: object) -> object:
            return np.asarray(d, dtype=float) if hasattr(d, "__len__") and not isinstance(d, str) else d

        return [(t, value(m.data)) for t, m in self.messages[topic]]


def _mcap_file(bag: Path) -> Path:
    if bag.is_file() and bag.suffix == ".mcap":
        return bag
    files = sorted(bag.glob("*.mcap")) if bag.is_dir() else []
    if not files:
        raise BagReadError(f"{bag}: not a rosbag2 directory (no metadata.yaml, no .mcap file)")
    return files[0]


def read_bag(bag: str | Path, topics: Iterable[str], progress: Callable[[int], None] | None = None) -> BagContents:
    """The messages of ``topics`` in ``bag`` (a rosbag2 directory or an .mcap file)."""
    bag = Path(bag)
    wanted = set(topics)
    store = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, list] = {t: [] for t in wanted}
    if not bag.exists():
        raise BagReadError(f"{bag}: no such file or directory")
    if bag.is_dir() and (bag / "metadata.yaml").is_file():
        from rosbags.rosbag2 import Reader

        try:
            with Reader(bag) as reader:
                conns = [c for c in reader.connections if c.topic in wanted]
                for i, (conn, stamp, raw) in enumerate(reader.messages(connections=conns)):
                    out[conn.topic].append((stamp * 1e-9, store.deserialize_cdr(raw, conn.msgtype)))
                    if progress and i % 1000 == 0:
                        progress(1000)
            return BagContents(out)
        except Exception as exc:  # noqa: BLE001 - fall back to streaming the MCAP records
            problems = [f"rosbags could not read the bag ({type(exc).__name__}: {exc}); read the MCAP records instead"]
            out = {t: [] for t in wanted}
    else:
        problems = ["no metadata.yaml: the recording did not end cleanly; read the MCAP records as far as they go"]
    return _stream_mcap(_mcap_file(bag), wanted, store, out, problems, progress)


def _stream_mcap(path: Path, wanted: set[str], store, out: dict, problems: list[str], progress) -> BagContents:
    raw = _stream_raw(path, problems)
    for i, m in enumerate(raw):
        if m.topic in wanted:
            out[m.topic].append((m.t, store.deserialize_cdr(m.data, m.msgtype)))
        if progress and i % 1000 == 999:
            progress(1000)
    return BagContents(out, problems, complete=not any("damaged record" in p for p in problems))


@dataclass
class RawMessage:
    """One stored message, serialized as recorded."""

    t: float  # s (recording time)
    topic: str
    msgtype: str
    data: bytes


def read_raw(bag: str | Path) -> tuple[list[RawMessage], list[str]]:
    """Every message of ``bag`` serialized, in time order, and the problems found (see read_bag)."""
    bag = Path(bag)
    if not bag.exists():
        raise BagReadError(f"{bag}: no such file or directory")
    out: list[RawMessage] = []
    if bag.is_dir() and (bag / "metadata.yaml").is_file():
        from rosbags.rosbag2 import Reader

        try:
            with Reader(bag) as reader:
                for conn, stamp, raw in reader.messages():
                    out.append(RawMessage(stamp * 1e-9, conn.topic, conn.msgtype, bytes(raw)))
            return out, []
        except Exception as exc:  # noqa: BLE001 - fall back to streaming the records
            problems = [f"rosbags could not read the bag ({type(exc).__name__}: {exc}); read the MCAP records instead"]
            out = []
    else:
        problems = ["no metadata.yaml: the recording did not end cleanly; read the MCAP records as far as they go"]
    out = _stream_raw(_mcap_file(bag), problems)
    out.sort(key=lambda m: m.t)
    return out, problems


def _stream_raw(path: Path, problems: list[str]) -> list[RawMessage]:
    """The messages of an MCAP file, record by record, up to the first damaged one."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    out: list[RawMessage] = []
    channels: dict[int, tuple[str, str]] = {}
    schemas: dict[int, str] = {}
    try:
        with open(path, "rb") as fh:
            for record in StreamReader(fh).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                elif isinstance(record, Message) and record.channel_id in channels:
                    topic, msgtype = channels[record.channel_id]
                    out.append(RawMessage(record.log_time * 1e-9, topic, msgtype, bytes(record.data)))
    except (McapError, EOFError, ValueError, KeyError, AssertionError, struct.error) as exc:
        problems.append(f"the MCAP file ends in a damaged record after {len(out)} messages ({type(exc).__name__}); "
                        "the rest is lost")  # fmt: skip
    except OSError as exc:
        raise BagReadError(f"{path}: cannot read ({exc})") from None
    if not out and not channels:
        raise BagReadError(f"{path}: not an MCAP bag, or nothing in it can be read")
    return out
