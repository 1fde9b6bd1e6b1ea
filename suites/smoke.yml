# The smallest sweep: two PPO trials of a few thousand timesteps, one test scenario, one
# controller. CI runs it through a real local Ray cluster:
#   python sweep.py run suites/smoke.yml --out results/smoke
name: smoke
training:
  algorithms: [ppo]
  seeds: [0, 1]
  scenarios: [randomized]
  timesteps: 4096
  eval_freq: 2048
  eval_episodes: 4
  checkpoint_freq: 2048
  set:
    ppo: [n_envs=4, n_steps=256, batch_size=256, n_epochs=2]
test:
  scenarios: [randomized]
  episodes: 4
  seed: 2000000
  gust: standard
controllers: [pid]
retries: 2
