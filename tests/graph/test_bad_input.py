"""Property-based bad input on every subscription of every node (hypothesis): the node stays
alive, counts what it rejects, publishes nothing non-finite, and its state stays sound.

CI runs a few hundred generated batches per node; ``bench/fuzz_nodes.py`` runs the same drivers
on at least 100 000 messages per node type."""

import pytest
from bad_input import make_driver, node_types, rejected
from hypothesis import HealthCheck, given, settings
from rosutil import ros_context

EXAMPLES = {"gesture": 60, "gesture_skin": 60, "tutor": 60}  # these render or classify 320x240 frames
DEFAULT_EXAMPLES = 150


@pytest.mark.parametrize("kind", node_types())
def test_node_survives_bad_input(kind):
    with ros_context() as (ctx, _):
        driver, strategy = make_driver(kind, ctx)
        total = {"messages": 0, "bad": 0}

        @settings(max_examples=EXAMPLES.get(kind, DEFAULT_EXAMPLES), derandomize=True, database=None,
                  deadline=None, suppress_health_check=list(HealthCheck))  # fmt: skip
        @given(batch=strategy)
        def check(batch):
            before = rejected(driver)
            delivery = driver.deliver(batch)
            assert rejected(driver) - before >= delivery.certainly_bad, "a certainly bad message was not counted"
            driver.check()
            total["messages"] += delivery.messages
            total["bad"] += delivery.certainly_bad

        check()
        assert total["bad"] > 0 and total["messages"] > total["bad"], total
        driver.node.destroy_node()
