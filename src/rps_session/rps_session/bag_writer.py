"""Writing a session to a rosbag2 directory: MCAP storage, metadata.yaml version 9 (rosbags).

No rclpy: messages arrive already serialized (CDR), as a ``raw=True`` subscription delivers
them, so they are stored byte for byte.  Connections (topic, type, QoS) are added on first use.

Chunks are compressed inside the MCAP file (zstd by default, as rosbag2 Jazzy's MCAP plugin does
with ``--storage-preset-profile zstd_fast``): every MCAP reader decodes them, and metadata.yaml
keeps ``compression_format`` and ``compression_mode`` empty, as rosbag2 does for storage-level
compression (those two name rosbag2's own file or message compression, and ``ros2 bag play``
would look for a compressor plugin).  ``custom_data.mcap_chunk_compression`` says which.
"""

from __future__ import annotations

import time
from pathlib import Path
from types import TracebackType

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import Stores, get_typestore
from rps_common.files import atomic_write_bytes

BAG_VERSION = 9  # the rosbag2 metadata version of ROS 2 Jazzy
ROS_DISTRO = "jazzy"  # metadata.yaml's ros_distro, as rosbag2 writes it (rosbags writes "rosbags")
COMPRESSIONS = ("zstd", "lz4", "none")  # MCAP chunk compression; zstd: about 0.16 of the size of a
#   simulated session's chunks (rendered camera frames are 97 % of them); lz4: faster, larger
DEFAULT_COMPRESSION = "zstd"
FLUSH_INTERVAL_S = 1.0  # s (wall time) between flushes of the messages not yet on disk: rosbags
#   keeps an MCAP chunk in memory until it holds 1 MiB, which a session without camera frames (a
#   --from-bag re-run) never reaches, so a recorder killed before its bag was closed left an empty
#   file.  Flushed, a killed recorder's bag is read (bag_reader) up to its last second; each flush
#   costs one chunk record and its message index (about 1200 for a 20-minute session)


class BagWriteError(OSError):
    """The bag could not be created or written; the message says where and why."""


def _qos(reliable: bool, depth: int) -> Qos:
    """The rosbag2 description of a QoS profile (what ``ros2 bag play`` offers again)."""
    infinite = QosTime(sec=2147483647, nsec=4294967295)  # rosbag2's "infinite" duration
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.VOLATILE,
        deadline=infinite,
        lifespan=infinite,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=infinite,
        avoid_ros_namespace_conventions=False,
    )


class BagRecorder:
    """Append serialized messages to a new bag directory; use as a context manager."""

    def __init__(self, path: str | Path, flush_interval_s: float = FLUSH_INTERVAL_S,
                 compression: str = DEFAULT_COMPRESSION) -> None:  # fmt: skip
        self.path = Path(path)
        self.flush_interval_s = float(flush_interval_s)
        if compression not in COMPRESSIONS:
            raise BagWriteError(f"compression {compression!r}: expected one of {', '.join(COMPRESSIONS)}")
        self.compression = compression
        if self.path.exists():
            raise BagWriteError(f"{self.path}: already exists (a bag is never overwritten)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        if compression != "none":
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            self._writer.set_custom_data("mcap_chunk_compression", compression)
        try:
            self._writer.open()
        except Exception as exc:  # noqa: BLE001 - rosbags raises its own and OS errors
            raise BagWriteError(f"{self.path}: cannot create the bag ({exc})") from exc
        if compression == "lz4":  # rosbags 0.11 writes zstd chunks only; MCAP readers take lz4 frames too
            import lz4.frame

            storage = self._writer.storage
            storage.compression, storage.compressor = "lz4", lz4.frame.compress
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.closed = False
        self._last_flush = time.monotonic()

    def write(self, topic: str, msgtype: str, timestamp_ns: int, data: bytes,
              reliable: bool = True, depth: int = 10) -> None:  # fmt: skip
        """Store one serialized message of ``msgtype`` received on ``topic`` at ``timestamp_ns``."""
        if self.closed:
            raise BagWriteError(f"{self.path}: bag already closed")
        conn = self._connections.get(topic)
        if conn is None:
            conn = self._writer.add_connection(
                topic, msgtype, typestore=self._typestore, offered_qos_profiles=[_qos(reliable, depth)]
            )
            self._connections[topic] = conn
        self._writer.write(conn, int(timestamp_ns), bytes(data))
        self.counts[topic] = self.counts.get(topic, 0) + 1
        if time.monotonic() - self._last_flush >= self.flush_interval_s:
            self.flush()

    def flush(self) -> None:
        """Put every message written so far into the file (closing rosbags' pending MCAP chunk) and
        hand the file's buffer to the OS, so that they outlive the process (not a power cut)."""
        self._last_flush = time.monotonic()
        if self.closed:
            return
        storage = self._writer.storage  # rosbags 0.11's MCAP writer (pinned in requirements.txt)
        if storage.chunk.msgs:  # a chunk with messages in it (its schemas and channels go with it)
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> None:
        """Finish the MCAP file and write metadata.yaml; safe to call twice."""
        if not self.closed:
            self.closed = True
            self._writer.close()
            self._set_ros_distro()

    def _set_ros_distro(self) -> None:
        """metadata.yaml's ros_distro as rosbag2 Jazzy writes it (rosbags puts its own name)."""
        meta_path = self.path / "metadata.yaml"
        meta = yaml.safe_load(meta_path.read_text())
        meta["rosbag2_bagfile_information"]["ros_distro"] = ROS_DISTRO
        atomic_write_bytes(meta_path, yaml.safe_dump(meta, sort_keys=False).encode())

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
