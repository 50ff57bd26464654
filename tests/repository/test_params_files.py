"""Every node's YAML under src/<pkg>/config names exactly the parameters the node declares, and loads."""

from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter
from rosutil import ros_context
from rps_learner.learner_node import LearnerNode
from rps_motion.game_driver_node import GameDriverNode
from rps_perception.camera_node import CameraNode
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_tutor_sim.tutor_node import TutorNode

SRC = Path(__file__).resolve().parents[2] / "src"
NODES = {"learner": LearnerNode, "gesture": GestureNode, "skin_reader": SkinReaderNode,
         "game_driver": GameDriverNode, "tutor": TutorNode, "camera": CameraNode}  # fmt: skip
IMPLICIT = {"use_sim_time", "start_type_description_service"}
# values the tests need in place of a file's: this machine has no webcam ("0" cannot be opened)
PHOTOS = str(Path(__file__).resolve().parents[1] / "data" / "real_photos")
TEST_OVERRIDES = {"camera": {"source": PHOTOS}}


def test_every_params_file_is_a_node_s():
    assert sorted(p.stem for p in SRC.glob("*/config/*.yaml")) == sorted(NODES)


@pytest.mark.parametrize("name", sorted(NODES))
def test_params_file_matches_the_node(name):
    (path,) = SRC.glob(f"*/config/{name}.yaml")
    values = yaml.safe_load(path.read_text())[name]["ros__parameters"]
    given = {**values, **TEST_OVERRIDES.get(name, {})}
    with ros_context() as (ctx, _):
        node = NODES[name](context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in given.items()])
        declared = {p for p in node._parameters if p not in IMPLICIT}
        assert declared == set(values), f"in the node, not the file: {declared - set(values)}; " \
            f"in the file, not the node: {set(values) - declared}"  # fmt: skip
        node.destroy_node()


# parameters that take any text: paths and names (a range or a fixed set would make no sense)
FREE_TEXT = {"checkpoint_path", "output", "ready_file", "up_file", "end_file",
             "input_topic", "wait_for", "model", "model_path", "source",
             "frame_id", "lockstep_nodes"}


def all_node_classes():
    from rps_session.fault_relay_node import FaultRelayNode
    from rps_session.monitor_node import MonitorNode
    from rps_session.record_node import RecordNode
    from rps_tutor_sim.sim_clock_node import SimClockNode

    return {**NODES, "fault_relay": FaultRelayNode, "monitor": MonitorNode, "record": RecordNode,
            "sim_clock": SimClockNode}  # fmt: skip


@pytest.mark.parametrize("name", sorted(all_node_classes()))
def test_every_declared_parameter_has_a_range_or_allowed_values(name, tmp_path):
    from rcl_interfaces.msg import ParameterType

    given = {"output": str(tmp_path / "bag")} if name == "record" else TEST_OVERRIDES.get(name, {})
    overrides = [Parameter(k, value=v) for k, v in given.items()]
    with ros_context() as (ctx, _):
        node = all_node_classes()[name](context=ctx, parameter_overrides=overrides)
        for pname, param in node._parameters.items():
            if pname in IMPLICIT:
                continue
            desc = node.describe_parameter(pname)
            kind = param.type_
            if kind in (Parameter.Type.INTEGER, Parameter.Type.DOUBLE):
                assert desc.integer_range or desc.floating_point_range, f"{name}.{pname} has no range"
            elif kind == Parameter.Type.BOOL:
                continue  # true or false
            else:
                assert pname in FREE_TEXT or desc.additional_constraints.startswith("one of:"), (
                    f"{name}.{pname} ({ParameterType.__name__} {kind.name}) has no set of allowed values"
                )
            assert desc.description, f"{name}.{pname} is not described"
        node.destroy_node()


def test_the_learner_params_file_holds_the_calibrated_defaults():
    """The ROS graph runs the same model as the offline experiment unless a user says otherwise."""
    from rps_common.protocol import TrialProtocol
    from rps_learner.params import LearnerParams

    values = yaml.safe_load((SRC / "rps_learner" / "config" / "learner.yaml").read_text())["learner"]["ros__parameters"]
    defaults = {**LearnerParams().to_dict(), **TrialProtocol().to_dict()}
    differ = {k: (v, defaults[k]) for k, v in values.items() if k in defaults and v != defaults[k]}
    assert not differ, f"learner.yaml differs from the defaults (file, default): {differ}"
