"""Every learning rule behind one interface (docs/learning_rules.md).

A learner takes the stimulus (``set_input``), the action feedback of its answer
(``set_action_feedback``), the reward and the time (``advance(n_steps, reward)``), and gives its
output activity, from which :class:`rps_learner.learner_loop.LearnerLoop` reads the answer.  It
also shows its ``pathways()`` (stimulus x answer), and saves and loads its whole state.  The
network rules (rchp, hebbian, eh) are :class:`RCHPNetwork`; td is :class:`TabularTD`.
"""

from __future__ import annotations

import os
from pathlib import Path

from rps_learner.network import STATE_FORMAT, RCHPNetwork, StateFileError, read_state
from rps_learner.params import NETWORK_RULES, LearnerParams
from rps_learner.td import STATE_FORMAT as TD_STATE_FORMAT
from rps_learner.td import TabularTD

Learner = RCHPNetwork | TabularTD


def make_learner(params: LearnerParams | None = None, seed: int = 0) -> Learner:
    """A new learner of ``params.rule``, every random draw from ``seed``."""
    params = params or LearnerParams()
    return RCHPNetwork(params, seed=seed) if params.rule in NETWORK_RULES else TabularTD(params, seed=seed)


def load_learner(path: str | os.PathLike[str]) -> Learner:
    """The learner saved in ``path``, whatever its rule; StateFileError if unusable."""
    path = Path(path)
    meta, arrays = read_state(path)
    kinds = {STATE_FORMAT: RCHPNetwork, TD_STATE_FORMAT: TabularTD}
    if meta.get("format") not in kinds:
        raise StateFileError(f"{path}: format {meta.get('format')!r}, expected one of {', '.join(kinds)}")
    return kinds[meta["format"]].from_state(path, meta, arrays)
