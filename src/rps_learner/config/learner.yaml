# Parameters of `ros2 run rps_learner learner` (every model value; the reasons for the chosen ones
# are next to them in src/rps_learner/rps_learner/params.py, the experiments in docs/calibration.md).
learner:
  ros__parameters:
    seed: 0
    pathways_every: 1.0
    checkpoint_path: ""   # the session script sets it (the run's folder)
    resume: false
    input_duration: 2.2
    readout_window: 1.0
    feedback_duration: 2.6
    n_neurons: 800
    n_excitatory: 620
    p_connect: 0.1
    kappa_exc: 1.0
    kappa_inh: -5.0
    dt: 0.2
    noise: 0.1
    alpha: 0.1
    beta: 0.1
    theta_hi0: 0.1
    theta_lo0: -0.1
    rate_window: 10.0
    mu: 0.5
    rate_high: 2.5
    rate_low: 0.1
    eta: 0.002
    tau_c: 4.0
    tau_m: 1.0
    w_max: 1.0
    group_size: 50
    n_inputs: 9
    n_outputs: 3
    input_strength: 10.0
    action_feedback: 1.0
    gamma: 0.3
    lambda_: 0.15
    b: 0.0
    w_exc_init: 0.0
    w_exc_init_spread: 0.0
    w_inh: 0.07
    w_to_inh: 0.75
    w_inh_to_inh: 0.3
    plastic_from_inhibitory: true
    groups_excitatory: true
    groups_disjoint: true
    trace_clip: 0.7
    m_clip: 1.0
    weight_dt: 0.2
    theta_lo_max: 0.0
    theta_hi_min: 0.0
    rule: rchp            # rchp | hebbian | eh | td (docs/learning_rules.md)
    hebbian_rate: 0.1
    eh_rate: 0.3
    eh_tau_v: 1.0
    eh_tau_r: 20.0
    td_rate: 0.6
    td_tau_e: 4.0
    td_policy: softmax    # softmax | epsilon
    td_beta: 20.0
    td_epsilon: 0.1
