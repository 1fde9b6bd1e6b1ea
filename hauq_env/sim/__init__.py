"""Physics: pure functions over batched arrays, compiled with numba; no gym import.

- :mod:`~hauq_env.sim.jit`: compile options and the content-keyed kernel cache;
- :mod:`~hauq_env.sim.layout`: named layouts (names -> offsets) shared by Python and kernels;
- :mod:`~hauq_env.sim.state`: the rigid-body state layout both models share;
- :mod:`~hauq_env.sim.rotations`, :mod:`~hauq_env.sim.mixer`: attitude maths, the X mixer
  and the action <-> rotor force map;
- :mod:`~hauq_env.sim.integrator`: the one RK4 integrator, compiled per model;
- :mod:`~hauq_env.sim.model`: the interface both models implement;
  :mod:`~hauq_env.sim.termination`: the reasons an episode ends;
- :mod:`~hauq_env.sim.paper`: the paper's lumped model;
- :mod:`~hauq_env.sim.physical`: the first-principles physical mode.
"""
