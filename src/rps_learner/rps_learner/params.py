"""Every value of the learning network: those the paper gives, and those it leaves open.

Values from the paper (section II.B-C) are used exactly as given.  Values the paper leaves open
carry the reason for the choice next to them; ``docs/calibration.md`` shows the experiments
behind each and how sensitive the result is to it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from rps_common.records import record_from_mapping

RULES = ("rchp", "hebbian", "eh", "td")  # the learning rules (rps_learner.learners.make_learner)
NETWORK_RULES = ("rchp", "hebbian", "eh")  # those of the network (rps_learner.rchp)
TD_POLICIES = ("softmax", "epsilon")
PARAM_CHOICES = {"rule": RULES, "td_policy": TD_POLICIES}  # the allowed values of the text ones
RENAMED = {"lam": "lambda_", "weight_rate": "weight_dt"}  # former name -> name


@dataclass(frozen=True)
class LearnerParams:
    """Hyper-parameters of the RCHP network.  Times in seconds, rates in % of plastic synapses/s."""

    # --- specified by the paper --------------------------------------------------------------
    n_neurons: int = 800  # N, 800 neurons
    n_excitatory: int = 620  # 620 excitatory, 180 inhibitory
    p_connect: float = 0.1  # each ordered pair connected with probability 0.1
    kappa_exc: float = 1.0  # kappa_j, excitatory (Eq. 5)
    kappa_inh: float = -5.0  # kappa_j, inhibitory (Eq. 5)
    dt: float = 0.2  # s, sampling time = t_pt, the propagation time of Eq. 1
    noise: float = 0.1  # xi_i uniform in [-noise, noise] (Eq. 6)
    alpha: float = 0.1  # RCHP learning rate for rare correlations (Eq. 1)
    beta: float = 0.1  # RCHP learning rate for rare decorrelations (Eq. 1)
    theta_hi0: float = 0.1  # initial theta_hi
    theta_lo0: float = -0.1  # initial theta_lo
    rate_window: float = 10.0  # s, FIFO cq(t) of correlation counts
    mu: float = 0.5  # %/s, target rate of rare correlations
    rate_high: float = 2.5  # %/s = 5 mu: above it a threshold moves to make events rarer
    rate_low: float = 0.1  # %/s = mu / 5: below it a threshold moves back
    eta: float = 0.002  # 1/s, threshold adaptation step
    tau_c: float = 4.0  # s, eligibility trace time constant (Eq. 2)
    tau_m: float = 1.0  # s, modulation time constant (Eq. 4)
    w_max: float = 1.0  # plastic weights saturate in [0, w_max]
    group_size: int = 50  # neurons per input / output group
    n_inputs: int = 9  # input groups I_1..I_9 (Table I)
    n_outputs: int = 3  # output groups A_1..A_3 (i_win, you_win, no_one_wins)
    input_strength: float = 10.0  # S_i of an active input group (Eq. 5)
    action_feedback: float = 1.0  # increase of u of the performing output group

    # --- chosen (the paper leaves these open) -------------------------------------------------
    # The chosen values below come from a seeded random search over all of them at once
    # (``rps-calibrate``, 500 configurations x 2 tuning seeds x 30 min) and a one-at-a-time
    # sensitivity check (docs/calibration.md). Together they are the regime the paper must have run in.
    gamma: float = 0.3  # gain of Eq. 6. Low: the output cells stay in tanh's linear range, so a
    #   pathway of a few rewarded synapses already moves its group's activity, and the readout
    #   sees it; the input group still saturates (tanh 3 = 0.995). 0.2-0.75 all learn (12-15
    #   errors per hour); 0.3 was the search's and is the sensitivity table's best.
    lambda_: float = 0.15  # lambda of Eq. 4: a reward r = 1 lifts m by 0.15; with tau_m = 1 s that
    #   turns a full trace (0.7) into about 0.15 of weight, so one reward gives a pathway a clear
    #   lead without saturating it, and a wrong (or habituated, lighter) touch costs little.
    b: float = 0.0  # baseline modulation of Eq. 4. Zero: any b > 0 multiplies every trace in
    #   the network at every step and is the main source of the weight drift DESIGN.md reports.
    w_exc_init: float = 0.0  # initial plastic weight (all equal). The Matlab code starts at 0:
    #   no pathway is preferred, the first answers are chance, and spontaneous recurrent
    #   excitation starts at zero, so rare correlations are caused by stimuli and actions.
    w_exc_init_spread: float = 0.0  # half-width of a uniform spread around w_exc_init (0 = none)
    w_inh: float = 0.07  # weight of inhibitory -> excitatory synapses at the start (x kappa_inh
    #   = -0.35 each). Weak, so the resting network hardly inhibits an output group fed +1; they
    #   are plastic (below) and grow where inhibition is needed.
    w_to_inh: float = 0.75  # fixed weight of excitatory -> inhibitory synapses: an active input
    #   group (about 5 presynaptic cells per inhibitory cell) recruits the inhibitory population
    #   within one step.
    w_inh_to_inh: float = 0.3  # fixed weight of inhibitory -> inhibitory synapses: the inhibitory
    #   population limits itself, so recruited inhibition stays moderate instead of silencing the
    #   whole network (0: more errors; sensitivity table).
    plastic_from_inhibitory: bool = True  # inhibitory -> excitatory synapses plastic too, as the
    #   paper says ("all excitatory neurons have plastic afferent connections"). This is what makes
    #   the regime work: an input group's self-synapses saturate at 1, but the inhibitory synapses
    #   onto its cells correlate with its activity and grow with every reward (0.07 -> 0.26 in an
    #   hour), so rewarded groups build the inhibition that stops them being attractors, while
    #   inhibition onto silent cells decays (-> 0.003). False: 4x more errors (sensitivity table).
    groups_excitatory: bool = True  # input/output groups drawn from excitatory neurons only:
    #   only excitatory afferents are plastic, so an inhibitory output member could never learn.
    groups_disjoint: bool = True  # no neuron in two groups (12 x 50 = 600 of 620 excitatory):
    #   a neuron shared by two inputs would make their pathways interfere.
    trace_clip: float = 0.7  # |c| <= trace_clip (Matlab clips traces too): 7 events of alpha. In
    #   this regime traces stay below 0.35, so the bound hardly acts (0.35-1.4: within 0.1 error per hour);
    #   it is a guard against runaway correlation, as in the Matlab code.
    m_clip: float = 1.0  # |m| <= m_clip. With lambda 0.15 a reward lifts m by 0.15, so the bound acts
    #   only on bursts of touches (0.5-2 give the same offline runs; Matlab bounds m at 0.5).
    weight_dt: float = 0.2  # s: the Euler step of Eq. 3, dw = weight_dt * m * c, which is the
    #   network step dt (a separate value, so that a sweep can scale the learning rate alone)
    theta_lo_max: float = 0.0  # theta_lo never rises above 0 (a "decorrelation" must be a
    #   negative product); theta_hi likewise never falls below theta_hi_min.
    theta_hi_min: float = 0.0

    # --- the learning rule (docs/learning_rules.md, rps-compare) -----------------------------
    rule: str = "rchp"  # RULES: what enters the eligibility trace of Eq. 2 (rchp: the paper's
    #   rare correlations; hebbian: every pre/post product; eh: exploratory Hebbian), or td, a
    #   tabular learner in place of the network
    hebbian_rate: float = 0.1  # hebbian: c += hebbian_rate v_j(t - dt) v_i(t) at every step.
    #   The best of 0.003-1 on tuning seeds (bench/tune_rules.py): 30 errors/h, 0.03 and 0.3 twice that
    eh_rate: float = 0.3  # eh: c += eh_rate v_j(t - dt) (v_i(t) - vbar_i(t)).  The best of 0.03-10
    #   on tuning seeds (bench/tune_rules.py): 21 errors/h, as 1 but 100 % correct at the end
    eh_tau_v: float = 1.0  # s, eh: vbar is v low-passed over a few steps, so that v - vbar is the
    #   step's exploration (the noise xi) and the answer's onset, as Hoerzer et al.'s short filter
    eh_tau_r: float = 20.0  # s, eh: the reward baseline mbar is m low-passed over a few trials
    #   (one every 6-10 s), so R - Rbar says whether this reward is better than usual
    td_rate: float = 0.6  # td: Q += td_rate e (r - Q) at a reward.  With td_beta, on the plateau of
    #   the tuning grid (bench/tune_rules.py: 0.1-1 x 2-50, 11 errors/h at the best points)
    td_tau_e: float = 4.0  # s, td: the answer's eligibility decays as the network's trace
    #   (tau_c), so both meet the same credit horizon
    td_policy: str = "softmax"  # TD_POLICIES: how td answers from its values
    td_beta: float = 20.0  # td softmax inverse temperature: a learned cell (values near +-1) hardly
    #   ever answers wrong, untried cells (all 0) answer at chance; 50 is no better
    td_epsilon: float = 0.1  # td epsilon-greedy: the fraction of random answers

    def to_dict(self) -> dict[str, Any]:
        """All values as a plain dict (for YAML / JSON)."""
        return asdict(self)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> LearnerParams:
        """Build from a mapping, refusing unknown keys with a message naming them (the former
        names of RENAMED are read as their new ones: checkpoints and files written before)."""
        values = {RENAMED.get(k, k): v for k, v in values.items()}
        return record_from_mapping(cls, values, "learner")

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first parameter out of its range: PARAM_RANGES (the
        ranges the learner node declares too), then the relations between values."""
        for f in fields(self):
            if f.name in PARAM_RANGES:
                lo, hi = PARAM_RANGES[f.name]
                value = getattr(self, f.name)
                if not lo <= value <= hi:
                    raise ValueError(f"learner parameter {f.name}={value!r} must be in [{lo}, {hi}]")
        relations = [
            ("n_excitatory", self.n_excitatory <= self.n_neurons, "<= n_neurons"),
            ("p_connect", self.p_connect > 0.0, "> 0"),
            ("rate_window", self.rate_window >= self.dt, ">= dt"),
            ("rate_low", self.rate_low <= self.rate_high, "<= rate_high"),
            ("w_exc_init", self.w_exc_init <= self.w_max, "<= w_max"),
        ]
        for name, ok, allowed in relations:
            if not ok:
                raise ValueError(f"learner parameter {name}={getattr(self, name)!r} must be {allowed}")
        for name, allowed in PARAM_CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"learner parameter {name}={getattr(self, name)!r} must be one of: "
                                 f"{', '.join(allowed)}")  # fmt: skip
        pool = self.n_excitatory if self.groups_excitatory else self.n_neurons
        need = self.group_size * (self.n_inputs + self.n_outputs)
        if self.groups_disjoint and need > pool:
            raise ValueError(
                f"learner parameter group_size={self.group_size}: {need} disjoint group neurons "
                f"do not fit in {pool} candidate neurons"
            )


# Allowed range of every numeric value, inclusive: the one source of them.  validate() checks
# them, and the learner node declares its parameters with them (a value outside is refused at
# start-up, naming the parameter and the range).
PARAM_RANGES: dict[str, tuple[float, float]] = {
    "n_neurons": (2, 100_000), "n_excitatory": (1, 100_000), "p_connect": (0.0, 1.0),
    "kappa_exc": (0.0, 100.0), "kappa_inh": (-100.0, 0.0), "dt": (0.001, 10.0), "noise": (0.0, 10.0),
    "alpha": (0.0, 10.0), "beta": (0.0, 10.0), "theta_hi0": (-10.0, 10.0), "theta_lo0": (-10.0, 10.0),
    "rate_window": (0.001, 3600.0), "mu": (0.0, 100.0), "rate_high": (0.0, 100.0), "rate_low": (0.0, 100.0),
    "eta": (0.0, 10.0), "tau_c": (0.001, 3600.0), "tau_m": (0.001, 3600.0), "w_max": (0.001, 100.0),
    "group_size": (1, 10_000), "n_inputs": (1, 10_000), "n_outputs": (1, 10_000), "input_strength": (0.0, 1000.0),
    "action_feedback": (0.0, 1000.0), "gamma": (0.001, 100.0), "lambda_": (0.0, 100.0), "b": (-10.0, 10.0),
    "w_exc_init": (0.0, 100.0), "w_exc_init_spread": (0.0, 100.0), "w_inh": (0.0, 100.0),
    "w_to_inh": (0.0, 100.0), "w_inh_to_inh": (0.0, 100.0), "trace_clip": (0.001, 1000.0),
    "m_clip": (0.001, 1000.0), "weight_dt": (0.0, 100.0), "theta_lo_max": (-10.0, 10.0),
    "theta_hi_min": (-10.0, 10.0), "hebbian_rate": (0.0, 100.0), "eh_rate": (0.0, 100.0),
    "eh_tau_v": (0.001, 3600.0), "eh_tau_r": (0.001, 36000.0), "td_rate": (0.0, 1.0), "td_tau_e": (0.001, 3600.0),
    "td_beta": (0.0, 1000.0), "td_epsilon": (0.0, 1.0),
}  # fmt: skip
