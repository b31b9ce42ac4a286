"""The bottom floor: the resolved run, physical constants and every default, defined once.

Nothing here imports another layer of the package (the model, numerics, simulator, FMI or
study code); every other layer may import it.
"""
