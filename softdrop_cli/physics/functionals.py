"""The energy functionals the contact angles can minimise (docs/model.md 7.1), in one table.

Each functional is a sum of the energies every state already has: E_el (the elastic energy),
E_solid (the solid surface energy [Esurf]), gamma L_drop (the liquid arc on a flat base), W (the
work of the droplet's loads on the surface displacement, ``work``) and gamma L_def (the liquid arc
on the deformed surface).  A new functional is one row of ``FUNCTIONALS``; ``uses_work`` and
``uses_deformed_arc`` say which of the dearer parts it needs (a load basis computes them only
then).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Functional:
    """One energy functional: its ``name`` (the value of ``[model] energy``), a short
    ``description`` for messages, ``combine(e_el, e_solid, e_liquid, work, e_liquid_deformed)``
    and the dearer parts it needs (the others arrive as nan)."""

    name: str
    description: str
    combine: Callable[[float, float, float, float, float], float]
    uses_work: bool = False
    uses_deformed_arc: bool = False

    def value(self, e_elastic: float, e_solid: float, e_liquid: float,
              work: float = float("nan"), e_liquid_deformed: float = float("nan")) -> float:
        """The functional from the parts (nondimensional or in J/m alike)."""
        return self.combine(e_elastic, e_solid, e_liquid, work, e_liquid_deformed)


FUNCTIONALS = {f.name: f for f in (
    # [Edef]: the liquid arc on a flat base (the paper's, the default)
    Functional("paper", "E_total", lambda el, so, li, w, ld: el + so + li),
    # F = E_total - W: the work of the loads counted to the order of the linear theory
    Functional("free_energy", "the free energy F = E_total - W",
               lambda el, so, li, w, ld: (el + so + li) - w, uses_work=True),
    # the liquid arc computed exactly on the deformed surface
    Functional("deformed_arc", "E_el + E_solid + gamma L_def",
               lambda el, so, li, w, ld: el + so + ld, uses_deformed_arc=True),
)}


def energy_functional(name: str) -> Functional:
    """The functional called ``name``; ValueError naming the allowed ones otherwise."""
    try:
        return FUNCTIONALS[name]
    except KeyError:
        raise ValueError(f"energy functional {name!r}: allowed "
                         f"{', '.join(FUNCTIONALS)}") from None


__all__ = ["Functional", "FUNCTIONALS", "energy_functional"]
