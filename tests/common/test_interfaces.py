"""Topic contract and Image <-> numpy conversion (rps_common)."""

from types import SimpleNamespace

import numpy as np
import pytest
from rps_common.files import atomic_write_bytes
from rps_common.images import ImageFormatError, array_to_rgb, fill_image, image_to_array

from rps_common import topics


def test_image_round_trip_and_padded_rows():
    rgb = np.random.default_rng(0).integers(0, 256, (240, 320, 3), dtype=np.uint8)
    msg = fill_image(SimpleNamespace(), rgb)
    assert isinstance(msg.data, bytes) and msg.step == 960 and msg.encoding == "rgb8"
    assert np.array_equal(image_to_array(msg, expect_size=(320, 240), expect_encoding="rgb8"), rgb)
    # rows padded to a step longer than width * channels are read correctly
    padded = np.zeros((240, 1000), np.uint8)
    padded[:, :960] = rgb.reshape(240, 960)
    msg2 = SimpleNamespace(height=240, width=320, encoding="rgb8", step=1000, is_bigendian=0, data=padded.tobytes())
    assert np.array_equal(image_to_array(msg2), rgb)
    bgr = fill_image(SimpleNamespace(), rgb, encoding="bgr8")
    assert np.array_equal(array_to_rgb(image_to_array(bgr), "bgr8"), rgb)


@pytest.mark.parametrize(
    "change,words",
    [
        ({"encoding": "yuv422"}, "unsupported encoding"),
        ({"width": 100}, "size 100x240"),
        ({"step": 10}, "step 10 shorter"),
        ({"height": 0}, "empty image"),
        ({"data": b"\x00" * 1000}, "truncated"),
    ],
)
def test_bad_images_are_refused_with_the_reason(change, words):
    msg = fill_image(SimpleNamespace(), np.zeros((240, 320, 3), np.uint8))
    for k, v in change.items():
        setattr(msg, k, v)
    with pytest.raises(ImageFormatError, match=words):
        image_to_array(msg, expect_size=(320, 240) if "width" in change else None)


def test_contract_names_types_and_qos():
    assert topics.message_type(topics.CAMERA_LEFT) == "sensor_msgs/msg/Image"
    assert not topics.CONTRACT[topics.CAMERA_LEFT][1].reliable  # sensor data: best effort
    assert topics.CONTRACT[topics.REWARD][1].reliable  # a reward must not be lost
    with pytest.raises(KeyError, match="not a contract topic"):
        topics.message_type("/nope")
    assert topics.message_class(topics.ANSWER).__name__ == "String"
    from rclpy.qos import ReliabilityPolicy

    assert topics.qos_profile(topics.CAMERA_LEFT).reliability == ReliabilityPolicy.BEST_EFFORT


def test_atomic_write_replaces_whole_file(tmp_path):
    p = atomic_write_bytes(tmp_path / "sub" / "f.bin", b"one")
    atomic_write_bytes(p, b"two")
    assert p.read_bytes() == b"two" and [x.name for x in p.parent.iterdir()] == ["f.bin"]


def test_seconds_to_stamp_rounds_to_the_nanosecond_and_carries_into_seconds():
    from rps_common.topics import seconds_to_stamp

    assert seconds_to_stamp(0.05) == (0, 50_000_000)
    assert seconds_to_stamp(3 * 0.1) == (0, 300_000_000)  # 0.30000000000000004
    assert seconds_to_stamp(1.9999999999) == (2, 0)  # not (1, 10**9), nor (1, 0)
    assert seconds_to_stamp(1200.25) == (1200, 250_000_000)
