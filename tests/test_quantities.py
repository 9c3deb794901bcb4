"""Every quantity from every pair of inputs (eostool.eos.quantities, inverse, derivatives): closed forms
for the ideal gas, hand-derived Tillotson derivatives, and real tables against their own look-ups."""

from __future__ import annotations

import numpy as np
import pytest

from eostool.eos.base import Flag
from eostool.eos.ideal_gas import IdealGas
from eostool.eos.inverse import PAIRS, state
from eostool.eos.quantities import QUANTITIES, available, evaluate_state
from eostool.eos.tillotson import PARAMS, Tillotson
from eostool.errors import EosToolError, UnsupportedError

GAMMA, C_V = 1.4, 718.0


@pytest.fixture
def gas():
    return IdealGas(gamma=GAMMA, c_v=C_V)


def gas_states(n=200, seed=1):
    rng = np.random.default_rng(seed)
    return 10 ** rng.uniform(-3, 4, n), 10 ** rng.uniform(2, 8, n)


def test_ideal_gas_derivatives_match_their_closed_forms(gas):
    rho, u = gas_states()
    P, T = (GAMMA - 1) * rho * u, u / C_V
    names = ("gamma", "cv", "cp", "KT", "KS", "alpha", "dPdrho_u", "dPdu_rho")
    got, flags = evaluate_state(gas, {"rho": rho, "u": u}, names)
    expected = {
        "gamma": np.full_like(rho, GAMMA - 1),
        "cv": np.full_like(rho, C_V),
        "cp": np.full_like(rho, GAMMA * C_V),
        "KT": P,  # isothermal: P = rho (gamma - 1) c_v T
        "KS": GAMMA * P,
        "alpha": 1 / T,
        "dPdrho_u": (GAMMA - 1) * u,
        "dPdu_rho": (GAMMA - 1) * rho,
    }
    for name in names:
        np.testing.assert_allclose(got[name], expected[name], rtol=1e-8, err_msg=name)
    assert not flags.any()


@pytest.mark.parametrize("pair", PAIRS, ids=["-".join(p) for p in PAIRS])
def test_ideal_gas_every_pair_returns_to_its_forward_state(gas, pair):
    rho, u = gas_states()
    forward = {"rho": rho, "u": u, "T": u / C_V, "P": (GAMMA - 1) * rho * u, "s": gas.entropy(rho, u)}
    got_rho, got_u, flags = state(gas, {k: forward[k] for k in pair})
    np.testing.assert_allclose(got_rho, rho, rtol=1e-12)
    np.testing.assert_allclose(got_u, u, rtol=1e-12)
    assert not flags.any()


def test_ideal_gas_without_c_v_refuses_temperature_pairs_in_one_line():
    with pytest.raises(UnsupportedError, match="cannot answer this pair: it has no temperature") as err:
        state(IdealGas(), {"P": 1e5, "T": 300.0})
    assert "\n" not in str(err.value)


def test_unknown_pair_and_unknown_quantity_are_one_line_errors(gas):
    with pytest.raises(EosToolError, match=r"not a pair eostool solves; give one of \(rho, u\)"):
        evaluate_state(gas, {"u": 1.0, "T": 2.0})
    with pytest.raises(EosToolError, match="unknown quantity zeta"):
        evaluate_state(gas, {"rho": 1.0, "u": 2.0}, ["zeta"])


def test_tillotson_gamma_and_bulk_modulus_match_hand_derivatives_in_compression():
    p = PARAMS["Til_iron"]
    eos = Tillotson(p)
    rho = np.array([8000.0, 9000.0, 11000.0, 14000.0])
    u = np.array([1e4, 1e5, 1e6, 2e6])  # compressed branch: rho > rho_0 (SWIFT uses it for any u there)
    eta = rho / p.rho_0
    mu = eta - 1
    w0 = u / (p.u_0 * eta**2) + 1
    P = (p.a + p.b / w0) * rho * u + p.A * mu + p.B * mu**2
    dPdu = rho * (p.a + p.b / w0**2)  # d/du [u / w0] = 1 / w0^2
    dPdrho = p.a * u + p.b * u * (1 / w0 + 2 * (w0 - 1) / w0**2) + (p.A + 2 * p.B * mu) / p.rho_0
    got, _ = evaluate_state(eos, {"rho": rho, "u": u}, ["P", "gamma", "dPdu_rho", "dPdrho_u", "KS"])
    np.testing.assert_allclose(got["P"], P, rtol=1e-5)  # SWIFT computes eta in float32
    np.testing.assert_allclose(got["gamma"], dPdu / rho, rtol=1e-4)
    np.testing.assert_allclose(got["dPdrho_u"], dPdrho, rtol=1e-4)
    np.testing.assert_allclose(got["KS"], rho * dPdrho + P * dPdu / rho, rtol=1e-4)
    # K_S against SWIFT's own Tillotson sound speed (an analytic c^2 = (dP/drho)_s)
    np.testing.assert_allclose(got["KS"], rho * eos.sound_speed(rho, u) ** 2, rtol=1e-3)


@pytest.mark.parametrize("pair", [("rho", "P"), ("P", "u"), ("P", "T"), ("rho", "T")])
def test_tillotson_inverses_round_trip(pair):
    eos = Tillotson(PARAMS["Til_granite"])
    rng = np.random.default_rng(3)
    rho = rng.uniform(2800.0, 6000.0, 300)
    u = 10 ** rng.uniform(4, 7, 300)
    T = eos.temperature(rho, u)
    forward = {"rho": rho, "u": u, "P": eos.pressure(rho, u), "T": T}
    if "T" in pair:
        forward["P"] = eos.pressure_from_temperature(rho, T)
        forward["u"] = eos.internal_energy_from_temperature(rho, T)
    got_rho, got_u, flags = state(eos, {k: forward[k] for k in pair})
    unique = (flags & Flag.MULTIPLE_ROOTS) == 0
    assert unique.mean() > 0.9
    np.testing.assert_allclose(got_rho[unique], rho[unique], rtol=1e-6)
    np.testing.assert_allclose(got_u[unique], forward["u"][unique], rtol=1e-5)


def test_available_lists_only_what_the_model_gives(gas):
    assert "cv" not in available(IdealGas(), ("rho", "u"))
    assert set(available(gas, ("P", "T"))) >= {"rho", "u", "c", "cv", "cp", "KT", "KS", "alpha"}
    assert all(q in QUANTITIES for q in available(gas, ("rho", "u")))


# --- real tables ------------------------------------------------------------------------------------
TABLES = [
    "ANEOS_iron_S20.txt.gz",
    "ANEOS_forsterite_S19.txt.gz",
    "SESAME_iron_2140.txt",
    "SESAME_basalt_7530.txt",
    "SESAME_water_7154.txt",
    "SS08_water.txt",
    "CMS19_H.txt",
    "CMS19_He.txt",
    "CD21_HHe.txt",
]


def table_eos(real_table, name, precision="float32"):
    import eostool

    path = real_table(f"swift/{name}")
    return eostool.material(path, precision=precision)


def interior_states(eos, n, seed=0):
    """(rho, T, u) drawn in the middle of random cells of the table, away from the edges."""
    prep = eos.prepared
    rng = np.random.default_rng(seed)
    i = rng.integers(1, prep.rho.size - 2, n)
    j = rng.integers(1, prep.T.size - 2, n)
    a, b = rng.uniform(0.2, 0.8, n), rng.uniform(0.2, 0.8, n)
    rho = np.exp(prep.log_rho[i] + a * (prep.log_rho[i + 1] - prep.log_rho[i]))
    T = np.exp(prep.log_T[j] + b * (prep.log_T[j + 1] - prep.log_T[j]))
    return rho.astype(np.float64), T.astype(np.float64)


@pytest.mark.parametrize("name", ["ANEOS_iron_S20.txt.gz", "SESAME_basalt_7530.txt"])
def test_table_derivatives_match_centred_differences_of_the_look_up(real_table, name):
    eos = table_eos(real_table, name, precision="float64")
    rho, T = interior_states(eos, 4000)
    u = eos.internal_energy_from_temperature(rho, T)
    got, flags = evaluate_state(eos, {"rho": rho, "u": u}, ["P", "T", "dPdrho_u", "dPdu_rho", "cv"])
    h = 1e-7  # inside the cell: the look-up is smooth there
    fd_rho = (eos.pressure(rho * (1 + h), u) - eos.pressure(rho * (1 - h), u)) / (2 * h * rho)
    fd_u = (eos.pressure(rho, u * (1 + h)) - eos.pressure(rho, u * (1 - h))) / (2 * h * u)
    fd_T = (eos.temperature(rho, u * (1 + h)) - eos.temperature(rho, u * (1 - h))) / (2 * h * u)
    # smooth single-phase: no flag, and the centred difference agrees with both one-sided ones
    one_sided = (eos.pressure(rho, u * (1 + h)) - got["P"]) / (h * u)
    smooth = (flags == 0) & np.isclose(one_sided, fd_u, rtol=1e-4) & (got["P"] > 0)
    assert smooth.mean() > 0.3
    for value, fd in ((got["dPdrho_u"], fd_rho), (got["dPdu_rho"], fd_u), (1 / got["cv"], fd_T)):
        np.testing.assert_allclose(value[smooth], fd[smooth], rtol=1e-4, atol=1e-12 * np.abs(fd).max())


@pytest.mark.parametrize("name", ["ANEOS_iron_S20.txt.gz", "SESAME_water_7154.txt"])
def test_table_identities_and_sound_speed(real_table, name):
    eos = table_eos(real_table, name)
    rho, T = interior_states(eos, 4000, seed=2)
    got, flags = evaluate_state(eos, {"rho": rho, "T": T}, ["c", "KS", "KT", "cv", "cp"])
    ok = (flags == 0) & (got["KT"] > 0) & (got["cv"] > 0) & (got["KS"] > 0) & (got["cp"] > 0)
    ok &= np.isfinite(got["cv"]) & np.isfinite(got["cp"])  # (dT/du)_rho = 0 on a flat T row: c_v infinite
    ok &= got["KS"] < 1e3 * got["KT"]  # K_T near 0 by cancellation: the ratio is ill-conditioned there
    assert ok.mean() > 0.5
    np.testing.assert_allclose(got["cp"][ok] / got["cv"][ok], got["KS"][ok] / got["KT"][ok], rtol=1e-6)
    # c^2 = K_S / rho: the tabulated c against the look-up's own isentropic modulus (the table's
    # consistency: most smooth states agree to a few per cent)
    ratio = got["c"][ok] ** 2 * rho[ok] / got["KS"][ok]
    assert np.median(np.abs(ratio - 1)) < 0.05


@pytest.mark.parametrize("name", TABLES)
def test_table_inverses_round_trip_on_random_states(real_table, name):
    eos = table_eos(real_table, name)
    rho, T = interior_states(eos, 10_000, seed=5)
    u = eos.internal_energy_from_temperature(rho, T)
    P = eos.pressure(rho, u)
    keep = P > 0
    rho, T, u, P = rho[keep], T[keep], u[keep], P[keep]
    rates = {}
    for pair in [("rho", "P"), ("P", "u")] + ([("rho", "s"), ("P", "s")] if eos.has_entropy else []):
        forward = {"rho": rho, "u": u, "P": P}
        if "s" in pair:
            forward["s"] = eos.entropy(rho, u)
        got_rho, got_u, flags = state(eos, {k: forward[k] for k in pair})
        solved = np.isfinite(got_rho) & np.isfinite(got_u)
        # H/He tables: SWIFT's fall-back makes P(rho, u) jump over wide regions, where no root exists
        assert solved.mean() > (0.7 if name.startswith(("CMS19", "CD21")) else 0.95), pair
        # the solved state meets the condition asked to the round-off of the float32 look-up: 5e-4,
        # or where the look-up is steeper (a condensed branch at low P), its change over one float32
        # ulp of the unknown's log (the look-up's input)
        if "P" in pair:
            r, e = got_rho[solved], got_u[solved]
            back = eos.pressure(r, e)
            rel = np.abs(back - P[solved]) / P[solved]
            ulp = 2.0**-23 * np.maximum(1.0, np.abs(np.log(e if pair == ("rho", "P") else r)))
            if pair == ("rho", "P"):
                sides = [eos.pressure(r, e * (1 + d * ulp)) for d in (-1, 1)]
            elif pair == ("P", "s"):  # along the isentrope
                s = forward["s"][solved]
                sides = [
                    eos.pressure(r * (1 + d * ulp), eos.internal_energy_from_entropy(r * (1 + d * ulp), s))
                    for d in (-1, 1)
                ]
            else:
                sides = [eos.pressure(r * (1 + d * ulp), e) for d in (-1, 1)]
            step = np.maximum(*(np.abs(side - back) for side in sides)) / P[solved]
            assert np.quantile(rel - np.maximum(5e-4, 2 * step), 0.99) < 0, pair
        rates["-".join(pair)] = (
            f"multiple roots {((flags & Flag.MULTIPLE_ROOTS) != 0).mean():.4f}, solved {solved.mean():.4f}"
        )
    print(name, "multiple-root rates", rates)


def test_the_solver_sets_the_documented_flag_bits():
    from eostool.eos import inverse

    assert inverse.MULTIPLE_ROOTS == Flag.MULTIPLE_ROOTS == 8192
    assert inverse.NO_ROOT == Flag.NO_ROOT
    assert Flag.describe(8192 | 64) == "no_root|multiple_roots"
