# The benchmark's headline sweep: five training seeds each of PPO and of SAC and CrossQ on
# the JAX learner (their studies' settings) on the paper-mode randomized scenario and the
# physical mode, a PPO variant trained with the rejection protocol's force pulses drawn into
# its scenario (random amplitude, direction and start), a PPO generalist (4 frames of
# history, trained once on all ten scenarios with the pulses), then every model and the
# reference controllers (the L1-adaptive PID among them) on every registered scenario, 100
# test episodes each.
#   python sweep.py run suites/standard.yml --out results/standard
# Left out (docs/scaling.md): SAC on PyTorch (the same algorithm and settings as sac_jax,
# six times slower) and TQC (tqc_jax reaches 90 % held-out success from more timesteps than
# crossq_jax in the median and in two to three times its time, at the same cost per trial; add it to
# `algorithms` with a 500000-timestep budget to fly it too).
name: standard
training:
  algorithms: [ppo, sac_jax, crossq_jax]
  seeds: [0, 1, 2, 3, 4]
  scenarios: [randomized, physical]
  # Budgets: PPO reaches 90 % held-out success after 1.6-2.0 M timesteps; SAC (JAX) after
  # 0.24-0.94 M, its file's 1.5 M; CrossQ (JAX) after 0.06-0.50 M, every seed by 0.5 M
  # (benchmarks/time_to_success/).
  timesteps: {ppo: 2000000, sac_jax: 1500000, crossq_jax: 500000}
  eval_freq: 100000
  eval_episodes: 20
  checkpoint_freq: 100000
  variants:
    default: {}
    pulses:
      algorithms: [ppo]
      scenario:
        gust_pulse_amplitude: [0, 40]
        gust_pulse_start: [0.5, 4.0]
        gust_pulse_direction: {unit_vector: 0.5}
    generalist:  # the robustness suite's group (0.9 held-out success first at 5.2-6.0 M)
      algorithms: [ppo]
      scenarios: [all-scenarios]
      timesteps: 8000000
      set: [n_envs=40, frame_stack=4]
      scenario:
        gust_pulse_amplitude: [0, 40]
        gust_pulse_start: [0.5, 4.0]
        gust_pulse_direction: {unit_vector: 0.5}
test:
  scenarios: [paper, randomized, nominal, uneven-drainage, physical, physical-calm,
              physical-sea-state-1, physical-sea-state-2, physical-gusty,
              physical-asymmetric-drainage]
  episodes: 100
  seed: 2000000
  gust: standard
controllers: [dob, dob-physical, pid, l1-pid, l1-pid-physical]
retries: 2
