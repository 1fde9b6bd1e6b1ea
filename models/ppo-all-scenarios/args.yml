algo: ppo
total_timesteps: 10000000
n_envs: 40
seed: 0
scenario: all-scenarios
scenario_set:
  gust_pulse_amplitude:
  - 0
  - 40
  gust_pulse_start:
  - 0.5
  - 4
  gust_pulse_direction:
    unit_vector: 0.5
run_dir: runs/ppo-all-scenarios
resume: null
device: cpu
hyperparams: null
set:
- frame_stack=4
progress: false
force: false
threads: 1
eval_freq: 200000
eval_episodes: 40
checkpoint_freq: 200000
stop_at_success: null
