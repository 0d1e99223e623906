"""The results of a run: a dict of NumPy arrays with units, display names and colours."""

from __future__ import annotations

from typing import Dict

import numpy as np

__all__ = ["Results"]


class Results(Dict[str, np.ndarray]):
    """A run's arrays keyed by the recordings' entity paths (``res["forces/f_r/bjk/exo"]``),
    one value per sample, in the recordings' units; NaN where a recording leaves the sample out.

    Besides the arrays:

    - ``units[key]``: the unit (``"N"``, ``"deg"``, ``"mm/s"``, ...);
    - ``labels[key]``: the display name the recordings use (``"BJK + exo"``);
    - ``colors[key]``: the recordings' colour as ``"#rrggbb"`` (BJK blue, PJ red, lighter
      without the exoskeleton), for series that have one;
    - ``widths[key]``: the recordings' line width, for series that have one.
    """

    units: Dict[str, str]
    labels: Dict[str, str]
    colors: Dict[str, str]
    widths: Dict[str, float]

    def __init__(
        self,
        arrays: Dict[str, np.ndarray],
        units: Dict[str, str],
        labels: Dict[str, str],
        colors: Dict[str, str],
        widths: Dict[str, float],
    ) -> None:
        super().__init__(arrays)
        self.units = units
        self.labels = labels
        self.colors = colors
        self.widths = widths

    def __repr__(self) -> str:
        n = len(next(iter(self.values()))) if self else 0
        keys = list(self)
        shown = ", ".join(keys[:4]) + (", ..." if len(keys) > 4 else "")
        return f"<kneesim.Results: {len(keys)} arrays of {n} samples ({shown})>"

    def __reduce__(self):
        return (
            type(self),
            (dict(self), self.units, self.labels, self.colors, self.widths),
        )
