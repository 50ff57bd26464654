"""Reading a session bag as far as it is valid.

A bag closed cleanly is read with rosbags.  A bag cut short (recorder killed with SIGKILL, disk
full) has no metadata.yaml and an MCAP file without its summary; a damaged one (bytes lost,
flipped or inserted) makes rosbags fail.  Either is then scanned record by record: each top-level
record is framed by its opcode and length and parsed with the ``mcap`` library, and past a record
that does not parse the scan resynchronises on the next chunk that does.  The caller is told what
was skipped.
"""

from __future__ import annotations

import io
import struct
from collections import Counter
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
            undecodable = 0
            with Reader(bag) as reader:
                conns = [c for c in reader.connections if c.topic in wanted]
                for i, (conn, stamp, raw) in enumerate(reader.messages(connections=conns)):
                    msg = _decode(store, raw, conn.msgtype)
                    if msg is None:
                        undecodable += 1
                    else:
                        out[conn.topic].append((stamp * 1e-9, msg))
                    if progress and i % 1000 == 0:
                        progress(1000)
                _check_counts(reader, {c.topic for c in conns}, {t: len(m) for t, m in out.items()}, undecodable)
            return BagContents(out)
        except Exception as exc:  # noqa: BLE001 - fall back to streaming the MCAP records
            problems = [f"rosbags could not read the bag ({type(exc).__name__}: {exc}); read the MCAP records instead"]
            out = {t: [] for t in wanted}
    else:
        problems = ["no metadata.yaml: the recording did not end cleanly; read the MCAP records as far as they go"]
    return _stream_mcap(_mcap_file(bag), wanted, store, out, problems, progress)


def _check_counts(reader, topics: set[str], read: dict[str, int], undecodable: int) -> None:
    """Raise ValueError (the cue to scan the records instead) when rosbags gave fewer messages of
    a topic than the bag's metadata counts, or some did not decode: rosbags follows the chunk
    indexes, and a damaged index makes it skip chunks without a word."""
    if undecodable:
        raise ValueError(f"{undecodable} messages do not decode")
    expected: dict[str, int] = {}
    for conn in reader.connections:
        if conn.topic in topics:
            expected[conn.topic] = expected.get(conn.topic, 0) + conn.msgcount
    short = {t: (read.get(t, 0), n) for t, n in expected.items() if read.get(t, 0) != n}
    if short:
        raise ValueError("messages read / counted in the metadata: "
                         + ", ".join(f"{t} {got}/{n}" for t, (got, n) in sorted(short.items())))  # fmt: skip


def _decode(store, raw: bytes, msgtype: str) -> object | None:
    """The message in ``raw``, or None if its bytes do not decode as ``msgtype`` (damage)."""
    try:
        return store.deserialize_cdr(raw, msgtype)
    except Exception:  # noqa: BLE001 - damaged bytes raise anything from struct to unicode errors
        return None


def _stream_mcap(path: Path, wanted: set[str], store, out: dict, problems: list[str], progress) -> BagContents:
    raw = _stream_raw(path, problems)
    undecodable = 0
    for i, m in enumerate(raw):
        if m.topic in wanted:
            msg = _decode(store, m.data, m.msgtype)
            if msg is None:
                undecodable += 1
            else:
                out[m.topic].append((m.t, msg))
        if progress and i % 1000 == 999:
            progress(1000)
    if undecodable:
        problems.append(f"{undecodable} damaged messages that do not decode are left out")
    return BagContents(out, problems, complete=not problems)


def recorded_minutes(bag: str | Path) -> float:
    """How long the recorded session ran: its ``summary.json`` beside the bag (what session.sh
    writes), else the bag's metadata, else its last message; BagReadError if none can be read."""
    import json

    import yaml

    bag = Path(bag)
    try:
        minutes = json.loads((bag.parent / "summary.json").read_text()).get("minutes")
        if isinstance(minutes, int | float) and minutes > 0:
            return float(minutes)
    except (OSError, ValueError, AttributeError):
        pass
    try:
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        end = info["starting_time"]["nanoseconds_since_epoch"] + info["duration"]["nanoseconds"]
        if end > 0:
            return end / 60e9
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        pass
    messages, _ = read_raw(bag)
    if not messages:
        raise BagReadError(f"{bag}: no messages to replay")
    return max(m.t for m in messages) / 60.0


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
                _check_counts(reader, {c.topic for c in reader.connections}, Counter(m.topic for m in out), 0)
            return out, []
        except Exception as exc:  # noqa: BLE001 - fall back to streaming the records
            problems = [f"rosbags could not read the bag ({type(exc).__name__}: {exc}); read the MCAP records instead"]
            out = []
    else:
        problems = ["no metadata.yaml: the recording did not end cleanly; read the MCAP records as far as they go"]
    out = _stream_raw(_mcap_file(bag), problems)
    out.sort(key=lambda m: m.t)
    return out, problems


MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_CHUNK = 0x02, 0x06
_OPCODES = frozenset(range(0x01, 0x10))  # MCAP v0's record kinds, header (1) to data end (15)
_FOOTER = bytes([_OP_FOOTER]) + struct.pack("<Q", 20) + bytes(20)  # ends a one-record stream


def _parse_record(data: bytes, pos: int) -> tuple[list, int] | None:
    """The records in the top-level MCAP record at ``pos`` (a chunk's inner ones), and the offset
    after it; None if no whole, parseable record starts there."""
    from mcap.stream_reader import StreamReader

    if pos + 9 > len(data) or data[pos] not in _OPCODES:
        return None
    end = pos + 9 + struct.unpack_from("<Q", data, pos + 1)[0]
    if end > len(data):
        return None
    try:  # the record alone, as a stream: magic, the record, a footer, magic
        stream = io.BytesIO(MCAP_MAGIC + data[pos:end] + _FOOTER + MCAP_MAGIC)
        records = list(StreamReader(stream, validate_crcs=True).records)
    except Exception:  # noqa: BLE001 - damaged bytes raise anything from struct to zstd errors
        return None
    return records[:-1], end  # the footer is ours


def _next_chunk(data: bytes, pos: int) -> tuple[list, int, int] | None:
    """The first chunk at or after ``pos`` that parses: (its records, its offset, the offset after)."""
    while (pos := data.find(bytes([_OP_CHUNK]), pos)) >= 0:
        parsed = _parse_record(data, pos)
        if parsed is not None:
            return parsed[0], pos, parsed[1]
        pos += 1
    return None


def _stream_raw(path: Path, problems: list[str]) -> list[RawMessage]:
    """The messages of an MCAP file, record by record, reading around damaged records."""
    from mcap.records import Channel, Message, Schema

    try:
        data = path.read_bytes()
    except OSError as exc:
        raise BagReadError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if not data.startswith(MCAP_MAGIC):
        raise BagReadError(f"{path}: not an MCAP file (it does not start with MCAP's magic bytes)")
    channels: dict[int, tuple[str, int]] = {}
    schemas: dict[int, str] = {}
    stored: list[tuple[int, int, bytes]] = []  # (channel id, log time, data): channels may come later
    skipped: list[tuple[int, int]] = []  # (offset, bytes) of damaged stretches
    pos = len(MCAP_MAGIC)
    while pos < len(data):
        parsed = _parse_record(data, pos)
        if parsed is not None:
            records, after = parsed
            start = pos
        else:
            found = _next_chunk(data, pos + 1)
            if found is None:
                skipped.append((pos, len(data) - pos))
                break
            records, start, after = found
            skipped.append((pos, start - pos))
        for record in records:
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                channels[record.id] = (record.topic, record.schema_id)
            elif isinstance(record, Message):
                stored.append((record.channel_id, record.log_time, bytes(record.data)))
        if data[start] == _OP_FOOTER:
            break
        pos = after
    out = []
    unknown = 0
    for channel_id, log_time, payload in stored:
        if channel_id in channels:
            topic, schema_id = channels[channel_id]
            out.append(RawMessage(log_time * 1e-9, topic, schemas.get(schema_id, ""), payload))
        else:
            unknown += 1
    if skipped:
        lost = sum(n for _, n in skipped)
        where = ", ".join(f"{n} bytes at {off}" for off, n in skipped[:3]) + (" ..." if len(skipped) > 3 else "")
        problems.append(f"damaged record: skipped {lost} bytes of {len(data)} ({where}); read "
                        f"{len(out)} messages around them")  # fmt: skip
    if unknown:
        problems.append(f"{unknown} messages of channels whose definition was lost are left out")
    if not out and not channels:
        raise BagReadError(f"{path}: not an MCAP bag, or nothing in it can be read")
    return out
