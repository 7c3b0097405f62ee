"""The paper's droplet on a uniform layer: the equilibrium contact angles and energies.

Run: ``python examples/equilibrium.py``. The test suite runs ``main()`` and checks its numbers
(tests/test_examples.py).
"""

import softdrop_cli as sd


def main() -> dict:
    # h = 50 um, G = 1 kPa, gamma_s = 40 mN/m, A = 600 pi um^2, gamma = 64 mN/m (the paper's);
    # the same as sd.load_scene("configs/default.toml")
    scene = sd.paper_scene(tolerance=1e-8)
    eq = sd.equilibrium(scene)
    err = eq.errors()
    print(f"theta_l = {eq.theta_left_deg:.7f} +- {err['theta_left_deg']:.1e} deg")
    print(f"theta_r = {eq.theta_right_deg:.7f} +- {err['theta_right_deg']:.1e} deg")
    print(f"R       = {eq.contact_half_width_um:.5f} um, ridge height "
          f"{eq.ridge_height_left_um:.4f} um")
    print(f"E_total = {eq.energy_total_J_m:.10e} J/m ({eq.status}, {eq.wall_time_s:.2f} s)")
    return {"theta_left_deg": eq.theta_left_deg, "theta_right_deg": eq.theta_right_deg,
            "theta_error_deg": err["theta_left_deg"], "energy_total_J_m": eq.energy_total_J_m,
            "status": eq.status, "record": eq.to_dict()}


if __name__ == "__main__":
    main()
