"""A small sweep: Delta theta over three surface-energy gradients, run on worker processes into
HDF5, read back with xarray and plotted.

Run: ``python examples/sweep.py [OUT_DIR]`` (default: a temporary directory); writes
``asymmetry.h5`` (with its journal) and ``asymmetry.png`` there.
"""

import sys
import tempfile
from pathlib import Path

import softdrop_cli as sd

GRID = """\
[sweep]
kind = "asymmetry"
name = "example"

[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0

[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0

[gradient]
property = "surface_energy"
relative_variation = [-0.04, 0.0, 0.04]

[numerics]
tolerance = 1e-4
"""


def main(out_dir=None) -> dict:
    out_dir = Path(out_dir or tempfile.mkdtemp(prefix="softdrop-example-"))
    grid_file = out_dir / "asymmetry.toml"
    grid_file.write_text(GRID)
    out = out_dir / "asymmetry.h5"
    report = sd.run_sweep(grid_file, out, workers=1, force=True)
    print(f"{report.n_points} points in {report.wall_time_s:.1f} s -> {out}")

    ds = sd.open_sweep(out)                            # an xarray.Dataset
    dtheta = ds["delta_theta_deg"]
    print(ds["delta_theta_deg"].to_series())

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.errorbar(ds["relative_variation"], dtheta, yerr=ds["delta_theta_deg_error"], marker="o")
    ax.set_xlabel("a / mean")
    ax.set_ylabel(f"Delta theta ({dtheta.attrs['units']})")
    fig.tight_layout()
    fig.savefig(out_dir / "asymmetry.png")
    plt.close(fig)
    return {"relative_variation": [float(x) for x in ds["relative_variation"]],
            "delta_theta_deg": [float(x) for x in dtheta],
            "status": [int(s) for s in ds["status"]], "kind": ds.attrs["sweep_kind"],
            "file": out, "figure": out_dir / "asymmetry.png", "grid": GRID}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
