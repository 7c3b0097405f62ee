"""Shared fixtures: the paper's scene, built through the public API."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import softdrop_cli as sd

sys.path.insert(0, str(Path(__file__).resolve().parent))   # robust_common, sweep_faults, ...


@pytest.fixture
def paper_scene() -> sd.Scene:
    """The paper's droplet on a uniform layer (configs/default.toml): h = 50 um, G = 1 kPa,
    gamma_s = 40 mN/m, A = 600 pi um^2, gamma = 64 mN/m; tolerance 1e-8."""
    return sd.paper_scene()


@pytest.fixture
def paper_gradient_scene() -> sd.Scene:
    """The paper's scene with a 10 % surface-energy gradient (L = 50 um, arctan), at the
    cheap tolerance 1e-3."""
    return sd.paper_scene(gradient=sd.Gradient("surface_energy", relative_variation=0.1),
                          tolerance=1e-3)
