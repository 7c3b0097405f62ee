"""Files: every writer of softdrop next to its reader, through one atomic-write helper.

``atomic``      :func:`atomic_write` -- write under a temporary name in the target directory,
                then rename into place (a reader never sees a half-written file)
``paths``       :func:`check_output_path` -- refuse, before any work, an output that cannot be
                written; :class:`OutputPathError`
``hdf5``        what every HDF5 writer shares: UTF-8 text without NUL (:func:`h5_text`), the
                software versions, float datasets described by a :class:`~softdrop_cli.schema.Field`
``scene_file``  ``softdrop scene --out``: write and read one state and its surface profile
``sweep_file``  ``softdrop sweep``: the result table, the writer, ``show``'s summary, the
                figure reader and :func:`~softdrop_cli.io.sweep_file.open_sweep` (xarray)
``bench_file``  ``python -m softdrop_cli.bench --out``: write and read benchmark tables

h5py and xarray are imported only inside the functions that need them.
"""
