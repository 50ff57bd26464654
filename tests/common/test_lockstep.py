"""The lock-step ledger: the go of a tick is sent once every node has the tick; the clock moves on
once every node has run the go and every message sent has been handled by every subscriber."""

import json

from rps_common.lockstep import LockstepLedger


def report(node, t, sent=None, handled=None, go=None):
    return json.dumps({"node": node, "t": t, "go": t if go is None else go, "sent": sent or {},
                       "handled": handled or {}})


def test_the_ledger_waits_for_every_node_and_every_message_in_flight():
    ledger = LockstepLedger(["driver", "learner"])
    assert ledger.waiting_for(100) == ["driver", "learner"]
    ledger.add(report("driver", 100, sent={"/rps/robot_move": 1}))
    ledger.add(report("learner", 50, handled={"/rps/robot_move": 0}))
    assert ledger.waiting_for(100) == ["learner", "learner on /rps/robot_move (0 of 1 handled)"]
    ledger.add(report("learner", 100, handled={"/rps/robot_move": 0}))  # reached the tick, the move in flight
    assert ledger.waiting_for(100) == ["learner on /rps/robot_move (0 of 1 handled)"]
    ledger.add(report("learner", 100, sent={"/rps/answer": 1}, handled={"/rps/robot_move": 1}))
    assert ledger.waiting_for(100) == []  # nobody subscribes to the answer: nothing to wait for
    ledger.add(report("recorder", 100, handled={"/rps/answer": 0, "/rps/robot_move": 1}))  # one more subscriber
    assert ledger.waiting_for(100) == ["recorder on /rps/answer (0 of 1 handled)"]
    assert ledger.waiting_for(150) == ["driver", "learner", "recorder on /rps/answer (0 of 1 handled)"]


def test_a_malformed_report_is_ignored():
    ledger = LockstepLedger(["a"])
    for bad in ("", "[]", '{"node": "a"}', '{"node": "a", "t": "x", "go": 0, "sent": {}, "handled": {}}',
                '{"node": "a", "t": 1, "sent": {}, "handled": {}}'):
        ledger.add(bad)
    assert ledger.reports == {} and ledger.waiting_for(1) == ["a"]


def test_the_go_waits_for_every_node_to_have_the_tick_and_the_next_tick_for_every_go():
    ledger = LockstepLedger(["driver", "learner"])
    ledger.add(report("driver", 100, go=50))
    assert ledger.not_reached(100) == ["learner"] and ledger.waiting_for(100) == ["driver", "learner"]
    ledger.add(report("learner", 100, go=50))
    assert ledger.not_reached(100) == []  # the go may be sent
    assert ledger.waiting_for(100) == ["driver", "learner"]  # but nobody has run it
    ledger.add(report("driver", 100, go=100, sent={"/rps/robot_move": 1}))
    ledger.add(report("learner", 100, go=100, handled={"/rps/robot_move": 0}))
    assert ledger.waiting_for(100) == ["learner on /rps/robot_move (0 of 1 handled)"]
    ledger.add(report("learner", 100, go=100, handled={"/rps/robot_move": 1}))
    assert ledger.waiting_for(100) == []
