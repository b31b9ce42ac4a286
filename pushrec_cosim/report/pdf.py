"""The PDF of a report: WeasyPrint renders the same HTML (A4, page numbers).

WeasyPrint is optional (the ``pdf`` extra: ``pip install 'pushrec-cosim[pdf]'``); it needs
Pango (with HarfBuzz and fontconfig) from the system; on Debian:
``libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz0b libfontconfig1 fonts-dejavu-core``.
"""

from __future__ import annotations

import logging
from pathlib import Path

from pushrec_cosim.errors import StudySpecError, require_extra

#: The one line a PDF without WeasyPrint gets (the ``pdf`` extra installs it).
NEEDS = "PDF reports need WeasyPrint"


def write_pdf(html: str, path: str | Path) -> Path:
    """Render ``html`` to the PDF ``path`` with WeasyPrint.

    Raises :class:`~pushrec_cosim.errors.MissingExtra` without WeasyPrint (``pip install
    'pushrec-cosim[pdf]'``) and :class:`StudySpecError` without its system libraries.
    """
    try:
        weasyprint = require_extra("weasyprint", NEEDS, "pdf")
    except OSError as exc:  # installed, but the system libraries are missing
        raise StudySpecError(f"cannot make a PDF: WeasyPrint is not usable ({exc})",
                             key="--pdf",
                             fix="install the system libraries: apt-get install "
                                 "libpango-1.0-0 libpangoft2-1.0-0 libharfbuzz0b "
                                 "libfontconfig1 fonts-dejavu-core") from None
    for name in ("weasyprint", "fontTools"):
        logging.getLogger(name).setLevel(logging.ERROR)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    weasyprint.HTML(string=html, base_url=str(p.parent)).write_pdf(str(p))
    return p
