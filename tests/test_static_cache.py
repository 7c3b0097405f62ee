"""``--static-cache``: velocities that differ only in t_v, n, the dissipation or the threshold
share one resting state (static equilibrium + driving force), read from a directory instead of
solved again -- with the same result as solving it (the oracle: the uncached call)."""

import dataclasses
import math
import os

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import softdrop_cli as sd
from softdrop_cli import api, cli
from softdrop_cli.io import static_cache
from softdrop_cli.io.static_cache import StaticCache

SCENE = dict(tolerance=1e-5, gradient=sd.Gradient("surface_energy", relative_variation=0.05))


def _values(rec):
    """Every output of a velocity record but its wall time and message."""
    out = rec.to_dict()
    return {k: v for k, v in out.items() if k not in ("wall_time_s", "message")}


@pytest.fixture(scope="module")
def scene():
    return sd.paper_scene(**SCENE)


def test_cached_resting_state_gives_the_uncached_velocity(tmp_path, scene):
    plain = api.velocity(scene)
    first = api.velocity(scene, static_cache=tmp_path)
    again = api.velocity(scene, static_cache=tmp_path)
    assert plain.raw.status == "moving"
    assert _values(first) == _values(plain)
    assert _values(again) == _values(plain)
    assert "static cache" not in first.raw.message
    assert "read from the static cache" in again.raw.message
    assert len(list(tmp_path.glob("*.resting.pkl"))) == 1


def test_other_rheology_and_dissipation_share_the_state_other_tolerance_does_not(tmp_path,
                                                                                 scene):
    store = StaticCache(tmp_path)
    api.velocity(scene, static_cache=store)
    other = scene.replace(relaxation_time_s=0.3, exponent=0.5, dissipation="paper")
    cached = api.velocity(other, static_cache=store)
    assert store.hits == 1
    assert _values(cached) == _values(api.velocity(other))
    api.velocity(scene.replace(tolerance=1e-4), static_cache=store)
    assert store.hits == 1 and len(list(tmp_path.glob("*.resting.pkl"))) == 2


def test_an_unreadable_state_is_solved_again(tmp_path, scene):
    api.velocity(scene, static_cache=tmp_path)
    (path,) = tmp_path.glob("*.resting.pkl")
    path.write_bytes(b"not a pickle")
    rec = api.velocity(scene, static_cache=tmp_path)
    assert "static cache" not in rec.raw.message
    assert _values(rec) == _values(api.velocity(scene))


def test_the_key_changes_with_the_solver_source(monkeypatch, scene):
    static = scene.static_scene()
    key = StaticCache.key(static, model="first_order", tolerance=1e-5, fft_options=None)
    assert key == StaticCache.key(dataclasses.replace(static), model="first_order",
                                  tolerance=1e-5, fft_options=None)
    assert key != StaticCache.key(static, model="full", tolerance=1e-5, fft_options=None)
    monkeypatch.setattr(static_cache, "solver_fingerprint", lambda: "another solver")
    assert key != StaticCache.key(static, model="first_order", tolerance=1e-5, fft_options=None)


def test_the_directory_stays_under_its_bound(tmp_path):
    store = StaticCache(tmp_path, max_bytes=2500)
    for i in range(5):
        store.save(f"k{i}", b"x" * 1000)
        os.utime(tmp_path / f"k{i}.resting.pkl", (i, i))     # oldest first, whatever the clock
    left = sorted(p.name for p in tmp_path.glob("*.resting.pkl"))
    assert left == ["k3.resting.pkl", "k4.resting.pkl"]
    assert store.load("k4") == b"x" * 1000 and store.load("k0") is None


def test_a_failed_resting_state_is_not_stored(tmp_path, scene, monkeypatch):
    from softdrop_cli.physics import dynamics

    real = dynamics.resting_state

    def failing(*args, **kwargs):
        rest = real(*args, **kwargs)
        return dataclasses.replace(rest, state=dataclasses.replace(rest.state, status="failed",
                                                                   message="made to fail"))

    monkeypatch.setattr(dynamics, "resting_state", failing)
    rec = api.velocity(scene, static_cache=tmp_path)
    assert rec.raw.status == "failed"
    assert not list(tmp_path.glob("*.resting.pkl"))


def test_a_stalled_krylov_solve_of_the_resting_state_is_a_status(tmp_path, scene,
                                                                   monkeypatch):
    """A resting state whose driving force's Krylov solve stalls (``krylov.
    KrylovNotConverged``) is status "not_converged", not an exception: it is not stored, and
    the velocity reports "failed" with the solver's message without solving the equilibrium
    again."""
    from softdrop_cli.numerics.krylov import KrylovNotConverged
    from softdrop_cli.physics import dynamics

    def stalled(*args, **kwargs):
        raise KrylovNotConverged("GMRES for the graded surface tension did not converge")

    solves = []
    real_solve = dynamics.solve_equilibrium

    def counted(*args, **kwargs):
        solves.append(1)
        return real_solve(*args, **kwargs)

    monkeypatch.setattr(dynamics, "driving_force", stalled)
    monkeypatch.setattr(dynamics, "solve_equilibrium", counted)
    rec = api.velocity(scene, static_cache=tmp_path)
    assert rec.raw.status == "failed" and "did not converge" in rec.raw.message
    assert rec.raw.static.status == "not_converged"
    assert len(solves) == 1
    assert not list(tmp_path.glob("*.resting.pkl"))


GRID = """
[sweep]
kind = "velocity"
name = "cache"
[substrate]
thickness_um = 50.0
shear_modulus_kPa = 1.0
surface_energy_mN_m = 40.0
[droplet]
area_um2 = 1884.955592153876
surface_tension_mN_m = 64.0
[gradient]
property = "surface_energy"
relative_variation = 0.05
length_um = 50.0
[viscoelastic]
relaxation_time_s = [0.01, 0.03]
[motion]
dissipation = "{dissipation}"
[numerics]
tolerance = 1e-5
"""


def test_sweeps_share_resting_states_through_the_cache(tmp_path):
    """Two grids over t_v, full and paper dissipation: the four points solve one resting
    state; the speeds equal those of an uncached sweep."""
    cache = tmp_path / "cache"
    speeds = {}
    for dissipation in ("full", "paper"):
        grid = tmp_path / f"{dissipation}.toml"
        grid.write_text(GRID.format(dissipation=dissipation))
        for tag, extra in (("cached", ["--static-cache", str(cache)]), ("plain", [])):
            out = tmp_path / f"{dissipation}_{tag}.h5"
            res = CliRunner().invoke(cli.app, ["sweep", str(grid), "--out", str(out),
                                               "--workers", "1", *extra])
            assert res.exit_code == 0, res.output
            with h5py.File(out, "r") as f:
                speeds[dissipation, tag] = f["velocity"]["velocity_um_s"][()]
                messages = [m.decode() for m in f["velocity"]["message"][()].ravel()]
            if tag == "cached":
                hits = sum("read from the static cache" in m for m in messages)
                assert hits == (1 if dissipation == "full" else 2)
    assert len(list(cache.glob("*.resting.pkl"))) == 1
    for dissipation in ("full", "paper"):
        np.testing.assert_array_equal(speeds[dissipation, "cached"], speeds[dissipation, "plain"])
    assert np.all(speeds["full", "plain"] > 0) and math.isfinite(float(speeds["paper", "plain"][0]))


def test_an_unwritable_cache_is_refused_before_any_work(tmp_path):
    grid = tmp_path / "g.toml"
    grid.write_text(GRID.format(dissipation="full"))
    blocker = tmp_path / "file"
    blocker.write_text("")
    out = tmp_path / "r.h5"
    res = CliRunner().invoke(cli.app, ["sweep", str(grid), "--out", str(out), "--workers", "1",
                                       "--static-cache", str(blocker / "sub")])
    assert res.exit_code == 2
    assert "--static-cache" in res.output and "not a writable directory" in res.output
    assert not out.exists() and not (tmp_path / "r.h5.journal").exists()


def test_a_value_that_does_not_pickle_is_lost_not_raised(tmp_path):
    store = StaticCache(tmp_path)
    store.save("k", lambda: 0)                   # lambdas do not pickle
    assert not list(tmp_path.glob("*.resting.pkl")) and store.load("k") is None
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]
