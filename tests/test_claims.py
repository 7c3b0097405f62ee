"""The paper's claims that hold in our computation, asserted on computed numbers with the paper's
parameters (docs/model.md 1).  Claims that do not hold are reported (README, figures/REPORT.md), not
asserted: see the reproduction table."""

import math

from softdrop_cli.physics.asymmetry import threshold_gradient
from softdrop_cli.physics.params import Gradient, StaticScene

PAPER = dict(thickness_m=50e-6, surface_stiffness_k2=1.0, area_m2=600 * math.pi * 1e-12,
             surface_tension_N_m=0.064)


def test_surface_energy_gradient_is_more_effective_than_stiffness_gradient():
    """Discussion: 'the shear modulus gradient is less effective than the surface energy
    gradient in driving the contact-angle asymmetry to the threshold' (G = 1 kPa, gamma_s =
    40 mN/m, L = 50 um): the surface-energy gradient reaches 1.8 deg at ~2 % variation, the
    stiffness gradient not even at |a| -> G."""
    se = StaticScene(shear_modulus_Pa=1000.0, surface_energy_N_m=0.04,
                     gradient=Gradient("surface_energy", 0.004, 50e-6), **PAPER)
    st = StaticScene(shear_modulus_Pa=1000.0, surface_energy_N_m=0.04,
                     gradient=Gradient("shear_modulus", 100.0, 50e-6), **PAPER)
    r_se = threshold_gradient(se, 1.8, tolerance=1e-4)
    r_st = threshold_gradient(st, 1.8, tolerance=1e-4)
    assert r_se.status == "ok" and r_se.threshold_relative_variation < 0.05
    assert r_st.status == "no_threshold_in_range"
