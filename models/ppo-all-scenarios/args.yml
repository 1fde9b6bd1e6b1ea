algo: ppo
total_timesteps: 8000000
n_envs: null
seed: 0
scenario: all-scenarios
scenario_set:
  gust_pulse_amplitude:
  - 0
  - 40
  gust_pulse_start:
  - 0.5
  - 4.0
  gust_pulse_direction:
    unit_vector: 0.5
run_dir: runs/ppo-all-scenarios
resume: null
device: cpu
hyperparams: null
set:
- n_envs=40
- frame_stack=4
progress: false
force: true
threads: 1
eval_freq: 400000
eval_episodes: 40
checkpoint_freq: 400000
stop_at_success: null
