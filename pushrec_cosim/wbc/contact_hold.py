"""The contact hold: a foot stays established while it has risen less than a gap.

A sole held at the minimum normal force flickers in and out of the plant's contact (a
millimetre's gap as the body rolls); dropped, it becomes a free limb that the energy
minimiser keeps in the air. Held, the QP goes on pressing it on its surface and it touches
again. Rise: the largest displacement along the surface normal of a sole corner since the
plant last reported the contact. Deviation from the paper: docs/deviations.md (row 47).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.dynamics import DynamicsTerms

__all__ = ["ContactHold"]

#: The sole rectangle's corners in the sole frame (4, 3), m.
_SOLE_CORNERS_LOCAL = np.c_[bg.sole_rectangle_local(), np.zeros(4)]


class ContactHold:
    """Which feet stay established though the plant reports them out of contact.

    Args:
        gap_m: the release gap (``contact_release_gap_m``); 0 leaves the plant to decide.
        sole_frames: foot -> sole frame name.
    """

    def __init__(self, gap_m: float, sole_frames: Mapping[str, str]) -> None:
        self.gap_m = gap_m
        self.sole_frames = dict(sole_frames)
        #: foot -> sole corners (4, 3) world, m, when the plant last reported its contact
        self.anchor: dict[str, np.ndarray] = {}
        self._held: set[str] = set()   # the contacts established at the previous step

    def reset(self) -> None:
        """Forget the anchors and the previous step's contacts."""
        self.anchor.clear()
        self._held = set()

    def hold(self, established: set[str], terms: DynamicsTerms,
             surfaces: Mapping[str, SupportSurface]) -> None:
        """Add to ``established`` the feet held within the gap (module docstring)."""
        for k, frame in self.sole_frames.items():
            fs = terms.frames.get(frame)
            if fs is None:
                continue
            corners = fs.position_world + _SOLE_CORNERS_LOCAL @ fs.rotation_world.T
            if k in established:
                self.anchor[k] = corners
            elif self.gap_m > 0.0 and k in self._held and k in self.anchor:
                n = np.asarray(surfaces[k].normal_world, dtype=float)
                if float(np.max((corners - self.anchor[k]) @ n)) <= self.gap_m:
                    established.add(k)

    def remember(self, established: Iterable[str]) -> None:
        """The contacts established at this step (the next step holds only those)."""
        self._held = set(established)
