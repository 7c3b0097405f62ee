"""softdrop: gradient-induced droplet motion over soft solids (Bardall et al.)."""

__version__ = "0.1.0"
