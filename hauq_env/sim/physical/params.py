"""Fixed parameters of the physical mode: hull geometry, hydrodynamic and rotor
constants (frozen, validated, SI units). ``docs/physical-mode.md``.

What varies per episode (buoyancy ratio, drag coefficients, hole areas, sea
state, gusts, motor lag, ...) is in :mod:`hauq_env.scenarios.physical`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hauq_env.params import check_range
from hauq_env.sim.physical.layout import MAX_STRIPS

__all__ = ["HullParams"]


@dataclass(frozen=True)
class HullParams:
    """Hull, bays and rotor mounting of the physical mode.

    Body frame FLU with its origin at the dry centre of mass (the point whose
    position the env reports and the target refers to). The hull axis runs
    along body x, ``axis_depth`` below the origin; the rotor plane is
    ``rotor_height`` above it.

    Attributes:
        radius: hull radius R [m].
        length: hull length L [m].
        n_strips: strips of the strip theory (N_s).
        bay_radius: inner radius of each flooded bay r_i [m].
        bay_length: length of each bay [m].
        bay_center: |x| of the two bay centres (front +, rear -) [m].
        axis_depth: distance of the hull axis below the dry centre of mass d_h [m].
        rotor_height: height of the rotor plane above the dry centre of mass [m].
        cross_added_mass: factor on rho pi R^2 per unit length (cross-flow) [-].
        axial_added_mass: k1 of the axial added mass k1 rho V_env [-] (prolate
            spheroid of L/D 6.7: 0.039).
        linear_damping: linear drag in water, times the submerged fraction [N s/m].
        angular_damping: linear rotational damping in water, times the submerged
            fraction [N m s].
        air_drag_area: C_d A of the whole vehicle in air [m^2].
        air_density: rho_a [kg/m^3].
        drain_smoothing: epsilon of the smoothed square root of the Torricelli law [m].
        immersion_band: delta of the rotor-immersion thrust ramp [m].
        rotor_radius: R_p, propeller radius (water-effect gain) [m].
        max_immersion_time: a rotor under the surface longer than this ends the
            episode [s].
        min_section_cos: floor of c_theta, the cosine that converts vertical
            distances into section-plane ones [-].
        added_mass_rate: include the exit term ``-m_A' nu_r`` of the changing added
            mass (the spec leaves it off by default).
        linearized_waves: in a sea with waves, sum the wave components once per control
            step at each strip, bay and rotor point and use their first-order
            expansion (in position, depth and time) for the step's RK4 stages; False
            sums them at every stage (4 x the sub-steps). Hulls of more than
            ``MAX_LINEARIZED_STRIPS`` (64) strips always sum them in full.
    """

    radius: float = 0.06
    length: float = 0.80
    n_strips: int = 16
    bay_radius: float = 0.057
    bay_length: float = 0.098
    bay_center: float = 0.33
    axis_depth: float = 0.224
    rotor_height: float = 0.626
    cross_added_mass: float = 1.0
    axial_added_mass: float = 0.039
    linear_damping: float = 5.0
    angular_damping: float = 0.2
    air_drag_area: float = 0.12
    air_density: float = 1.225
    drain_smoothing: float = 1e-3
    immersion_band: float = 0.03
    rotor_radius: float = 0.2
    max_immersion_time: float = 0.1
    min_section_cos: float = 0.2
    added_mass_rate: bool = False
    linearized_waves: bool = True

    def __post_init__(self) -> None:
        pos = {"low_inclusive": False}
        check_range("radius", self.radius, 0.0, **pos)
        check_range("length", self.length, 2.0 * self.radius, **pos)
        check_range("n_strips", self.n_strips, 2, MAX_STRIPS)
        if int(self.n_strips) != self.n_strips:
            raise ValueError(f"n_strips={self.n_strips!r} must be an integer in [2, {MAX_STRIPS}]")
        check_range("bay_radius", self.bay_radius, 0.0, self.radius, low_inclusive=False)
        check_range("bay_length", self.bay_length, 0.0, 0.5 * self.length, **pos)
        check_range("bay_center", self.bay_center, 0.5 * self.bay_length,
                    0.5 * (self.length - self.bay_length))
        check_range("axis_depth", self.axis_depth, 0.0)
        check_range("rotor_height", self.rotor_height, 0.0)
        for name in ("cross_added_mass", "axial_added_mass", "linear_damping",
                     "angular_damping", "air_drag_area", "air_density"):
            check_range(name, getattr(self, name), 0.0)
        check_range("drain_smoothing", self.drain_smoothing, 0.0, 0.01, **pos)
        check_range("immersion_band", self.immersion_band, 0.0, 1.0, **pos)
        check_range("rotor_radius", self.rotor_radius, 0.0, 1.0, **pos)
        check_range("max_immersion_time", self.max_immersion_time, 0.0, **pos)
        check_range("min_section_cos", self.min_section_cos, 0.0, 1.0, **pos)
        for name in ("added_mass_rate", "linearized_waves"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}={getattr(self, name)!r} must be True or False")

    @property
    def envelope_volume(self) -> float:
        """V_env = pi R^2 L [m^3]."""
        return math.pi * self.radius**2 * self.length

    @property
    def bay_volume(self) -> float:
        """Volume of one bay, pi r_i^2 L_bay [m^3]."""
        return math.pi * self.bay_radius**2 * self.bay_length

    @property
    def solid_volume(self) -> float:
        """Sealed volume V_s = V_env - 2 V_bay [m^3]."""
        return self.envelope_volume - 2.0 * self.bay_volume

    def strip_centers(self) -> np.ndarray:
        """Body x of the strip centres ``(n_strips,)`` [m]."""
        dx = self.length / self.n_strips
        return -0.5 * self.length + dx * (np.arange(self.n_strips) + 0.5)

    def strip_bay_fractions(self) -> np.ndarray:
        """Fraction of each strip's length that is a flooded bay ``(n_strips,)``."""
        dx = self.length / self.n_strips
        lo = self.strip_centers() - 0.5 * dx
        frac = np.zeros(self.n_strips)
        for c in (self.bay_center, -self.bay_center):
            a, b = c - 0.5 * self.bay_length, c + 0.5 * self.bay_length
            frac += np.clip(np.minimum(lo + dx, b) - np.maximum(lo, a), 0.0, None) / dx
        return frac
