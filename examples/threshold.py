"""The threshold gradient: the smallest surface-energy amplitude at which |Delta theta| reaches
the paper's 1.8 deg, on the paper's 1 kPa layer with gamma_s = 40 mN/m.

Run: ``python examples/threshold.py``.
"""

import softdrop_cli as sd


def main() -> dict:
    scene = sd.paper_scene(gradient=sd.Gradient("surface_energy", amplitude=1.0),  # searched
                           tolerance=1e-3)
    thr = sd.threshold(scene)
    print(f"{thr.status}: a = {thr.threshold_amplitude:.5f} {thr.unit} "
          f"({100 * thr.threshold_relative_variation:.3f} % of the mean), max slope "
          f"{thr.threshold_max_slope_per_um:.6f} {thr.unit} per um, Delta theta there "
          f"{thr.delta_theta_at_threshold_deg:.5f} deg, {thr.n_solves} equilibria")
    return {"status": thr.status, "threshold_amplitude": thr.threshold_amplitude,
            "threshold_relative_variation": thr.threshold_relative_variation,
            "threshold_max_slope_per_um": thr.threshold_max_slope_per_um,
            "delta_theta_at_threshold_deg": thr.delta_theta_at_threshold_deg,
            "errors": thr.errors(), "threshold_deg": scene.motion.threshold_deg}


if __name__ == "__main__":
    main()
