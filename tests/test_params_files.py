"""Every node's YAML under ros2_ws/params names exactly the parameters the node declares, and loads."""

from pathlib import Path

import pytest
import yaml
from rclpy.parameter import Parameter
from rosutil import ros_context
from rps_learner.learner_node import LearnerNode
from rps_motion.game_driver_node import GameDriverNode
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_tutor_sim.tutor_node import TutorNode

PARAMS = Path(__file__).resolve().parents[1] / "ros2_ws" / "params"
NODES = {"learner": LearnerNode, "gesture": GestureNode, "skin_reader": SkinReaderNode,
         "game_driver": GameDriverNode, "tutor": TutorNode}  # fmt: skip
IMPLICIT = {"use_sim_time", "start_type_description_service"}


@pytest.mark.parametrize("name", sorted(NODES))
def test_params_file_matches_the_node(name):
    values = yaml.safe_load((PARAMS / f"{name}.yaml").read_text())[name]["ros__parameters"]
    with ros_context() as (ctx, _):
        node = NODES[name](context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
        declared = {p for p in node._parameters if p not in IMPLICIT}
        assert declared == set(values), f"in the node, not the file: {declared - set(values)}; " \
            f"in the file, not the node: {set(values) - declared}"  # fmt: skip
        node.destroy_node()
