"""Recording to a rosbag2 directory (MCAP, version 9): in-process, and the executable on SIGTERM."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from rosutil import publisher_to, ros_context, spin_until
from rps_common.images import fill_image
from rps_common.ros_params import ParameterValueError
from rps_session.camera_gate import AFTER_GO_S, BEFORE_GO_S
from rps_session.record_node import RecordNode
from sensor_msgs.msg import Image
from std_msgs.msg import Float32, String

from rps_common import topics


def read_all(bag):
    store = get_typestore(Stores.ROS2_JAZZY)
    out = {}
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            out.setdefault(conn.topic, []).append(store.deserialize_cdr(raw, conn.msgtype))
    return out


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_records_contract_topics_readable_by_rosbags_and_mcap(tmp_path, compression):
    bag = tmp_path / "bag"
    with ros_context() as (ctx, ex):
        rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(bag)),
                                                           Parameter("compression", value=compression)])  # fmt: skip
        helper = Node("helper", context=ctx)
        pubs = {
            t: helper.create_publisher(cls, t, topics.qos_profile(t))
            for t, cls in [(topics.ANSWER, String), (topics.REWARD, Float32), (topics.CAMERA_LEFT, Image)]
        }
        ex.add_node(rec)
        ex.add_node(helper)
        assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()))
        img = np.arange(240 * 320 * 3, dtype=np.uint8).reshape(240, 320, 3)
        for i in range(3):
            pubs[topics.ANSWER].publish(String(data=f"i_win{i}"))
            pubs[topics.REWARD].publish(Float32(data=0.5 * i))
            pubs[topics.CAMERA_LEFT].publish(fill_image(Image(), img))
            ex.spin_once(timeout_sec=0.05)
        assert spin_until(ex, lambda: sum(rec.bag.counts.values()) == 9, timeout=5)
        rec.destroy_node()
        helper.destroy_node()
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap" and meta["message_count"] == 9
    assert meta["ros_distro"] == "jazzy" and meta["compression_mode"] == "" and meta["compression_format"] == ""
    assert (meta["custom_data"] or {}).get("mcap_chunk_compression") == (None if compression == "none" else compression)
    msgs = read_all(bag)
    assert [m.data for m in msgs[topics.ANSWER]] == ["i_win0", "i_win1", "i_win2"]
    assert [m.data for m in msgs[topics.REWARD]] == [0.0, 0.5, 1.0]
    assert np.array_equal(np.asarray(msgs[topics.CAMERA_LEFT][0].data).reshape(240, 320, 3), img)
    # an independent reader: the mcap library with its ROS 2 decoder
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (mcap_file,) = bag.glob("*.mcap")
    with open(mcap_file, "rb") as fh:
        decoded = [
            (ch.topic, m)
            for _, ch, _, m in make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages()
        ]
    assert len(decoded) == 9 and {t for t, _ in decoded} == {topics.ANSWER, topics.REWARD, topics.CAMERA_LEFT}
    with open(mcap_file, "rb") as fh:
        chunks = {c.compression for c in make_reader(fh).get_summary().chunk_indexes}
    assert chunks == {"" if compression == "none" else compression}


def test_a_compressed_bag_of_camera_frames_is_a_fraction_of_the_raw_one(tmp_path):
    from rps_session.bag_writer import BagRecorder
    from rps_tutor_sim.hand_renderer import render_scene

    rng = np.random.default_rng(0)
    frames = [bytes(serialize_message(fill_image(Image(), render_scene(None, rng).image))) for _ in range(3)]
    sizes = {}
    for compression in ("zstd", "none"):
        with BagRecorder(tmp_path / compression, compression=compression) as bag:
            for i in range(30):
                bag.write(topics.CAMERA_LEFT, "sensor_msgs/msg/Image", i * 10**8, frames[i % 3])
        sizes[compression] = sum(f.stat().st_size for f in (tmp_path / compression).glob("*.mcap"))
    assert sizes["zstd"] < 0.5 * sizes["none"], sizes


def test_camera_frames_are_kept_only_around_trials_when_asked(tmp_path):
    bag = tmp_path / "bag"
    frame = bytes(serialize_message(fill_image(Image(), np.zeros((240, 320, 3), np.uint8))))
    go = bytes(serialize_message(String(data="rock")))
    camera, robot = topics.CONTRACT[topics.CAMERA_LEFT], topics.CONTRACT[topics.ROBOT_MOVE]
    with ros_context() as (ctx, _):
        rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(bag)),
                                                           Parameter("record_camera", value="trials")])  # fmt: skip
        for k in range(80):  # a frame every 0.25 s; "go" at 5.1 s and at 12.6 s
            rec.record(topics.CAMERA_LEFT, camera[0], camera[1], frame, k * 250_000_000)
            if k in (20, 50):
                rec.record(topics.ROBOT_MOVE, robot[0], robot[1], go, k * 250_000_000 + 100_000_000)
        rec.destroy_node()
    with Reader(bag) as reader:
        stamps = [t * 1e-9 for c, t, _ in reader.messages() if c.topic == topics.CAMERA_LEFT]
    expected = [k * 0.25 for k in range(80) if any(go - BEFORE_GO_S <= k * 0.25 <= go + AFTER_GO_S
                                                   for go in (5.1, 12.6))]  # fmt: skip
    assert stamps == pytest.approx(expected) and len(stamps) < 40


def test_existing_output_is_refused(tmp_path):
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match="already exists"):
            RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(tmp_path))])


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_the_executable_closes_the_bag_on_sigterm(tmp_path, sig):
    bag = tmp_path / "bag"
    env = {**os.environ, "ROS_DOMAIN_ID": str(100 + os.getpid() % 100)}
    code = "import sys; from rps_session.record_node import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, "--ros-args", "-p", f"output:={bag}"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while not (bag / "").exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(1.0)
        proc.send_signal(sig)  # node_main's handler, not rclpy's: acted on within SPIN_TIMEOUT_S
        t0 = time.monotonic()
        out, _ = proc.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert took < 15, f"{took:.1f} s from the signal to the exit"
    assert "closed" in out  # the node's own cleanup ran: the bag was closed
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9


def _unfinished_copy(bag, where):
    """The bag as a SIGKILL would leave it now: the MCAP file as it is on disk, no metadata.yaml."""
    where.mkdir()
    for f in bag.glob("*.mcap"):
        (where / f.name).write_bytes(f.read_bytes())
    return where


def test_a_recorder_killed_before_closing_leaves_what_it_had_flushed(tmp_path):
    from rps_session.bag_reader import BagReadError, read_bag
    from rps_session.bag_writer import BagRecorder

    bag = BagRecorder(tmp_path / "bag", flush_interval_s=3600.0)
    store = get_typestore(Stores.ROS2_JAZZY)
    raw = [bytes(store.serialize_cdr(store.types["std_msgs/msg/String"](data=f"m{i}"), "std_msgs/msg/String"))
           for i in range(5)]  # fmt: skip
    for i in range(3):
        bag.write(topics.ANSWER, "std_msgs/msg/String", i * 10**9, raw[i])
    with pytest.raises(BagReadError):  # nothing on disk yet: rosbags keeps the chunk in memory
        read_bag(_unfinished_copy(tmp_path / "bag", tmp_path / "before"), [topics.ANSWER])
    bag.flush()
    got = read_bag(_unfinished_copy(tmp_path / "bag", tmp_path / "after"), [topics.ANSWER])
    assert [m.data for _, m in got.messages[topics.ANSWER]] == ["m0", "m1", "m2"] and not got.complete
    bag.flush_interval_s = 0.0  # from now on every write flushes itself
    for i in range(3, 5):
        bag.write(topics.ANSWER, "std_msgs/msg/String", i * 10**9, raw[i])
    got = read_bag(_unfinished_copy(tmp_path / "bag", tmp_path / "later"), [topics.ANSWER])
    assert [m.data for _, m in got.messages[topics.ANSWER]] == [f"m{i}" for i in range(5)]
    bag.close()  # and closed, the bag is whole
    with Reader(tmp_path / "bag") as reader:
        assert reader.message_count == 5


def test_the_node_flushes_its_bag_every_second_of_wall_time(tmp_path):
    from rps_session.bag_reader import read_bag

    bag = tmp_path / "bag"
    with ros_context() as (ctx, ex):
        rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(bag))])
        helper = Node("helper", context=ctx)
        pub = helper.create_publisher(String, topics.ANSWER, topics.qos_profile(topics.ANSWER))
        ex.add_node(rec)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0)
        for i in range(3):
            pub.publish(String(data=f"i_win{i}"))
        assert spin_until(ex, lambda: rec.bag.counts.get(topics.ANSWER, 0) == 3, timeout=5)
        deadline = time.monotonic() + 1.6  # no more messages: the node's timer flushes them
        while time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        got = read_bag(_unfinished_copy(bag, tmp_path / "killed"), [topics.ANSWER])
        assert [m.data for _, m in got.messages[topics.ANSWER]] == ["i_win0", "i_win1", "i_win2"]
        rec.destroy_node()
        helper.destroy_node()
    assert yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]["message_count"] == 3


def test_on_sim_time_messages_before_the_first_clock_tick_are_stamped_at_it(tmp_path):
    from rosutil import LockStepClock

    bag = tmp_path / "bag"
    with ros_context() as (ctx, ex):
        rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(bag)),
                                                           Parameter("use_sim_time", value=True)])  # fmt: skip
        helper, pub = publisher_to(ctx, ex, rec, String, topics.ANSWER)
        pub.publish(String(data="early"))
        assert spin_until(ex, lambda: len(rec._early) == 1, timeout=5)
        clock = LockStepClock(ctx, ex, start=3.5)
        clock.publish()
        assert spin_until(ex, lambda: rec.get_clock().now().nanoseconds > 0, timeout=5)
        pub.publish(String(data="later"))
        assert spin_until(ex, lambda: rec.bag.counts.get(topics.ANSWER, 0) == 2, timeout=5)
        rec.destroy_node()
        helper.destroy_node()
        clock.node.destroy_node()
    with Reader(bag) as reader:
        stamps = [t for conn, t, _ in reader.messages() if conn.topic == topics.ANSWER]
    assert stamps == [3_500_000_000, 3_500_000_000]


def _record_until_the_disk_is_full(bag, env, preexec):
    code = "import sys; from rps_session.record_node import main; sys.exit(main())"
    proc = subprocess.Popen([sys.executable, "-c", code, "--ros-args", "-p", f"output:={bag}",
                             "-p", "compression:=none"], env=env, preexec_fn=preexec,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)  # fmt: skip
    helper = None
    try:
        with ros_context() as (ctx, ex):
            helper = Node("camera_stand_in", context=ctx)
            pub = helper.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
            ex.add_node(helper)
            assert spin_until(ex, lambda: pub.get_subscription_count() > 0, timeout=30)
            frame = fill_image(Image(), np.random.default_rng(0).integers(0, 255, (240, 320, 3), dtype=np.uint8))
            deadline = time.monotonic() + 60
            while proc.poll() is None and time.monotonic() < deadline:  # 230 kB a frame
                pub.publish(frame)
                ex.spin_once(timeout_sec=0.02)
            helper.destroy_node()
        out, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, out


@pytest.mark.parametrize("disk", ["tmpfs", "rlimit"])
def test_a_full_disk_stops_the_recorder_which_says_when_and_keeps_what_it_wrote(tmp_path, monkeypatch, disk):
    """On a 3 MB tmpfs (where the machine lets the test mount one), else under a 3 MB file-size
    limit: the write fails, the node names the time and the bag, exits 1, and the bag holds the
    frames written before."""
    import resource

    from rps_session.bag_reader import read_bag

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write then fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (3_000_000, 3_000_000))

    where, preexec, says = tmp_path, small_files, "cannot write (File too large) at t = "
    if disk == "tmpfs":
        where = tmp_path / "small_disk"
        where.mkdir()
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(where)], capture_output=True)
        if mounted.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here ({mounted.stderr.decode().strip()}); the rlimit case runs")
        preexec, says = None, "disk full at t = "
    bag = where / "bag"
    monkeypatch.setenv("ROS_DOMAIN_ID", str(120 + os.getpid() % 50))  # the recorder's process and this one
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        rc, out = _record_until_the_disk_is_full(bag, dict(os.environ), preexec)
        assert rc == 1, out
        assert says in out and f"{bag} keeps the messages" in out, out
        assert "MB free in" in out and "Traceback" not in out
        kept = read_bag(bag, [topics.CAMERA_LEFT])
        assert len(kept.messages[topics.CAMERA_LEFT]) >= 2, kept.problems
    finally:
        if disk == "tmpfs":
            subprocess.run(["umount", str(where)], capture_output=True)
