"""The ``pushrec`` sub-commands, one module each (see :mod:`pushrec_cosim.cli`)."""
