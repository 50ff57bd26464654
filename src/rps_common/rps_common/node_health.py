"""What a node rejected, said once in a while and published on /diagnostics.

Every node counts the messages it drops (and why), warns about them at most once per
``warn_period`` seconds per kind, and publishes the counters as a ``DiagnosticArray``.
Imports the ROS message types lazily: only nodes use this module.
"""

from __future__ import annotations

from collections import Counter
from typing import Any

WARN_PERIOD_S = 5.0


class InputHealth:
    """Counters of one node; ``reject`` drops a message with a rate-limited warning."""

    def __init__(self, node: Any, name: str, hardware_id: str, warn_period: float = WARN_PERIOD_S) -> None:
        self.node = node
        self.name = name
        self.hardware_id = hardware_id
        self.warn_period = warn_period
        self.counts: Counter[str] = Counter()

    def reject(self, kind: str, message: str) -> None:
        """Count a rejected message of ``kind`` and warn (rate-limited per kind)."""
        self.counts[f"rejected_{kind}"] += 1
        self.counts["rejected"] += 1
        total = self.counts["rejected"]
        self.node.get_logger().warning(
            f"{message} ({total} rejected so far)", throttle_duration_sec=self.warn_period, skip_first=False
        )

    def diagnostics(self, extra: dict | None = None) -> Any:
        """A DiagnosticArray with every counter (and ``extra`` values)."""
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

        values = {**self.counts, **(extra or {})}
        rejected = self.counts["rejected"]
        status = DiagnosticStatus(
            level=DiagnosticStatus.WARN if rejected else DiagnosticStatus.OK,
            name=self.name,
            hardware_id=self.hardware_id,
            message=f"{rejected} messages rejected" if rejected else "ok",
            values=[KeyValue(key=str(k), value=str(v)) for k, v in sorted(values.items())],
        )
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = self.node.get_clock().now().to_msg()
        return arr
