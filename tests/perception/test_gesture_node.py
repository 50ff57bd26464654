"""The gesture node in-process: frames in, moves out; bad frames in, node alive and counting."""

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import ros_context, spin_until
from rps_common.images import fill_compressed, fill_image
from rps_common.ros_params import ParameterValueError
from rps_perception.classifier import GestureClassifier
from rps_perception.gesture_node import GestureNode
from rps_tutor_sim.hand_renderer import render_scene, scene_rng
from sensor_msgs.msg import CompressedImage, Image
from std_msgs.msg import String

from rps_common import topics

SKIN = Parameter("front_end", value="skin")


def frames_classified_as(label: str, n: int = 1, classifier=None) -> list[np.ndarray]:
    """Rendered frames the shipped skin model (or ``classifier``) reads as ``label`` (the node
    test is about the node, not about the classifier's accuracy)."""
    clf = classifier or GestureClassifier()
    out, i = [], 0
    while len(out) < n:
        img = render_scene(label, scene_rng(4242, i)).image
        if hasattr(clf, "reset"):
            clf.reset()
        if clf.classify(img).label == label:
            out.append(img)
        i += 1
    return out


def publish_frames(ex, pub, images, repeat: int) -> None:
    for img in images:
        for _ in range(repeat):
            pub.publish(fill_image(Image(), img))
            ex.spin_once(timeout_sec=0.05)


def test_frames_in_one_move_out_per_showing():
    rock = frames_classified_as("rock")[0]
    paper = frames_classified_as("paper")[0]
    empty = frames_classified_as("none")[0]
    with ros_context() as (ctx, ex):
        node = GestureNode(context=ctx, parameter_overrides=[SKIN, Parameter("stable_frames", value=3)])
        helper = Node("helper", context=ctx)
        got: list[str] = []
        qos = topics.qos_profile(topics.TUTOR_MOVE)
        helper.create_subscription(String, topics.TUTOR_MOVE, lambda m: got.append(m.data), qos)
        pub = helper.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0)
        publish_frames(ex, pub, [empty], 4)
        publish_frames(ex, pub, [rock], 8)  # one showing of rock, held for 8 frames
        publish_frames(ex, pub, [empty], 5)
        publish_frames(ex, pub, [paper], 6)
        assert spin_until(ex, lambda: len(got) >= 2, timeout=5)
        spin_until(ex, lambda: False, timeout=0.3)
        assert got == ["rock", "paper"]
        assert node.counts["published"] == 2 and node.counts["rejected"] == 0
        # a frame the same as the one before gets its answer without being classified again:
        # four runs of one frame each, so four frames classified
        assert node.counts["repeated_frames"] == node.counts["frames"] - 4 > 0
        node.destroy_node()
        helper.destroy_node()


def test_the_debug_image_shows_each_frame_with_what_was_read():
    from rps_common.images import image_to_array
    from rps_perception.overlay import annotated

    rock = frames_classified_as("rock")[0]
    with ros_context() as (ctx, ex):
        node = GestureNode(context=ctx, parameter_overrides=[SKIN, Parameter("debug_image", value=True)])
        plain = GestureNode(context=ctx, parameter_overrides=[SKIN, Parameter("debug_image", value=False)],
                            namespace="plain")  # fmt: skip
        helper = Node("helper", context=ctx)
        shown: list[Image] = []
        helper.create_subscription(Image, "/gesture/debug_image", shown.append, topics.qos_profile(topics.SENSOR_DATA))
        pub = helper.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
        for n in (node, plain, helper):
            ex.add_node(n)
        assert spin_until(ex, lambda: pub.get_subscription_count() >= 2 and node.debug_pub.get_subscription_count())
        assert plain.debug_pub is None
        frame = fill_image(Image(), rock)
        frame.header.frame_id = "icub_left_eye"
        frame.header.stamp.sec = 42
        for _ in range(3):
            pub.publish(frame)
            ex.spin_once(timeout_sec=0.05)
        assert spin_until(ex, lambda: len(shown) >= 1, timeout=5)
        img = image_to_array(shown[0])
        assert img.shape == (240, 320, 3) and shown[0].header.frame_id == "icub_left_eye"
        assert shown[0].header.stamp.sec == 42
        result = node._last[1]
        assert result.label == "rock" and np.array_equal(img, annotated(rock, result))
        for n in (node, plain, helper):
            n.destroy_node()


def test_the_overlay_draws_the_box_and_the_caption_and_nothing_else():
    from rps_perception.classifier import GestureResult
    from rps_perception.overlay import BOX_COLOUR, CAPTION_HEIGHT, annotated, caption

    frame = np.full((240, 320, 3), 90, np.uint8)
    result = GestureResult("paper", 0.734, box=(100, 80, 60, 50))
    assert caption(result) == "paper  +0.73" and caption(result, "rock") == "rock -> paper  +0.73"
    assert caption(GestureResult("none", float("-inf"))) == "none"
    img = annotated(frame, result)
    assert (img[105, 100] == BOX_COLOUR).all() and (img[80, 130] == BOX_COLOUR).all()  # left and top edges
    assert (img[105, 130] == 90).all()  # inside the box: the frame
    band = img[:CAPTION_HEIGHT]
    assert (band == 0).mean() > 0.8 and band.max() > 200  # black, with white (antialiased) text
    assert (frame == 90).all()  # drawn on a copy
    untouched = np.ones((240, 320), bool)
    untouched[:CAPTION_HEIGHT] = False
    untouched[78:132, 98:162] = False
    assert (img[untouched] == 90).all()


def bad_images() -> list[tuple[str, Image]]:
    good = fill_image(Image(), np.zeros((240, 320, 3), np.uint8))
    cases = []
    m = fill_image(Image(), np.zeros((240, 320, 3), np.uint8))
    m.encoding = "mono16"
    cases.append(("encoding", m))
    cases.append(("size", fill_image(Image(), np.zeros((100, 100, 3), np.uint8))))
    m = fill_image(Image(), np.zeros((240, 320, 3), np.uint8))
    m.data = good.data[: len(good.data) // 2]
    cases.append(("truncated", m))
    m = fill_image(Image(), np.zeros((240, 320, 3), np.uint8))
    m.step = 100
    cases.append(("step", m))
    m = Image(height=0, width=0, encoding="rgb8", step=0)
    cases.append(("empty", m))
    return cases


@pytest.mark.parametrize("front_end", ["skin", "landmarks"])
def test_bad_frames_are_dropped_counted_and_the_node_lives(front_end):
    with ros_context() as (ctx, ex):
        node = GestureNode(context=ctx, parameter_overrides=[Parameter("front_end", value=front_end)])
        helper = Node("helper", context=ctx)
        pub = helper.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0)
        cases = bad_images()
        for _, msg in cases:
            pub.publish(msg)
        assert spin_until(ex, lambda: node.counts["rejected"] >= len(cases), timeout=5)
        assert node.counts["published"] == 0
        # still working afterwards
        rock = frames_classified_as("rock", classifier=node.classifier)[0]
        node.counts.clear()
        publish_frames(ex, pub, [rock], 6)
        assert spin_until(ex, lambda: node.counts["published"] == 1, timeout=5)
        node.destroy_node()
        helper.destroy_node()


def test_bad_jpeg_frames_are_dropped_counted_and_good_ones_read():
    rock = frames_classified_as("rock", classifier=GestureClassifier())[0]
    with ros_context() as (ctx, ex):
        node = GestureNode(context=ctx, parameter_overrides=[SKIN, Parameter("image_transport", value="compressed")])
        helper = Node("helper", context=ctx)
        pub = helper.create_publisher(CompressedImage, topics.CAMERA_LEFT_COMPRESSED,
                                      topics.qos_profile(topics.CAMERA_LEFT_COMPRESSED))  # fmt: skip
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0)
        small = fill_compressed(CompressedImage(), rock[::2, ::2].copy())  # 160x120: not the camera's size
        for msg in (CompressedImage(format="jpeg", data=b"not a jpeg"), CompressedImage(format="jpeg"), small):
            pub.publish(msg)
        assert spin_until(ex, lambda: node.counts["rejected"] >= 3, timeout=5)
        for _ in range(8):
            pub.publish(fill_compressed(CompressedImage(), rock))
            ex.spin_once(timeout_sec=0.05)
        assert spin_until(ex, lambda: node.counts["published"] == 1, timeout=5)
        node.destroy_node()
        helper.destroy_node()


@pytest.mark.parametrize("name,value", [("stable_frames", 0), ("release_frames", 1000), ("min_margin", 9.0)])
def test_out_of_range_parameters_are_refused_by_name(name, value):
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match=name):
            GestureNode(context=ctx, parameter_overrides=[Parameter(name, value=value)])


def test_bad_model_path_is_refused():
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match="model_path"):
            GestureNode(context=ctx, parameter_overrides=[Parameter("model_path", value="/nonexistent/model.npz")])


@pytest.mark.parametrize("retry", [True, False])
def test_retry_skin_boxes_parameter_sets_the_classifier_looks(retry):
    from rps_perception.classifier import RELOOK_MARGIN, RETRY_SKIN_FILTERS

    with ros_context() as (ctx, _):
        relook = 1.2 if retry else 0.0
        part_relook = 1.0 if retry else 0.0
        overrides = [Parameter("retry_skin_boxes", value=retry), Parameter("relook_margin", value=relook),
                     Parameter("part_relook_margin", value=part_relook),
                     Parameter("dark_look", value=retry), Parameter("balance_look", value=retry)]  # fmt: skip
        node = GestureNode(context=ctx, parameter_overrides=[SKIN, *overrides])
        assert node.classifier.retry_skins == (RETRY_SKIN_FILTERS if retry else ())
        assert node.classifier.dark_look is retry and node.classifier.balance_look is retry
        assert node.classifier.relook_margin == relook and RELOOK_MARGIN == 0.0
        assert node.classifier.part_relook_margin == part_relook
        node.destroy_node()


def test_the_node_process_classifies_on_one_blas_thread(monkeypatch):
    from threadpoolctl import threadpool_info, threadpool_limits

    from rps_perception import gesture_node

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []
    monkeypatch.setattr(gesture_node, "spin_node", lambda cls, _, name: seen.append((cls, name, blas_threads())) or 0)
    with threadpool_limits(limits=None):  # restores this process's threads after main's limit
        assert gesture_node.main([]) == 0
    assert seen == [(GestureNode, "gesture", {1})]
