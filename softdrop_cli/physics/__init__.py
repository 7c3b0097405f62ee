"""Pure physics kernel: arrays and frozen dataclasses in, arrays and records out.

Nothing here imports h5py, typer, joblib or matplotlib, and nothing here reads or writes files.
All quantities are SI (m, Pa, N/m, J/m, rad) unless a name says otherwise.
"""
