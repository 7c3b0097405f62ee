"""The steady speed of the droplet on a power-law viscoelastic layer (t_v = 0.03 s, n = 2/3)
with a 10 % surface-energy gradient: where the released energy balances the dissipation.

Run: ``python examples/velocity.py``.
"""

import softdrop_cli as sd


def main() -> dict:
    scene = sd.paper_scene(gradient=sd.Gradient("surface_energy", relative_variation=0.1),
                           tolerance=1e-3)
    v = sd.velocity(scene)
    print(f"{v.status}: v = {v.velocity_um_s:.5g} +- {v.errors()['velocity_um_s']:.1e} um/s "
          f"along {v.direction:+d} x")
    print(f"  release {v.energy_release_rate_W_m:.6e} W/m = dissipation "
          f"{v.dissipation_W_m:.6e} W/m (rate of work of the loads "
          f"{v.dissipation_work_rate_W_m:.6e} W/m)")
    print(f"  Delta theta at rest {v.delta_theta_deg:.4f} deg, force {v.driving_force_N_m:.4e} N/m")
    return {"status": v.status, "velocity_um_s": v.velocity_um_s, "direction": v.direction,
            "energy_release_rate_W_m": v.energy_release_rate_W_m,
            "dissipation_W_m": v.dissipation_W_m,
            "dissipation_work_rate_W_m": v.dissipation_work_rate_W_m,
            "delta_theta_deg": v.delta_theta_deg, "errors": v.errors()}


if __name__ == "__main__":
    main()
