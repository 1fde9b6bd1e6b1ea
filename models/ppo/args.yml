algo: ppo
total_timesteps: 3000000
n_envs: null
seed: 2
scenario: randomized
run_dir: runs/ppo/s2_ent005
resume: null
device: cpu
hyperparams: null
set:
- ent_coef=0.005
progress: false
force: true
threads: 1
eval_freq: 250000
eval_episodes: 20
checkpoint_freq: 200000
