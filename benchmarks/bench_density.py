"""rho(P, u), SWIFT's gas_density_from_pressure_and_internal_energy: 1e5 points of Til_granite (Newton
-Raphson over its curves, float32) and of SESAME_iron_2140 (a search one decade either side of rho_ref),
with rho_ref within 20 % of the root. No target: SWIFT does one particle at a time; this says what a
snapshot's worth costs.

The SESAME table comes from ``$EOSTOOL_REAL_TABLES`` or ``../shared/tables``; that benchmark returns
``[]`` when it is absent. Times are the best of a few runs after a warm-up.
"""

from __future__ import annotations

import numpy as np
from common import real_table, timings

NUM_POINTS = 100_000
REPEATS = 3


def _points(eos, rho_0: float, u_range: tuple[float, float]):
    rng = np.random.default_rng(0)
    rho = rho_0 * rng.uniform(0.5, 2.0, NUM_POINTS)
    u = 10.0 ** rng.uniform(*np.log10(u_range), NUM_POINTS)
    return eos.pressure(rho, u), u, rho * rng.uniform(0.8, 1.2, NUM_POINTS)


def bench_tillotson_density() -> list[tuple[str, float, str]]:
    """Seconds for rho(P, u) at 1e5 Til_granite points."""
    import eostool

    granite = eostool.material("Til_granite")
    P, u, ref = _points(granite, 2680.0, (1e4, 1e8))
    times = timings(lambda: granite.density_from_pressure_internal_energy(P, u, ref), REPEATS)
    return [("Til_granite rho(P, u), 1e5 points (best)", min(times), "s")]


def bench_sesame_density() -> list[tuple[str, float, str]]:
    """Seconds for rho(P, u) at 1e5 SESAME_iron_2140 points (table loaded beforehand)."""
    import eostool

    path = real_table("swift/SESAME_iron_2140.txt")
    if path is None:
        return []
    iron = eostool.material("SESAME_iron", table=path)
    P, u, ref = _points(iron, 7800.0, (1e5, 3e7))
    times = timings(lambda: iron.density_from_pressure_internal_energy(P, u, ref), REPEATS)
    return [("SESAME_iron rho(P, u), 1e5 points (best)", min(times), "s")]
