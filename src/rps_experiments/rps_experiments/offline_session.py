"""One simulated teaching session without middleware (paper section III, Fig. 6).

The learner is the node's own core, :class:`LearnerLoop`, fed the events the ROS graph would
deliver: the robot's move at "go", the tutor's move one perception latency later, and the
tutor's reward after its delay.  Only the world (the tutor's moves, its judgement and the clock)
is simulated here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from rps_common.protocol import TrialProtocol
from rps_common.vocabulary import Outcome
from rps_learner.learner_loop import LearnerLoop
from rps_learner.learners import Learner, make_learner
from rps_learner.params import NETWORK_RULES, LearnerParams
from rps_tutor_sim.tutor_policy import Feedback, TutorPolicy, decide_feedback

from rps_experiments.tasks import TASKS, Task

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
    task: Task | str = "rps",
) -> SessionResult:
    """Run one session of ``minutes`` simulated minutes; ``seed`` fixes every random draw.

    ``learner.rule`` picks the learning rule (rps_learner.learners) and ``task`` what the tutor
    judges by (rps_experiments.tasks).  ``fixed_thresholds`` holds (theta_hi, theta_lo) constant:
    the control without rarity (a network rule's).
    """
    task = TASKS[task] if isinstance(task, str) else task
    learner = task.learner_params(learner or LearnerParams())
    protocol = protocol or TrialProtocol()
    tutor = tutor or TutorPolicy()
    protocol.validate()
    tutor.validate()
    net = make_learner(learner, seed=seed)
    if fixed_thresholds is not None:
        if learner.rule not in NETWORK_RULES:
            raise ValueError(f"fixed thresholds are the network's; rule {learner.rule!r} has none")
        net.set_thresholds(*fixed_thresholds, adapt=False)
    loop = LearnerLoop(net, protocol)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x7475746F72])))
    dt = learner.dt
    total = int(round(minutes * 60.0 / dt))
    steps = lambda seconds: max(0, int(round(seconds / dt)))  # noqa: E731

    out = np.empty((total, learner.n_outputs))
    mod = np.empty(total)
    theta = np.empty((total, 2))
    counts = np.empty((total, 2), dtype=np.int64)
    snap_every = max(1, steps(snapshot_every))
    snap_times, snaps = [0.0], [net.pathways()]
    result = SessionResult(seed=seed, dt=dt)

    def interval() -> int:
        return steps(rng.uniform(protocol.interval_min, protocol.interval_max))

    next_go = interval()
    seen: list[tuple[int, int]] = []  # (step, tutor move): the camera's sighting, after the latency
    rewards: list[tuple[int, float]] = []  # (step, signed reward): a touch, after the tutor's delay
    trial: dict | None = None
    now = 0
    while now < total:
        due = [next_go, total, (now // snap_every + 1) * snap_every]
        due += [s for s, _ in seen] + [s for s, _ in rewards]
        if loop.answer_due is not None:
            due.append(loop.answer_due)  # a reward without delay lands at the answer's own step
        stop = min(due)
        answers, rec = loop.run(stop - now)
        out[now:stop], mod[now:stop] = rec.output_activity, rec.modulation
        theta[now:stop], counts[now:stop] = rec.thresholds, rec.counts
        now = stop
        if now % snap_every == 0:
            snap_times.append(now * dt)
            snaps.append(net.pathways())
        if now == total:
            break  # an event due at the end falls outside the session
        for answer in answers:
            right = task.correct_action(answer.stimulus, now * dt, total * dt)
            fb = decide_feedback(tutor, answer.action == right, now * dt, rng)
            if not task.feedback_on(now * dt):
                fb = Feedback(given=False, wrong=False, delay=fb.delay, reward=0.0)  # the draws stay the same
            if fb.given:
                rewards.append((now + steps(fb.delay), fb.reward))
            _record_answer(trial, answer.action, right, fb, net, task.correct_mask(now * dt, total * dt))
            result.trials.append(trial)
        for r in [r for s, r in rewards if s == now]:
            loop.on_reward(r)
        rewards = [(s, r) for s, r in rewards if s != now]
        if now == next_go:
            robot, tutor_move = int(rng.integers(task.n_moves)), int(rng.integers(task.n_moves))
            trial = {"trial": len(result.trials), "t_go": now * dt, "robot_move": task.moves[robot],
                     "tutor_move": task.moves[tutor_move], "stimulus": task.stimulus(robot, tutor_move)}  # fmt: skip
            loop.on_robot_move(robot)
            seen.append((now + steps(protocol.perception_latency), tutor_move))
            next_go = now + interval()
        for move in [m for s, m in seen if s == now]:
            loop.on_tutor_move(move)
        seen = [(s, m) for s, m in seen if s != now]

    window_steps = max(1, int(round(learner.rate_window / dt)))  # the network's FIFO
    csum = np.cumsum(counts, axis=0)
    lagged = np.vstack([np.zeros((window_steps, 2)), csum[:-window_steps]]) if total > window_steps else 0
    n_in_window = np.minimum(np.arange(1, total + 1), window_steps)[:, None]
    result.rates = (csum - lagged) * 100.0 / (max(net.n_plastic, 1) * n_in_window * dt)
    result.modulation, result.output_activity, result.thresholds = mod, out, theta
    result.snapshot_times, result.pathway_snapshots = np.array(snap_times), np.array(snaps)
    return result


def _record_answer(trial: dict, answer: int, right: int, fb: Feedback, net: Learner,
                   correct: np.ndarray) -> None:  # fmt: skip
    """Fill in a trial's answer, feedback and the network's state at the answer."""
    pw = net.pathways()
    rate_c, rate_d = net.rates()
    th_hi, th_lo = net.thresholds
    trial.update(
        answer=Outcome(answer).word, correct_answer=Outcome(right).word,
        correct=bool(answer == right), feedback_given=fb.given, feedback_wrong=fb.wrong,
        delay=round(fb.delay, 4), reward=round(fb.reward, 6), theta_hi=th_hi,
        theta_lo=th_lo, rate_corr=rate_c, rate_decorr=rate_d,
        correct_pathway_mean=float(pw[correct].mean()),
        incorrect_pathway_mean=float(pw[~correct].mean()),
    )  # fmt: skip
