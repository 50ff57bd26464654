"""Damaged bags: every reader reads around the damage and says what it skipped, or names the file
and what is wrong; never a traceback (hypothesis corrupts a small bag many ways)."""

import shutil
import subprocess
import sys

import numpy as np
import pytest
from corruption import damaged
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_typestore
from rps_session.bag_reader import BagReadError, read_bag, read_raw
from rps_session.bag_writer import BagRecorder

from rps_common import topics

N_CHUNKS, PER_CHUNK = 6, 5


@pytest.fixture(scope="module")
def good_bag(tmp_path_factory):
    """A closed bag of answers and rewards in N_CHUNKS chunks (each flushed on its own)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    String, Float32 = store.types["std_msgs/msg/String"], store.types["std_msgs/msg/Float32"]
    path = tmp_path_factory.mktemp("good") / "bag"
    with BagRecorder(path, flush_interval_s=3600.0, compression="none") as bag:
        for c in range(N_CHUNKS):
            for i in range(PER_CHUNK):
                t = (c * PER_CHUNK + i) * 10**9
                bag.write(topics.ANSWER, "std_msgs/msg/String", t,
                          bytes(store.serialize_cdr(String(data=f"a{c}.{i}"), "std_msgs/msg/String")))  # fmt: skip
                bag.write(topics.REWARD, "std_msgs/msg/Float32", t + 1,
                          bytes(store.serialize_cdr(Float32(data=float(i)), "std_msgs/msg/Float32")))  # fmt: skip
            bag.flush()
    return path


def _damaged_copy(good, tmp_path, data: bytes):
    bag = tmp_path / "bag"
    shutil.rmtree(bag, ignore_errors=True)
    shutil.copytree(good, bag)
    mcap = next(bag.glob("*.mcap"))
    mcap.write_bytes(data)
    return bag, mcap


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_a_damaged_bag_is_read_around_or_refused_by_name(good_bag, tmp_path, data):
    good = next(good_bag.glob("*.mcap")).read_bytes()
    bad = data.draw(damaged(good))
    bag, mcap = _damaged_copy(good_bag, tmp_path, bad)
    try:
        contents = read_bag(bag, [topics.ANSWER, topics.REWARD])
    except BagReadError as exc:
        assert str(mcap) in str(exc) or str(bag) in str(exc)
        return
    answers = [m.data for _, m in contents.messages[topics.ANSWER]]
    assert len(answers) <= N_CHUNKS * PER_CHUNK
    if bad != good and len(answers) < N_CHUNKS * PER_CHUNK:
        assert contents.problems and not contents.complete  # a loss is always said
    raw, problems = read_raw(bag)  # the replay's reader takes it the same way
    assert len(raw) <= 2 * N_CHUNKS * PER_CHUNK


def test_inserted_garbage_loses_only_the_chunk_it_lands_in(good_bag, tmp_path):
    good = next(good_bag.glob("*.mcap")).read_bytes()
    middle = good.index(b"a2.2")  # inside the third chunk
    garbage = np.random.default_rng(0).integers(0, 256, 1 << 20, dtype=np.uint8).tobytes()  # 1 MiB
    bag, _ = _damaged_copy(good_bag, tmp_path, good[:middle] + garbage + good[middle:])
    contents = read_bag(bag, [topics.ANSWER])
    answers = [m.data for _, m in contents.messages[topics.ANSWER]]
    assert N_CHUNKS * PER_CHUNK - PER_CHUNK <= len(answers) < N_CHUNKS * PER_CHUNK
    assert answers[0] == "a0.0" and answers[-1] == f"a{N_CHUNKS - 1}.{PER_CHUNK - 1}" and "a2.2" not in answers
    assert any("skipped" in p and "bytes" in p for p in contents.problems), contents.problems
    report = subprocess.run([sys.executable, "-m", "rps_session.report", str(bag), "--out", str(tmp_path / "r"),
                             "--quiet"], capture_output=True, text=True, timeout=120)  # fmt: skip
    assert report.returncode == 0 and "Traceback" not in report.stderr, report.stderr
    assert "note: damaged record: skipped" in report.stderr


@pytest.mark.parametrize("data", [b"", b"not a bag at all\n", b"\x89MCAP0\r\n"])
def test_the_commands_name_an_unreadable_bag_in_one_line(good_bag, tmp_path, data):
    bag, mcap = _damaged_copy(good_bag, tmp_path, data)
    for cmd in (["rps_session.report", str(bag), "--out", str(tmp_path / "r"), "--quiet"],
                ["rps_session.summary", str(bag)], ["rps_session.replay", str(bag)]):  # fmt: skip
        proc = subprocess.run([sys.executable, "-m", *cmd], capture_output=True, text=True, timeout=60)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and str(mcap) in lines[0], (cmd, proc.stderr)
