"""Reference controllers and the policy registry.

Every policy follows stable-baselines3's protocol
``predict(observation, state=None, episode_start=None, deterministic=True) ->
(action, state)`` and sees only the env's observation and the nominal model.

- :mod:`baselines.common`: what the controllers share (nominal model, observation
  parsing, reference, command filter, allocation);
- :mod:`baselines.dob`: the paper's disturbance-observer controller (``dob``, its
  ablations, ``dob-physical``); :mod:`baselines.pid`: the cascaded PID;
  :mod:`baselines.l1`: the PID with L1-adaptive augmentation (``l1-pid``,
  ``l1-pid-physical``);
- :mod:`baselines.floors`: ``zero`` and ``random``, the sanity floors;
- :mod:`baselines.loop_analysis`: attitude-loop decay rate on a pitch rig;
- :mod:`baselines.registry`: :data:`POLICIES`, every policy by name, and plug-ins.
"""

from __future__ import annotations

from baselines.common import Controller, NominalModel
from baselines.dob import PHYSICAL_DOB_GAINS, DOBController, DOBGains
from baselines.floors import RandomPolicy, ZeroPolicy
from baselines.pid import PIDController, PIDGains
from baselines.registry import POLICIES, PolicySpec, make_policy, policy_spec, register_policy

__all__ = [
    "POLICIES",
    "PolicySpec",
    "make_policy",
    "policy_spec",
    "register_policy",
    "ZeroPolicy",
    "RandomPolicy",
    "NominalModel",
    "Controller",
    "DOBController",
    "DOBGains",
    "PHYSICAL_DOB_GAINS",
    "PIDController",
    "PIDGains",
]
