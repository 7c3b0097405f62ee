"""Physical parameters of one static scene, in SI units (docs/model.md 1).

The config layer converts user units (um, kPa, mN/m) into these once; everything in
``softdrop_cli.physics`` works from them.
"""

from __future__ import annotations

from dataclasses import dataclass

from .functionals import FUNCTIONALS

#: the functionals the contact angles can minimise (``StaticScene.energy_functional``)
ENERGY_FUNCTIONALS = tuple(FUNCTIONALS)


@dataclass(frozen=True)
class Gradient:
    """A graded substrate property P(x) = P_mean + amplitude * g~(x) ([Gvar], [Yvar]).

    Attributes (SI):
        property: "surface_energy" (P = gamma_s, amplitude in N/m) or "shear_modulus"
            (P = G, amplitude in Pa).
        amplitude: a, in the graded property's SI unit; |a| < P_mean keeps P positive.
        length_m: the profile's length scale L [m].
        profile: "arctan" (the paper's), "tanh" or "linear" (``physics.profiles``).
    """

    property: str
    amplitude: float
    length_m: float
    profile: str = "arctan"


@dataclass(frozen=True)
class StaticScene:
    """A 2D droplet on a uniform incompressible elastic layer bonded at its base.

    Attributes (SI):
        thickness_m: layer thickness h [m].
        shear_modulus_Pa: mean shear modulus G [Pa].
        surface_energy_N_m: mean solid surface energy = surface stress Upsilon [N/m].
        surface_stiffness_k2: dimensionless tangential surface stiffness k^2 (> 0), docs/model.md 3.
        area_m2: droplet cross-sectional area A [m^2].
        surface_tension_N_m: liquid surface tension gamma [N/m].
        gradient: the graded property, or None for a uniform substrate.  The mean values are
            shear_modulus_Pa and surface_energy_N_m.
        energy_functional: the functional the contact angles minimise: "paper" (E_total of
            [Edef], the liquid arc on a flat base; default), "free_energy" (F = E_total - W,
            W the work of the droplet's loads on the surface displacement) or "deformed_arc"
            (E_el + E_solid + gamma L_def, the liquid arc on the deformed surface, exact in
            the geometry); docs/model.md 7.1.
    """

    thickness_m: float
    shear_modulus_Pa: float
    surface_energy_N_m: float
    surface_stiffness_k2: float
    area_m2: float
    surface_tension_N_m: float
    gradient: Gradient | None = None
    energy_functional: str = "paper"
