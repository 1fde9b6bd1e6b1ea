"""The physical mode: a first-principles water exit.

- :mod:`~hauq_env.sim.physical.params`: the hull's fixed geometry and constants
  (:class:`HullParams`);
- :mod:`~hauq_env.sim.physical.hull`: circle-segment geometry of the cross-sections;
- :mod:`~hauq_env.sim.physical.waves`: JONSWAP sea, Airy kinematics;
- :mod:`~hauq_env.sim.physical.gusts`: Dryden turbulence, 1-cosine gusts;
- :mod:`~hauq_env.sim.physical.dynamics`: the rigid body with buoyancy, bays, drag,
  added mass, rotors and sensors, and :data:`PHYSICAL`, its model object.

The names of :mod:`~hauq_env.sim.physical.dynamics` are available from this package.
"""

from hauq_env.sim.physical.dynamics import *  # noqa: F403
from hauq_env.sim.physical.dynamics import __all__ as _dynamics_all
from hauq_env.sim.physical.params import HullParams

__all__ = [*_dynamics_all, "HullParams"]
