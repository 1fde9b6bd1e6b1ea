"""hauq: a Gymnasium benchmark for the water-to-air take-off of a hybrid
aerial-underwater quadrotor.

``import hauq_env`` registers ``HAUQTakeoff-v0`` (single env and native vector
env)::

    import gymnasium as gym
    import hauq_env

    env = gym.make("HAUQTakeoff-v0", scenario="paper")
    env = gym.make("HAUQTakeoff-v0", scenario="physical")   # first-principles water exit
    envs = gym.make_vec("HAUQTakeoff-v0", num_envs=64, vectorization_mode="vector_entry_point")

Subpackages: :mod:`~hauq_env.sim` (physics), :mod:`~hauq_env.scenarios` (what is drawn
per episode), :mod:`~hauq_env.envs` (the envs), :mod:`~hauq_env.evaluation` (the protocol,
metrics and results). Beside them, what every layer above uses: :mod:`~hauq_env.params`
(parameter sets), :mod:`~hauq_env.options` (program options defined once),
:mod:`~hauq_env.fileio` (atomic files, the folder lock), :mod:`~hauq_env.provenance`
(manifests), :mod:`~hauq_env.extras` (the missing-extra error) and
:mod:`~hauq_env.interrupts` (Ctrl-C told apart from an error).
"""

from gymnasium.envs.registration import register, registry

from hauq_env.params import (
    MAX_EPISODE_STEPS,
    RewardParams,
    SimParams,
    TerminationParams,
    VehicleParams,
)
from hauq_env.scenarios import SCENARIOS, PaperScenarioConfig, PhysicalScenarioConfig, make_scenario
from hauq_env.sim.physical.params import HullParams
from hauq_env.sim.termination import TERMINATION_REASONS

__all__ = [
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "RewardParams",
    "SimParams",
    "TerminationParams",
    "VehicleParams",
    "PaperScenarioConfig",
    "PhysicalScenarioConfig",
    "HullParams",
    "SCENARIOS",
    "make_scenario",
    "TERMINATION_REASONS",
]

__version__ = "0.1.0"

ENV_ID = "HAUQTakeoff-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="hauq_env.envs.takeoff:HAUQTakeoffEnv",
        vector_entry_point="hauq_env.envs.vector:HAUQTakeoffVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
