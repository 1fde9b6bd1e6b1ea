"""The rigid-body state both physics models share: its first 13 columns.

Position and velocity of the body reference point in the world frame (z up) [m],
[m/s]; unit quaternion body -> world ``(w, x, y, z)``; body rates in the body frame
[rad/s]. A model's state may extend this layout (:meth:`Layout.extend`).
"""

from __future__ import annotations

from hauq_env.sim.layout import Layout

__all__ = ["RIGID_BODY", "POS", "VEL", "QUAT", "RATE", "RIGID_BODY_DIM",
           "POS0", "VEL0", "QUAT0", "RATE0"]

RIGID_BODY = Layout(("position", 3), ("velocity", 3), ("quaternion", 4), ("body_rates", 3))
#: Named state slices.
POS, VEL, QUAT, RATE = (RIGID_BODY[k] for k in RIGID_BODY)
#: First column of each block (constants for the kernels).
POS0, VEL0, QUAT0, RATE0 = POS.start, VEL.start, QUAT.start, RATE.start
RIGID_BODY_DIM = RIGID_BODY.size
