"""Inverse look-ups and derivatives (issue 21) beside the forward P(rho, u): 1e6 ANEOS_iron states in
float32, drawn in the table's (rho, T) range (log-uniform), each solve fed the forward values of its
pair. Target: each within 5x of the forward P(rho, u) in the same kernel mode. With
``EOSTOOL_KERNELS=compiled`` (2 cores) (rho, P), (P, u) and (P, T) take 3.5-4.2x the forward look-up and
(P, s) 5.6-6.0x. Each look-up of (P, s) is u(rho, s) then P(rho, u), 2.3 of them per state (a Newton
step on the look-up's own slope after the grid's guess), and 0.8 % of its states are left to the scan;
of its 0.69 us per state on one core the grid's search takes 0.16 us, the first look-up 0.26 us (two
forward look-ups' worth), the later ones 0.17 us, the scan 0.08 us, mostly arithmetic: the cache misses
add about a fifth. The numpy path: (rho, P) 5.7x, (P, u) and (P, T) 6.6-7.2x, (P, s) 20x. Also the rate
of states flagged MULTIPLE_ROOTS and of states with no root (a jump of the look-up) per pair, on 1e5 of
the states.

The table comes from ``$EOSTOOL_REAL_TABLES`` or ``../shared/tables``; the benchmark returns ``[]``
when it is absent. Times are the best of a few runs after a warm-up; the first call of each inverse,
which also builds the grid :mod:`eostool.eos.inverse_grid` solves SESAME-style tables on, is given
apart. Run it with ``EOSTOOL_KERNELS=numpy`` to compare the numpy paths with each other.
"""

from __future__ import annotations

import numpy as np
from common import best_time, real_table, timings

NUM_POINTS = 1_000_000
RATE_POINTS = 100_000
REPEATS = 2
#: Timed runs of each inverse (the best is kept): the machine may be shared.
INVERSE_REPEATS = 3


def _states(eos, n):
    """n states drawn log-uniform in the table's (rho, T) range where P > 1 Pa (the P_tiny floor, the
    table's tension region, has no unique inverse), with their forward u, P and s."""
    prep = eos.prepared
    rng = np.random.default_rng(0)
    rho = np.exp(rng.uniform(prep.log_rho[1], prep.log_rho[-2], 4 * n))
    T = np.exp(rng.uniform(prep.log_T[1], prep.log_T[-2], 4 * n))
    u = eos.internal_energy_from_temperature(rho, T)
    P = eos.pressure(rho, u)
    keep = np.flatnonzero(P > 1.0)[:n]
    s = eos.entropy(rho[keep], u[keep]) if eos.has_entropy else np.full(keep.size, np.nan)
    return {"rho": rho[keep], "T": T[keep], "u": u[keep], "P": P[keep], "s": s}


def bench_quantities() -> list[tuple[str, float, str]]:
    """Seconds for forward P(rho, u), the derivatives and each inverse pair at ~1e6 ANEOS_iron states."""
    import eostool
    from eostool.eos.base import Flag
    from eostool.eos.inverse import state
    from eostool.eos.quantities import evaluate_state

    path = real_table("swift/ANEOS_iron_S20.txt.gz")
    if path is None:
        return []
    iron = eostool.material(path)
    x = _states(iron, NUM_POINTS)
    n = x["rho"].size
    forward = best_time(lambda: iron.pressure(x["rho"], x["u"]), REPEATS)
    rows = [(f"ANEOS_iron forward P(rho, u), {n:.2g} states (best)", forward, "s")]
    derivs = ("gamma", "cv", "cp", "KT", "KS", "alpha", "dPdrho_u", "dPdu_rho")
    t = best_time(lambda: evaluate_state(iron, {"rho": x["rho"], "u": x["u"]}, derivs), REPEATS)
    rows += [("  all 8 derivatives from (rho, u)", t, "s"), ("    / forward P", t / forward, "x")]
    for pair in (("rho", "T"), ("rho", "P"), ("rho", "s"), ("P", "T"), ("P", "u"), ("P", "s")):
        inputs = {k: x[k] for k in pair}
        first = timings(lambda inputs=inputs: state(iron, inputs), 1, warm_up=False)[0]
        t = best_time(lambda inputs=inputs: state(iron, inputs), INVERSE_REPEATS, warm_up=False)
        sub = {k: v[:RATE_POINTS] for k, v in inputs.items()}
        _, _, flags = state(iron, sub)
        multiple = float(((flags & Flag.MULTIPLE_ROOTS) != 0).mean())
        none = float(((flags & Flag.NO_ROOT) != 0).mean())
        label = f"({pair[0]}, {pair[1]})"
        rows += [
            (f"  state from {label}", t, "s"),
            ("    / forward P", t / forward, "x"),
            ("    first call (with the grid's making)", first, "s"),
            ("    flagged MULTIPLE_ROOTS", 100 * multiple, "%"),
            ("    NO_ROOT", 100 * none, "%"),
        ]
    return rows


TABLES = (
    "ANEOS_iron_S20.txt.gz",
    "ANEOS_forsterite_S19.txt.gz",
    "SESAME_iron_2140.txt",
    "SESAME_basalt_7530.txt",
    "SESAME_water_7154.txt",
    "SS08_water.txt",
    "CMS19_H.txt",
    "CMS19_He.txt",
    "CD21_HHe.txt",
)


def bench_round_trip_rates() -> list[tuple[str, float, str]]:
    """Per real table, 1e5 random states (as :func:`_states`): for each inverse pair the share of
    states solved, flagged MULTIPLE_ROOTS, and the 99th percentile of the relative miss of the
    condition asked (|P(solved) - P| / P, or |T(solved)| for (rho, T))."""
    import eostool
    from eostool.eos.base import Flag
    from eostool.eos.inverse import state

    rows = []
    for name in TABLES:
        path = real_table(f"swift/{name}")
        if path is None:
            continue
        eos = eostool.material(path)
        x = _states(eos, RATE_POINTS)
        pairs = [("rho", "P"), ("P", "u"), ("P", "T")]
        pairs += [("rho", "s"), ("P", "s")] if eos.has_entropy else []
        for pair in pairs:
            rho, u, flags = state(eos, {k: x[k] for k in pair})
            solved = np.isfinite(rho) & np.isfinite(u)
            if "T" in pair:
                back = eos.pressure_from_temperature(rho[solved], x["T"][solved])
            else:
                back = eos.pressure(rho[solved], u[solved])
            miss = np.abs(back - x["P"][solved]) / x["P"][solved] if "P" in pair else np.zeros(1)
            label = f"{name.split('.')[0]} ({pair[0]}, {pair[1]})"
            rows += [
                (f"{label}: solved", 100 * solved.mean(), "%"),
                (f"{label}: MULTIPLE_ROOTS", 100 * ((flags & Flag.MULTIPLE_ROOTS) != 0).mean(), "%"),
                (f"{label}: 99th pct miss of P", float(np.quantile(miss, 0.99)) if miss.size else 0.0, ""),
            ]
    return rows
