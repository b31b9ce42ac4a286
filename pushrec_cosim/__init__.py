"""pushrec-cosim: humanoid push recovery with multiple non-coplanar contacts."""
__version__ = "0.1.0"
