"""Parameter sweeps: TOML grids -> points -> worker processes -> journal -> HDF5.

``grid``     expand and validate a grid file into points (stable hashes)
``kinds``    the registry of sweep kinds: what one point computes and which fields it returns
``runner``   ``run_point`` and the joblib (loky / dask) execution loop
``journal``  the append-only, fsynced journal that makes sweeps crash-safe and resumable
``store``    the HDF5 layout of a sweep file
``progress`` progress bar (rich, on a terminal) or periodic plain lines (CI logs)
"""
