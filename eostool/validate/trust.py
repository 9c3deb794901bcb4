"""Trust checks: each region of nodes not to trust (:mod:`eostool.eos.trust`, the classification that
query flags and figures share) as its own warning, with its rho and T extent and node count, however
small a share of the table it is. SESAME-style tables only. Tension (P < 0) is left to the values
check ``P-nonpositive``, which reports the same nodes with their extent; query flags still carry it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from eostool.eos.trust import DESCRIPTIONS, Kind, NodeTrust, Region, classify
from eostool.model import SesameTable
from eostool.validate.findings import Finding
from eostool.validate.values import Context, placeholder_mask

#: Regions of one kind reported one by one, largest first; the rest share one finding.
MAX_REGIONS = 12

#: The check ID of each kind.
CHECK_OF: dict[Kind, str] = {
    Kind.FLOOR: "trust-floor",
    Kind.HELD: "trust-held",
    Kind.P_FALLS: "trust-P-falls-T",
    Kind.BELOW_COLD: "trust-below-cold",
}


def node_trust(ctx: Context) -> NodeTrust:
    """The table's classification, without SWIFT's placeholder row and column (cached)."""
    if "trust" not in ctx.cache:
        table = ctx.table
        assert isinstance(table, SesameTable)
        trust = classify(table.rho, table.T, table.P, table.u)
        bits = trust.bits.copy()
        bits[placeholder_mask(ctx)] = 0
        ctx.cache["trust"] = NodeTrust(trust.rho, trust.T, bits)
    return ctx.cache["trust"]


def _extent(region: Region) -> str:
    return (
        f"rho {region.rho_min:.4g}..{region.rho_max:.4g} kg/m^3, T {region.T_min:.4g}..{region.T_max:.4g} K"
    )


def _reference_pressure(trust: NodeTrust, P: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """At each node (i, j), P interpolated in log T between the nearest trusted nodes of its density
    row below and above it (the one there is, at an edge); NaN where the row has none. Vectorised: the
    nearest trusted node each way comes from running extrema of the trusted indices along T."""
    logT = np.log(np.where(trust.T > 0, trust.T, np.nan))
    n_T = trust.bits.shape[1]
    rows = np.unique(nodes[:, 0])
    # a phase edge is a trusted value (the cell beside it is what mixes two phases)
    untrusted = trust.bits[rows] & ~np.uint8(Kind.PHASE_EDGE)
    good = (untrusted == 0) & np.isfinite(P[rows]) & np.isfinite(logT)[None, :]
    index = np.arange(n_T)
    # the last trusted index before j, and the first at or after j (-1 and n_T where there is none)
    up_to = np.maximum.accumulate(np.where(good, index, -1), axis=1)
    before = np.concatenate([np.full((rows.size, 1), -1), up_to[:, :-1]], axis=1)
    after = np.minimum.accumulate(np.where(good, index, n_T)[:, ::-1], axis=1)[:, ::-1]
    r, j = np.searchsorted(rows, nodes[:, 0]), nodes[:, 1]
    last = np.where(good[r, -1], n_T - 1, before[r, -1])  # the row's last trusted index (-1: none)
    above = np.where(after[r, j] < n_T, after[r, j], last)
    below = np.where(after[r, j] < n_T, before[r, j], before[r, np.clip(last, 0, None)])
    below = np.where(below >= 0, below, above)  # one trusted node on that side only: use it
    out = np.full(len(nodes), np.nan)
    has = last >= 0
    i, hi, lo = nodes[has, 0], above[has], below[has]
    x0, x1, x = logT[lo], logT[hi], logT[j[has]]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(x1 != x0, (x - x0) / (x1 - x0), 0.0)
    w = np.clip(np.nan_to_num(w), 0.0, 1.0)
    out[has] = P[i, lo] + w * (P[i, hi] - P[i, lo])
    return out


def _impact(ctx: Context, trust: NodeTrust, kind: Kind, nodes: np.ndarray) -> float | None:
    """How much the region changes what SWIFT computes (see :mod:`eostool.validate.impact`): for
    held, falling and below-cold-curve nodes, their P against P interpolated from the trusted nodes
    around them along T; floors: none measured."""
    from eostool.validate.findings import impact_of

    if kind not in (Kind.HELD, Kind.P_FALLS, Kind.BELOW_COLD):
        return None
    P = np.asarray(ctx.table.P, dtype=np.float64)
    reference = _reference_pressure(trust, P, nodes)
    held = P[nodes[:, 0], nodes[:, 1]]
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.maximum(np.abs(held), np.abs(reference))
        relative = np.where(scale > 0, np.abs(held - reference) / scale, 0.0)
    relative = relative[np.isfinite(relative)]
    return impact_of(relative, trust.bits.size) if relative.size else None


def _findings(ctx: Context, kind: Kind) -> list[Finding]:
    trust = node_trust(ctx)
    regions = trust.regions(kind)
    if not regions:
        return []
    check, (name, meaning) = CHECK_OF[kind], DESCRIPTIONS[kind]
    total = trust.bits.size
    out = []
    for n, region in enumerate(regions[:MAX_REGIONS], 1):
        idx = region.nodes[np.lexsort((region.nodes[:, 1], region.nodes[:, 0]))]
        where, line = ctx.places(idx[:1], "P", 1)
        of = f" (region {n} of {len(regions)})" if len(regions) > 1 else ""
        message = (
            f"{meaning}: {region.count} node(s){of}, {_extent(region)}; first at {where}. Look-ups that "
            f"interpolate from these nodes carry the `{name}` flag"
        )
        summary = f"{name}: {region.count} nodes, {_extent(region)}"
        stats = {
            "nodes": region.count,
            "fraction": region.count / total,
            "rho_min": region.rho_min,
            "rho_max": region.rho_max,
            "T_min": region.T_min,
            "T_max": region.T_max,
            "regions": len(regions),
        }
        impact = _impact(ctx, trust, kind, idx)
        out.append(
            Finding(
                check, "warning", message, line=line, indices=idx, stats=stats, summary=summary, impact=impact
            )
        )
    rest = regions[MAX_REGIONS:]
    if rest:
        count = sum(r.count for r in rest)
        idx = np.concatenate([r.nodes for r in rest])
        message = (
            f"{meaning}: {len(rest)} smaller region(s) more, {count} node(s) in all, within {ctx.ranges(idx)}"
        )
        stats = {"nodes": count, "fraction": count / total, "regions": len(rest)}
        summary = f"{name}: {len(rest)} more regions, {count} nodes"
        out.append(Finding(check, "warning", message, indices=idx, stats=stats, summary=summary))
    return out


def _check(kind: Kind) -> Callable[[Context], list[Finding]]:
    def check(ctx: Context) -> list[Finding]:
        return _findings(ctx, kind)

    check.__name__ = f"check_{CHECK_OF[kind].replace('-', '_')}"
    check.__doc__ = f"Each region of {DESCRIPTIONS[kind][1]}, a warning with its extent."
    return check


TRUST_CHECKS: dict[str, Callable[[Context], list[Finding]]] = {
    check: _check(kind) for kind, check in CHECK_OF.items()
}
