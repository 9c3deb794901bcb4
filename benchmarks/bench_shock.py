"""Shock curves on ANEOS_iron_S20 (836 x 812): a 500-point principal Hugoniot from (7850 kg/m^3,
298 K) to 20000 kg/m^3 (about 2.5 TPa) once the table is loaded (target < 1 s), and a 500-point release
isentrope from its 300 GPa state.

The real table comes from ``$EOSTOOL_REAL_TABLES`` or ``../shared/tables`` beside the repo; each
benchmark returns ``[]`` when it is absent. Times are the best of several runs after a warm-up, and the
median is reported too: the machine is shared, so single runs vary by tens of per cent.
"""

from __future__ import annotations

import statistics

from common import real_table, timings

ANEOS = "swift/ANEOS_iron_S20.txt.gz"
NUM_POINTS = 500
REPEATS = 5


def _iron():
    import eostool

    source = real_table(ANEOS)
    if source is None:
        return None
    return eostool.material("ANEOS_iron", table=source, precision="float64")


def bench_aneos_iron_hugoniot() -> list[tuple[str, float, str]]:
    """Seconds for a 500-point Hugoniot of ANEOS_iron (table loaded and prepared beforehand)."""
    import eostool

    iron = _iron()
    if iron is None:
        return []
    times = timings(lambda: eostool.hugoniot(iron, rho0=7850, T0=298, rho_max=20000, n=NUM_POINTS), REPEATS)
    return [
        ("ANEOS_iron Hugoniot, 500 points (best)", min(times), "s"),
        ("ANEOS_iron Hugoniot, 500 points (median)", statistics.median(times), "s"),
    ]


def bench_aneos_iron_release_isentrope() -> list[tuple[str, float, str]]:
    """Seconds for a 500-point isentrope of ANEOS_iron by its entropy, from the 300 GPa Hugoniot state."""
    import eostool

    iron = _iron()
    if iron is None:
        return []
    shocked = eostool.hugoniot(iron, rho0=7850, T0=298, P_max=3e11, n=1)
    rho, T = float(shocked.rho[-1]), float(shocked.T[-1])
    times = timings(lambda: eostool.isentrope(iron, rho=rho, T=T, rho_min=0.3 * rho, n=NUM_POINTS), REPEATS)
    return [
        ("ANEOS_iron release isentrope, 500 points (best)", min(times), "s"),
        ("ANEOS_iron release isentrope, 500 points (median)", statistics.median(times), "s"),
    ]
