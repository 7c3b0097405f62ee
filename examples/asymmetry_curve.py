"""The contact-angle asymmetry Delta theta = theta_r - theta_l against a graded surface energy.

A surface-energy gradient of amplitude a = rv x 40 mN/m on the paper's 1 kPa layer; the curve
is odd in a (the mirror image x -> -x swaps the contact lines). Run:
``python examples/asymmetry_curve.py``.
"""

import softdrop_cli as sd


def main() -> dict:
    scene = sd.paper_scene(gradient=sd.Gradient("surface_energy", relative_variation=0.05),
                           numerics=sd.Numerics(tolerance=1e-4))
    curve = sd.asymmetry(scene, [-0.05, 0.0, 0.05])
    for p in curve.points:
        print(f"a/mean = {p.relative_variation:+.2f}: Delta theta = {p.delta_theta_deg:+.6f} "
              f"+- {p.errors()['delta_theta_deg']:.1e} deg ({p.gradient_model_used} model)")
    return {"relative_variation": curve.relative_variation,
            "delta_theta_deg": curve.delta_theta_deg,
            "delta_theta_error_deg": [p.errors()["delta_theta_deg"] for p in curve.points],
            "status": [p.status for p in curve.points]}


if __name__ == "__main__":
    main()
