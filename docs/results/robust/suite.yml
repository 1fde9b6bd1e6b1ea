# Robustness across both physics models (the three rows of the robustness targets):
# PPO trained once on every registered scenario in turn (the all-scenarios mixture), with
# the rejection protocol's force pulses drawn into its episodes and an observation history
# of 4 frames; against the reference controllers, the L1-adaptive PID among them, on the ten
# scenarios' test episodes. (The same learner without history, on one model at a time, is
# the standard suite's pulses variant.)
#   python sweep.py run suites/robust.yml --out results/robust
name: robust
training:
  algorithms: [ppo]
  seeds: [0, 1, 2, 3, 4]
  scenarios: [all-scenarios]
  timesteps: 8000000
  eval_freq: 400000
  eval_episodes: 40
  checkpoint_freq: 400000
  set:
    ppo: [n_envs=40]
  variants:
    history:
      set: [frame_stack=4]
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
