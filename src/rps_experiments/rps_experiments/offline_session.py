"""One simulated teaching session without middleware: the trial protocol of the robot loop
wired directly to the learner core and the tutor policy (paper section III, Fig. 6)."""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from rps_common.protocol import TrialProtocol
from rps_common.vocabulary import N_MOVES, Move, Outcome, stimulus_index
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams
from rps_tutor_sim.tutor_policy import TutorPolicy, decide_feedback

from rps_common import rules

# event kinds, in the order they are handled when they fall on the same step
_REWARD, _INPUT_OFF, _FEEDBACK_OFF, _GO, _INPUT_ON, _DECIDE = range(6)

TRIAL_COLUMNS = (
    "trial", "t_go", "robot_move", "tutor_move", "stimulus", "answer", "correct_answer",
    "correct", "feedback_given", "feedback_wrong", "delay", "reward", "theta_hi", "theta_lo",
    "rate_corr", "rate_decorr", "correct_pathway_mean", "incorrect_pathway_mean",
)  # fmt: skip


@dataclass
class SessionResult:
    """Everything one run produced."""

    seed: int
    trials: list[dict] = field(default_factory=list)
    snapshot_times: np.ndarray | None = None  # (n_snap,) s
    pathway_snapshots: np.ndarray | None = None  # (n_snap, 9, 3)
    modulation: np.ndarray | None = None  # (n_steps,) m(t)
    output_activity: np.ndarray | None = None  # (n_steps, 3)
    thresholds: np.ndarray | None = None  # (n_steps, 2)
    rates: np.ndarray | None = None  # (n_steps, 2) %/s over the FIFO window
    dt: float = 0.2

    @property
    def errors(self) -> int:
        """Wrong answers over the run."""
        return sum(1 for t in self.trials if not t["correct"])

    def last_error_trial(self) -> int | None:
        """Index of the last wrong answer (None if none)."""
        wrong = [t["trial"] for t in self.trials if not t["correct"]]
        return wrong[-1] if wrong else None

    def accuracy_since(self, t0: float) -> float | None:
        """Fraction of correct answers among trials with t_go >= t0."""
        late = [t["correct"] for t in self.trials if t["t_go"] >= t0]
        return float(np.mean(late)) if late else None


def run_session(
    seed: int,
    minutes: float,
    learner: LearnerParams | None = None,
    protocol: TrialProtocol | None = None,
    tutor: TutorPolicy | None = None,
    snapshot_every: float = 60.0,
    fixed_thresholds: tuple[float, float] | None = None,
    progress: Callable[[float], None] | None = None,
) -> SessionResult:
    """Run one session of ``minutes`` simulated minutes; ``seed`` fixes every random draw.

    ``fixed_thresholds`` holds (theta_hi, theta_lo) constant: the control without rarity.
    ``progress(seconds)`` is called with simulated seconds done, about every simulated minute.
    """
    learner = learner or LearnerParams()
    protocol = protocol or TrialProtocol()
    tutor = tutor or TutorPolicy()
    protocol.validate()
    tutor.validate()
    net = RCHPNetwork(learner, seed=seed)
    if fixed_thresholds is not None:
        net.set_thresholds(*fixed_thresholds, adapt=False)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x7475746F72])))
    dt = learner.dt
    total = int(round(minutes * 60.0 / dt))
    steps = lambda seconds: max(0, int(round(seconds / dt)))  # noqa: E731
    readout_steps = max(1, steps(protocol.readout_window))
    correct = rules.correct_mask()

    out = np.empty((total, learner.n_outputs))
    mod = np.empty(total)
    theta = np.empty((total, 2))
    counts = np.empty((total, 2), dtype=np.int64)
    snap_every = max(1, steps(snapshot_every))
    snap_times, snaps = [0.0], [net.pathways()]

    result = SessionResult(seed=seed, dt=dt)
    events: list[tuple[int, int, int, dict]] = []
    seq = 0

    def push(step: int, kind: int, **data) -> None:
        nonlocal seq
        heapq.heappush(events, (step, kind, seq, data))
        seq += 1

    def interval() -> int:
        return steps(rng.uniform(protocol.interval_min, protocol.interval_max))

    push(interval(), _GO)
    now = 0
    pending_reward = 0.0
    next_progress = steps(60.0)

    def advance_to(target: int) -> None:
        nonlocal now, pending_reward, next_progress
        while now < target:
            stop = min(target, (now // snap_every + 1) * snap_every)
            n = stop - now
            r = np.zeros(n)
            r[0] = pending_reward
            pending_reward = 0.0
            rec = net.advance(n, r)
            out[now:stop], mod[now:stop] = rec.output_activity, rec.modulation
            theta[now:stop], counts[now:stop] = rec.thresholds, rec.counts
            now = stop
            if now % snap_every == 0:
                snap_times.append(now * dt)
                snaps.append(net.pathways())
            if progress is not None and now >= next_progress:
                progress(now * dt)
                next_progress += steps(60.0)

    trial: dict | None = None
    while events:
        step, kind, _, data = heapq.heappop(events)
        if step >= total:
            break
        advance_to(step)
        t = step * dt
        if kind == _GO:
            robot, tutor_move = Move(int(rng.integers(N_MOVES))), Move(int(rng.integers(N_MOVES)))
            trial = {"trial": len(result.trials), "t_go": t, "robot_move": robot.word,
                     "tutor_move": tutor_move.word, "stimulus": stimulus_index(robot, tutor_move)}  # fmt: skip
            push(step + steps(protocol.perception_latency), _INPUT_ON, trial=trial)
            push(step + interval(), _GO)
        elif kind == _INPUT_ON:
            tr = data["trial"]
            net.set_input(tr["stimulus"])
            tr["onset_step"] = step
            push(step + 1 + readout_steps, _DECIDE, trial=tr)
            push(step + steps(protocol.input_duration), _INPUT_OFF, trial=tr)
        elif kind == _DECIDE:
            tr = data["trial"]
            window = out[tr["onset_step"] + 1 : step]
            answer = int(np.argmax(window.mean(axis=0)))
            right = rules.correct_action(tr["stimulus"])
            net.set_action_feedback(answer)
            push(step + steps(protocol.feedback_duration), _FEEDBACK_OFF, trial=tr)
            fb = decide_feedback(tutor, answer == right, t, rng)
            if fb.given:
                push(step + steps(fb.delay), _REWARD, reward=fb.reward)
            pw = net.pathways()
            rate_c, rate_d = net.rates()
            th_hi, th_lo = net.thresholds
            tr.pop("onset_step")
            tr.update(
                answer=Outcome(answer).word, correct_answer=Outcome(right).word,
                correct=bool(answer == right), feedback_given=fb.given, feedback_wrong=fb.wrong,
                delay=round(fb.delay, 4), reward=round(fb.reward, 6), theta_hi=th_hi,
                theta_lo=th_lo, rate_corr=rate_c, rate_decorr=rate_d,
                correct_pathway_mean=float(pw[correct].mean()),
                incorrect_pathway_mean=float(pw[~correct].mean()),
            )  # fmt: skip
            result.trials.append(tr)
        elif kind == _INPUT_OFF:
            if net.active_input == data["trial"]["stimulus"]:
                net.set_input(None)
        elif kind == _FEEDBACK_OFF:
            net.set_action_feedback(None)
        elif kind == _REWARD:
            pending_reward += data["reward"]
    advance_to(total)

    window_steps = len(net.fifo_corr)
    csum = np.cumsum(counts, axis=0)
    lagged = np.vstack([np.zeros((window_steps, 2)), csum[:-window_steps]]) if total > window_steps else 0
    n_in_window = np.minimum(np.arange(1, total + 1), window_steps)[:, None]
    result.rates = (csum - lagged) * 100.0 / (net.n_plastic * n_in_window * dt)
    result.modulation, result.output_activity, result.thresholds = mod, out, theta
    result.snapshot_times, result.pathway_snapshots = np.array(snap_times), np.array(snaps)
    return result
