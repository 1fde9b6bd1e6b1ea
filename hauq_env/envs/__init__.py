"""The env layer: the batched simulation, the task, the Gymnasium envs and rendering.

- :mod:`~hauq_env.envs.simulation`: :class:`TakeoffSimulation`, the batched state, time,
  episode draws and noise that both envs wrap;
- :mod:`~hauq_env.envs.task`: observation, reward and termination (compiled);
  :mod:`~hauq_env.envs.fused`: the whole control step as one compiled call per model;
- :mod:`~hauq_env.envs.history`: observation history (the last k frames);
  :mod:`~hauq_env.envs.mixed`: envs that fly the scenarios of a mixture in turn;
- :mod:`~hauq_env.envs.spaces`, :mod:`~hauq_env.envs.info`: spaces and ``info`` dicts;
- :mod:`~hauq_env.envs.takeoff`: the single env; :mod:`~hauq_env.envs.vector`: the
  native vector env;
- :mod:`~hauq_env.envs.rendering`: the ``rgb_array`` side view;
- :mod:`~hauq_env.envs.warm`: compiling the kernels before the processes that use them.
"""

from hauq_env.envs.takeoff import HAUQTakeoffEnv
from hauq_env.envs.vector import HAUQTakeoffVectorEnv

__all__ = ["HAUQTakeoffEnv", "HAUQTakeoffVectorEnv"]
