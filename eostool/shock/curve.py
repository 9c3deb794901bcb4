"""The result of a Hugoniot or isentrope: columns of numpy arrays, flags, and the state it starts from."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from eostool.errors import InputError
from eostool.model import FloatArray
from eostool.query import QueryResult

#: The most states (rows) of one Hugoniot or isentrope: far more than a figure or a table needs, and
#: an isentrope costs about 2 ms per state (``-n 1e6`` took half an hour).
MAX_STATES = 20_000
#: What one state costs while it is solved: the root search's 130 candidates in a few float64 arrays.
BYTES_PER_STATE = 4096


def check_states(n: int) -> None:
    """Refuse ``n`` states outside 1..MAX_STATES, or needing more than ``EOSTOOL_MAX_BYTES``."""
    from eostool.files import check_allocation

    if not 1 <= int(n) <= MAX_STATES:
        msg = f"n={n} states: give 1 to {MAX_STATES}"
        raise InputError(msg, argument="n")
    check_allocation(int(n), BYTES_PER_STATE, "the states of the curve", items="states")


#: Columns in output order, with SI units.
UNITS = {
    "rho": "kg/m^3",
    "T": "K",
    "P": "Pa",
    "u": "J/kg",
    "s": "J/K/kg",
    "u_p": "m/s",
    "U_s": "m/s",
    "vapour_fraction": "1",
}


@dataclass(frozen=True, eq=False)
class ShockCurve:
    """A Hugoniot or an isentrope of one material: one row per density, SI units.

    ``columns`` maps names to 1-D float arrays of one length, in the order of :data:`UNITS`: rho
    (kg/m^3), T (K, where the model has a temperature), P (Pa), u (J/kg), s (J/K/kg, where the model
    has an entropy), u_p (m/s), for Hugoniots U_s (m/s), and for isentropes on tables with a
    liquid-vapour dome vapour_fraction (each state's vapour mass fraction, lever rule). ``flags``
    holds :class:`Flag` bits per row (NO_ROOT where no state was found: the row's values are NaN;
    PATH_END on an isentrope's last row when it stops short of P_min). ``y`` is the variable the states
    were solved for (``"T"`` on (rho, T) tables, else ``"u"``): it names the Y flags. ``initial`` is
    the state the curve starts from (rho, u, P and T, s where known); ``method`` says how it was found.
    """

    kind: str
    material: str
    columns: dict[str, FloatArray]
    flags: NDArray[np.int64]
    y: str
    initial: dict[str, float]
    method: str

    def __len__(self) -> int:
        return int(self.flags.size)

    def _column(self, name: str) -> FloatArray | None:
        return self.columns.get(name)

    @property
    def rho(self) -> FloatArray:
        """Density, kg/m^3."""
        return self.columns["rho"]

    @property
    def P(self) -> FloatArray:
        """Pressure, Pa."""
        return self.columns["P"]

    @property
    def u(self) -> FloatArray:
        """Specific internal energy, J/kg."""
        return self.columns["u"]

    @property
    def T(self) -> FloatArray | None:
        """Temperature, K (None when the model has none)."""
        return self._column("T")

    @property
    def s(self) -> FloatArray | None:
        """Specific entropy, J/K/kg (None when the model has none)."""
        return self._column("s")

    @property
    def u_p(self) -> FloatArray | None:
        """Particle velocity, m/s."""
        return self._column("u_p")

    @property
    def U_s(self) -> FloatArray | None:
        """Shock velocity, m/s (Hugoniots only)."""
        return self._column("U_s")

    @property
    def flagged(self) -> NDArray[np.bool_]:
        """Rows with any flag set."""
        return self.flags != 0

    def flag_names(self) -> list[str]:
        """Each row's flags as ``|``-joined names (empty when none), the look-ups' :class:`Flag` and
        the shock module's own (:class:`~eostool.shock.stability.ShockFlag`)."""
        from eostool.shock.stability import describe

        return [describe(f, self.y) for f in self.flags.tolist()]

    @property
    def single_shock(self) -> NDArray[np.bool_]:
        """Rows a single steady shock reaches (False where NOT_SINGLE_SHOCK: U_s below c_0 or below
        an earlier row's U_s; see :mod:`eostool.shock.stability`)."""
        from eostool.shock.stability import ShockFlag

        return (self.flags & int(ShockFlag.NOT_SINGLE_SHOCK)) == 0

    def flag_counts(self) -> dict[str, int]:
        """How many rows carry each flag name."""
        counts: dict[str, int] = {}
        for names in self.flag_names():
            for name in filter(None, names.split("|")):
                counts[name] = counts.get(name, 0) + 1
        return counts

    def to_records(self) -> np.recarray:
        """The rows as a numpy record array: the columns, then ``eos_flags`` (the Flag bits, an int;
        not ``flags``, which is numpy's own attribute of a record array)."""
        names = [*self.columns, "eos_flags"]
        return np.rec.fromarrays([*self.columns.values(), self.flags], names=names)

    def to_dataframe(self) -> Any:
        """The rows as a pandas DataFrame (needs pandas, which eostool does not depend on), with the
        Flag bits in an int column ``eos_flags``."""
        try:
            import pandas as pd
        except ImportError as err:
            msg = "to_dataframe needs pandas (pip install pandas); to_records gives a numpy record array"
            raise ImportError(msg) from err
        frame = pd.DataFrame(dict(self.columns))
        frame["eos_flags"] = self.flags  # Flag bits, as eostool.evaluate gives them (not DataFrame.flags)
        return frame


FORMATS = ("table", "csv", "json")


def render_curve(curve: ShockCurve, fmt: str) -> str:
    """The rows as text, with the renderers of ``eostool query`` (:data:`eostool.query.RENDERERS`):
    an aligned ``table``, ``csv`` or ``json`` (which also holds the kind, the initial state and the
    method), columns in SI units and a ``flags`` column."""
    import json

    from eostool.query import RENDERERS

    if fmt not in RENDERERS:
        msg = f"unknown format {fmt!r}: choose one of {', '.join(FORMATS)}"
        raise ValueError(msg)
    y = curve.y if curve.y in curve.columns else "rho"
    inputs = {"rho": curve.rho, y: curve.columns[y]}
    outputs = {k: v for k, v in curve.columns.items() if k not in inputs}
    text = RENDERERS[fmt](CurveRows(curve.material, inputs, outputs, curve.flags))
    if fmt != "json":
        return text
    document = json.loads(text)
    initial = {k: (v if np.isfinite(v) else None) for k, v in curve.initial.items()}
    document = {"kind": curve.kind, **document, "initial": initial, "method": curve.method}
    return json.dumps(document, indent=2) + "\n"


class CurveRows(QueryResult):
    """A curve's rows for the query renderers, its flags named with the shock module's too."""

    def flag_names(self) -> list[str]:
        from eostool.shock.stability import describe

        assert self.flags is not None
        return [describe(f, self.second) for f in self.flags.tolist()]
