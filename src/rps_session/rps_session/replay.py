"""``ros2 run rps_session replay BAG``: publish a recorded session again, like ``ros2 bag play``.

    replay BAG [--rate R] [--clock] [--topics T ...] [--exclude T ...] [--start-offset S]
               [--loop] [--remap FROM:=TO ...] [--wait-subscribers S]

Messages go out byte for byte as recorded (serialized publishing), with their original spacing
divided by ``--rate``, each with the QoS of its contract topic.  ``--clock`` publishes
``/clock`` from the bag's time before every message, so nodes with ``use_sim_time`` follow it.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence

from rps_common import cli, topics
from rps_session.bag_reader import BagReadError, RawMessage, read_raw

ACK_WAIT_S = 2.0  # s replay waits, after its last message, for every reliable subscriber to have
#   acknowledged what it published before it leaves the graph: a process that goes at once takes
#   its unacknowledged samples with it (a --from-bag re-run under load recorded 5 robot moves of 6)
BUSY_WAIT_S = 0.002  # s before a message is due that replay stops sleeping and spins on the clock:
#   an executor's wait can overshoot its timeout by a millisecond or more


def plan(messages: Sequence[RawMessage], include: Sequence[str] | None = None, exclude: Sequence[str] = (),
         start_offset: float = 0.0, remap: dict[str, str] | None = None) -> list[RawMessage]:  # fmt: skip
    """The messages to publish, filtered, offset and remapped, in time order."""
    if not messages:
        return []
    t0 = messages[0].t + start_offset
    remap = remap or {}
    keep = [m for m in messages if m.t >= t0 and (not include or m.topic in include) and m.topic not in exclude]
    if topics.CLOCK not in (include or ()):
        keep = [m for m in keep if m.topic != topics.CLOCK]  # the bag's /clock is re-made by --clock
    return [RawMessage(m.t, remap.get(m.topic, m.topic), m.msgtype, m.data) for m in keep]


def play(messages: Sequence[RawMessage], publish: Callable[[RawMessage], None], wait: Callable[[float], None],
         rate: float = 1.0, clock: Callable[[float], None] | None = None) -> int:  # fmt: skip
    """Publish ``messages`` with their recorded spacing / ``rate``; returns how many went out.

    ``wait(seconds)`` waits (and may spin an executor); ``clock(t)`` publishes the bag time.
    """
    if not messages:
        return 0
    if rate <= 0:
        raise ValueError(f"rate {rate} must be > 0")
    start = time.perf_counter()
    t0 = messages[0].t
    for m in messages:
        due = start + (m.t - t0) / rate
        while (left := due - time.perf_counter()) > BUSY_WAIT_S:
            wait(min(left - BUSY_WAIT_S, 0.05))
        while time.perf_counter() < due:  # the last stretch without the executor's wake-up jitter
            pass
        if clock is not None:
            clock(m.t)
        publish(m)
    return len(messages)


def parse_remap(items: Sequence[str]) -> dict[str, str]:
    """``FROM:=TO`` pairs to a dict; ``ValueError`` names a malformed one."""
    out = {}
    for item in items:
        if ":=" not in item:
            raise ValueError(f"--remap {item!r}: expected FROM:=TO")
        a, b = item.split(":=", 1)
        out[a] = b
    return out


def build_parser() -> argparse.ArgumentParser:
    ap = cli.Parser(prog="replay", description=__doc__.split("\n")[0])
    ap.add_argument("bag", type=cli.existing)
    ap.add_argument("--rate", type=cli.number(0, 1000, lo_open=True), default=1.0, help="speed factor (default 1)")
    ap.add_argument("--clock", action="store_true", help="publish /clock from the bag's time")
    ap.add_argument("--topics", nargs="+", default=None, help="only these topics")
    ap.add_argument("--exclude", nargs="+", default=[], help="not these topics")
    ap.add_argument("--start-offset", type=cli.number(0), default=0.0, help="skip the first S seconds")
    ap.add_argument("--loop", action="store_true", help="start again at the end")
    ap.add_argument("--remap", nargs="+", default=[], help="FROM:=TO topic renames")
    ap.add_argument("--wait-subscribers", type=cli.number(0, 3600), default=0.0, metavar="S",
                    help="wait up to S seconds until every replayed topic has --min-subscribers")  # fmt: skip
    ap.add_argument("--min-subscribers", type=cli.integer(1, 1000), default=1, metavar="N",
                    help="subscribers each replayed topic must have before the replay starts (default 1; "
                         "session.sh asks for 3, the learner, the recorder and the monitor: with fewer, the "
                         "recorder could match after the others and miss the first messages)")  # fmt: skip
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_session replay``."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.utilities import remove_ros_args
    from rosgraph_msgs.msg import Clock

    args_all = sys.argv if argv is None else ["replay", *argv]
    args = build_parser().parse_args(remove_ros_args(args_all)[1:])
    try:
        remap = parse_remap(args.remap)
        messages, problems = read_raw(args.bag)
    except (ValueError, BagReadError) as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    for p in problems:
        print(f"replay: note: {p}", file=sys.stderr)
    todo = plan(messages, args.topics, args.exclude, args.start_offset, remap)
    rclpy.init(args=args_all)
    node = rclpy.create_node("replay")
    pubs = {}
    try:
        for m in todo:
            if m.topic not in pubs:
                spec = topics.CONTRACT.get(m.topic, (m.msgtype, topics.STATE))[1]
                pubs[m.topic] = node.create_publisher(
                    topics.message_class(m.msgtype), m.topic, topics.qos_profile(spec)
                )
        clock_pub = node.create_publisher(Clock, topics.CLOCK, topics.qos_profile(topics.CLOCK)) if args.clock else None

        def publish_clock(t: float) -> None:
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = topics.seconds_to_stamp(t)
            clock_pub.publish(msg)

        time.sleep(0.5)  # let subscribers match before the first message
        deadline = time.monotonic() + args.wait_subscribers
        want = args.min_subscribers
        while (lonely := sorted(t for t, p in pubs.items() if p.get_subscription_count() < want)) and rclpy.ok():
            if time.monotonic() >= deadline:
                if args.wait_subscribers > 0:
                    print(f"replay: note: fewer than {want} subscribers for {', '.join(lonely)}", file=sys.stderr)
                break
            rclpy.spin_once(node, timeout_sec=0.05)
        while True:
            n = play(todo, lambda m: pubs[m.topic].publish(m.data), lambda s: rclpy.spin_once(node, timeout_sec=s),
                     args.rate, publish_clock if clock_pub else None)  # fmt: skip
            print(f"replay: published {n} messages", flush=True)
            if not args.loop or not rclpy.ok():
                break
    except KeyboardInterrupt:
        pass
    finally:
        deadline = time.monotonic() + ACK_WAIT_S  # one wait for all: a subscriber gone dead costs it once
        for pub in pubs.values():
            if rclpy.ok():
                pub.wait_for_all_acked(Duration(seconds=max(deadline - time.monotonic(), 0.0)))
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
