"""The physical mode: a first-principles water exit.

- :mod:`~hauq_env.sim.physical.params`: the hull's fixed geometry and constants
  (:class:`HullParams`);
- :mod:`~hauq_env.sim.physical.hull`: circle-segment geometry of the cross-sections;
- :mod:`~hauq_env.sim.physical.waves`: JONSWAP sea, Airy kinematics;
- :mod:`~hauq_env.sim.physical.gusts`: Dryden turbulence, 1-cosine gusts;
- :mod:`~hauq_env.sim.physical.layout`: state, parameter, noise and scratch layouts;
- :mod:`~hauq_env.sim.physical.strips`: the hull's strips in the water (buoyancy, drag,
  added mass, wave forcing);
- :mod:`~hauq_env.sim.physical.bays`: the flooded bays (mass properties, buoyancy,
  drainage);
- :mod:`~hauq_env.sim.physical.rotors`: rotor lag, immersion loss, water effect;
- :mod:`~hauq_env.sim.physical.sensors`: sensor noise on the observation;
- :mod:`~hauq_env.sim.physical.dynamics`: the rigid body assembled from those parts, the
  integrators, the between-step updates and :data:`PHYSICAL`, its model object.

The names of :mod:`~hauq_env.sim.physical.dynamics` are available from this package.
"""

from hauq_env.sim.physical.dynamics import *  # noqa: F403
from hauq_env.sim.physical.dynamics import __all__ as _dynamics_all
from hauq_env.sim.physical.params import HullParams

__all__ = [*_dynamics_all, "HullParams"]
