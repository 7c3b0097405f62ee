"""Numerical building blocks for softdrop.

Submodules
----------
fft
    Plan-once real FFT (:class:`~softdrop_cli.numerics.fft.RealFFT`) hiding the
    backend (pyFFTW, with scipy.fft as fallback/alternative). The module
    docstring of :mod:`softdrop_cli.numerics.fft` fixes the discrete Fourier
    convention used throughout the project and its relation to the
    continuous transform.
"""
