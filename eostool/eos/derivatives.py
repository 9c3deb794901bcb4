"""Thermodynamic derivatives of an equation of state's own (rho, u) look-ups, on numpy arrays.

Everything follows from the first partial derivatives of the look-ups P(rho, u) and T(rho, u) (SI:
rho kg/m^3, u J/kg, P Pa, T K), by the first law alone (no Maxwell relation, so the identities below
hold for any table, consistent or not):

- (dP/du)_rho, (dP/drho)_u;  Grueneisen gamma = (1/rho)(dP/du)_rho;
- K_S = rho (dP/drho)_s = rho (dP/drho)_u + (P/rho)(dP/du)_rho (Pa), since du = P/rho^2 drho at
  constant s; ``c_S = sqrt(K_S/rho)`` is the look-up's own isentropic sound speed (for tables it can
  differ from the tabulated c that SWIFT interpolates);
- c_v = 1/(dT/du)_rho (J/K/kg); K_T = rho (dP/drho)_T = rho [(dP/drho)_u - (dP/du)_rho (dT/drho)_u /
  (dT/du)_rho] (Pa); alpha = (dP/dT)_rho / K_T (1/K), with (dP/dT)_rho = (dP/du)_rho / (dT/du)_rho;
- c_p = (dh/dT)_P = [(dP/drho)_u + P/rho^2 (dP/du)_rho] / [(dT/du)_rho (dP/drho)_u - (dT/drho)_u
  (dP/du)_rho] (J/K/kg), so that c_p/c_v = K_S/K_T.

How the partials are taken: SESAME-style tables differentiate their own interpolant inside the cell
that SWIFT's look-up uses (ln P is bilinear in (ln rho, ln u) and ln T is linear in each, so the
derivative is exact for the look-up inside a cell; at a node it is the slope of the cell the bracket
search picks, i.e. one-sided; where SWIFT's lowest-T fall-back fires, (dP/du)_rho is 0 as the
look-up is flat there). Other models (Tillotson, HM80, ideal gas) use centred differences of their
look-ups with relative steps of :data:`STEP` in rho and u (1e-3 where the look-up computes in float32,
whose round-off a smaller step would amplify; 1e-5 otherwise).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from eostool.model import FloatArray

EoS = Any  # an eostool.eos.base.EoS (which imports this module lazily)

#: The derivative outputs, in the order they are listed: name -> (SI unit, description).
DERIVATIVES = {
    "gamma": ("1", "Grueneisen parameter (1/rho)(dP/du)_rho"),
    "cv": ("J/K/kg", "specific heat capacity at constant volume (du/dT)_rho"),
    "cp": ("J/K/kg", "specific heat capacity at constant pressure (dh/dT)_P"),
    "KT": ("Pa", "isothermal bulk modulus rho (dP/drho)_T"),
    "KS": ("Pa", "isentropic bulk modulus rho (dP/drho)_s"),
    "alpha": ("1/K", "volumetric thermal expansion -(1/rho)(drho/dT)_P"),
    "dPdrho_u": ("m^2/s^2", "(dP/drho) at constant u"),
    "dPdu_rho": ("kg/m^3", "(dP/du) at constant rho"),
}
#: The derivatives that need a temperature look-up T(rho, u).
NEED_T = ("cv", "cp", "KT", "alpha")
#: Relative steps of the centred differences: (float32 look-ups, float64 look-ups).
STEP = (1e-3, 1e-5)


def partials(eos: EoS, rho: FloatArray, u: FloatArray, with_T: bool) -> dict[str, FloatArray]:
    """P, T and the log-partials of the (rho, u) look-ups at 1-D points: ``P``, ``dP_dlnrho``
    (= rho (dP/drho)_u, Pa), ``dP_dlnu`` (= u (dP/du)_rho, Pa) and, ``with_T``, ``T``,
    ``dT_dlnrho`` and ``dT_dlnu`` (K)."""
    own = getattr(eos, "partials", None)  # a table's derivative of its own interpolant
    if own is not None:
        return own(rho, u, with_T)
    float32 = getattr(eos, "precision", None) == "float32" or getattr(eos, "computes_in_float32", False)
    h = STEP[0] if float32 else STEP[1]
    up, down = np.exp(h), np.exp(-h)
    out: dict[str, FloatArray] = {}
    names = [("P", eos.pressure)] + ([("T", eos.temperature)] if with_T else [])
    for name, look_up in names:
        out[name] = np.asarray(look_up(rho, u), dtype=np.float64)
        out[f"d{name}_dlnrho"] = (np.asarray(look_up(rho * up, u)) - np.asarray(look_up(rho * down, u))) / (
            2 * h
        )
        out[f"d{name}_dlnu"] = (np.asarray(look_up(rho, u * up)) - np.asarray(look_up(rho, u * down))) / (
            2 * h
        )
    return out


def sesame_partials(eos: Any, rho: FloatArray, u: FloatArray, with_T: bool) -> tuple[FloatArray, ...]:
    """The partials of a SESAME-style table's interpolant inside the look-up's own cell, as
    :func:`partials` names them, in that order (P, dP_dlnrho, dP_dlnu and, ``with_T``, T, dT_dlnrho,
    dT_dlnu): the compiled kernel's (:mod:`eostool.eos.kernels.sesame_state`) where
    :func:`~eostool.eos.compiled.kernels` chooses it, the same numbers."""
    from eostool.eos.compiled import kernels

    module = kernels("sesame", np.size(rho), "sesame_state")
    if module is not None:
        return module.partials_of(eos, rho, u, with_T)

    def compute(r: FloatArray, y: FloatArray) -> tuple[FloatArray, ...]:
        cells = eos._locate(r, y)
        prep = eos.prepared
        f64 = np.float64
        w_1, w_2, fire = eos._P_weights(cells)
        p_1 = np.take(eos._log_P_pairs, cells.cell_1)
        p_2 = np.take(eos._log_P_pairs, cells.cell_2)
        u_1 = np.take(eos._log_u_pairs, cells.cell_1)
        u_2 = np.take(eos._log_u_pairs, cells.cell_2)
        a = cells.w_rho.astype(f64)
        d_log_rho = prep.log_rho[cells.i_rho + 1].astype(f64) - prep.log_rho[cells.i_rho].astype(f64)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # d(weight)/d(ln u) in each row: 0 where SWIFT's duplicate rule or its fall-back fixes it
            span_1 = u_1.imag.astype(f64) - u_1.real.astype(f64)
            span_2 = u_2.imag.astype(f64) - u_2.real.astype(f64)
            dw_1 = np.where(span_1 > 0, 1.0 / span_1, 0.0)
            dw_2 = np.where(span_2 > 0, 1.0 / span_2, 0.0)
            lower = (1 - w_1.astype(f64)) * p_1.real + w_1.astype(f64) * p_1.imag
            upper = (1 - w_2.astype(f64)) * p_2.real + w_2.astype(f64) * p_2.imag
            P = eos._pressure(cells).astype(f64)
            dlnP_dlnrho = (upper - lower) / d_log_rho
            dlnP_dlnu = np.where(
                fire, 0.0, (1 - a) * (p_1.imag - p_1.real) * dw_1 + a * (p_2.imag - p_2.real) * dw_2
            )
            result = [P, P * dlnP_dlnrho, P * dlnP_dlnu]
            if with_T:
                log_T = prep.log_T.astype(f64)
                dT_1 = log_T[cells.i_u_1 + 1] - log_T[cells.i_u_1]
                dT_2 = log_T[cells.i_u_2 + 1] - log_T[cells.i_u_2]
                log_T_1 = log_T[cells.i_u_1] + cells.w_u_1 * dT_1
                log_T_2 = log_T[cells.i_u_2] + cells.w_u_2 * dT_2
                T = eos._temperature(cells).astype(f64)
                dlnT_dlnrho = (log_T_2 - log_T_1) / d_log_rho
                dlnT_dlnu = (1 - a) * dT_1 * dw_1 + a * dT_2 * dw_2
                result += [T, T * dlnT_dlnrho, T * dlnT_dlnu]
        for values in result:
            values[cells.zero] = np.nan
        return tuple(result)

    return eos._on_points(rho, u, compute)


def derivatives(
    eos: EoS, rho: FloatArray, u: FloatArray, names: tuple[str, ...] | list[str]
) -> dict[str, FloatArray]:
    """The derivative outputs ``names`` (keys of :data:`DERIVATIVES`) at 1-D points (rho in kg/m^3,
    u in J/kg), in SI units; see the module notes for the formulas and how the partials are taken."""
    rho = np.asarray(rho, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    with_T = any(n in NEED_T for n in names)
    d = partials(eos, rho, u, with_T)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        P_u = d["dP_dlnu"] / u
        P_r = d["dP_dlnrho"] / rho
        out = {
            "dPdu_rho": P_u,
            "dPdrho_u": P_r,
            "gamma": P_u / rho,
            "KS": rho * P_r + d["P"] * P_u / rho,
        }
        if with_T:
            T_u = d["dT_dlnu"] / u
            T_r = d["dT_dlnrho"] / rho
            KT = rho * (P_r - P_u * T_r / T_u)
            out |= {
                "cv": 1.0 / T_u,
                "KT": KT,
                "alpha": (P_u / T_u) / KT,
                "cp": (P_r + d["P"] * P_u / rho**2) / (T_u * P_r - T_r * P_u),
            }
    return {n: out[n] for n in names}
