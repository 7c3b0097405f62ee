"""softdrop: a 2D droplet on a soft elastic layer graded in surface energy or stiffness.

The statics (equilibrium contact angles, energies, the wetting ridge), the contact-angle
asymmetry and the threshold gradient, and the steady speed on a viscoelastic layer, following
Bardall, Chen, Daniels and Shearer, *Gradient Induced Droplet Motion Over Soft Solids*
(docs/model.md, docs/method.md).

Use it as::

    import softdrop_cli as sd

    scene = sd.paper_scene(gradient=sd.Gradient("surface_energy", relative_variation=0.1),
                           tolerance=1e-4)
    eq = sd.equilibrium(scene)
    eq.delta_theta_deg, eq.errors()["delta_theta_deg"]        # deg
    sd.threshold(scene).threshold_relative_variation          # a / mean at 1.8 deg
    ds = sd.open_sweep("out/fig_dalpha_surface_energy.h5")    # xarray.Dataset

Scenes: :class:`Scene` (keywords in user units, or :func:`load_scene` of a TOML file),
:class:`Gradient`, :class:`Numerics`, :class:`Model` (``[model] energy``: the paper's
functional or the free energy). Solvers: :func:`equilibrium`, :func:`evaluate`,
:func:`asymmetry`, :func:`threshold`, :func:`velocity`; their records
(:mod:`softdrop_cli.records`) have ``.to_dict()``, exactly the ``softdrop ... --json`` output.
Sweeps: :func:`load_grid`, :func:`run_sweep`, :func:`open_sweep`. Every output field is
described once, in :mod:`softdrop_cli.schema`.
"""

__version__ = "0.1.0"

from softdrop_cli.api import (  # noqa: E402
    asymmetry,
    equilibrium,
    evaluate,
    load_grid,
    load_scene,
    open_sweep,
    paper_scene,
    run_sweep,
    threshold,
    velocity,
)
from softdrop_cli.config import (ConfigError, Gradient, Model, Numerics, Scene,  # noqa: E402
                                 parse_scene)
from softdrop_cli.records import (  # noqa: E402
    AsymmetryPoint,
    AsymmetryRecord,
    StateRecord,
    ThresholdRecord,
    VelocityRecord,
)

__all__ = [
    "__version__",
    # scenes
    "Scene", "Gradient", "Numerics", "Model", "ConfigError", "load_scene", "parse_scene", "paper_scene",
    # solvers
    "equilibrium", "evaluate", "asymmetry", "threshold", "velocity",
    # records
    "StateRecord", "AsymmetryPoint", "AsymmetryRecord", "ThresholdRecord", "VelocityRecord",
    # sweeps
    "load_grid", "run_sweep", "open_sweep",
]
