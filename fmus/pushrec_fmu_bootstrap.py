"""The one bootstrap of the three FMU adapters (``fmus/*/pushrec_*_fmu.py``).

``fmu_build`` copies this file next to each adapter, into the FMU's ``resources/``
folder, with the bundled ``pushrec_cosim`` package. An adapter's first import,
``import pushrec_fmu_bootstrap``, puts that folder first on ``sys.path``, so that the
bundled package is the one imported, whatever the importing Python has installed.
(pythonfmu puts ``resources/`` on ``sys.path`` before it imports the adapter, which is how
this module is found.)
"""

import sys
from pathlib import Path

RESOURCES = str(Path(__file__).resolve().parent)
if RESOURCES not in sys.path:  # the bundled pushrec_cosim first
    sys.path.insert(0, RESOURCES)
