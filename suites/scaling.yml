# A small sweep for measuring how a sweep spreads over CPUs (docs/scaling.md): four PPO
# trials of 300 k timesteps, two test scenarios, one controller. Run it at 1 and 2 CPUs
# into fresh folders and compare the wall times with benchmarks/sweep_cost.py's projection:
#   python sweep.py run suites/scaling.yml --out results/scaling-1 --num-cpus 1
#   python sweep.py run suites/scaling.yml --out results/scaling-2 --num-cpus 2
name: scaling
training:
  algorithms: [ppo]
  seeds: [0, 1, 2, 3]
  scenarios: [randomized]
  timesteps: 300000
  eval_freq: 100000
  eval_episodes: 20
  checkpoint_freq: 100000
test:
  scenarios: [randomized, physical]
  episodes: 20
  seed: 2000000
  gust: standard
controllers: [pid]
