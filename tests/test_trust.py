"""The trust classification of a table's nodes (eostool.eos.trust), its flags on query points, and what
it finds in the real tables (each verified against the data by hand first)."""

from __future__ import annotations

import numpy as np
import pytest

import eostool
from eostool.eos.base import Flag
from eostool.eos.sesame import Sesame
from eostool.eos.trust import Kind, classify, components
from eostool.formats.registry import read_table
from eostool.model import SesameTable

RHO = np.geomspace(100.0, 1.0e5, 12)  # kg/m^3
TEMPS = np.geomspace(100.0, 1.0e5, 10)  # K


def smooth() -> tuple[np.ndarray, np.ndarray]:
    """P and u of a smooth single-phase material: P = 1e3 rho T + 0.1 rho^2 (rises with rho and T),
    u = 1e3 T + 10 rho (rises with T)."""
    R, TT = np.meshgrid(RHO, TEMPS, indexing="ij")
    return 1.0e3 * R * TT + 0.1 * R**2, 1.0e3 * TT + 10.0 * R


def table_of(P: np.ndarray, u: np.ndarray) -> SesameTable:
    shape = P.shape
    return SesameTable(
        RHO.copy(),
        TEMPS.copy(),
        u=u,
        P=P,
        c=np.full(shape, 1e3),
        s=np.full(shape, 1e3),
        version_date=20220714,
    )


def test_a_smooth_single_phase_table_has_no_untrusted_node():
    P, u = smooth()
    trust = classify(RHO, TEMPS, P, u)
    assert not trust.bits.any()
    assert trust.regions() == []


def test_values_copied_up_to_the_last_density_are_held_and_one_region():
    P, u = smooth()
    P[7:, 3:5] = P[6, 3:5]  # ANEOS_forsterite's pattern: rows above 6 copy row 6 at two isotherms
    u[7:, 3:5] = u[6, 3:5]
    trust = classify(RHO, TEMPS, P, u)
    held = np.zeros(P.shape, bool)
    held[6:, 3:5] = True  # the copied nodes and the one they copy
    np.testing.assert_array_equal(trust.mask(Kind.HELD), held)
    (region,) = trust.regions(Kind.HELD)
    assert region.kind == Kind.HELD
    assert (region.rho_min, region.rho_max) == (RHO[6], RHO[-1])
    assert (region.T_min, region.T_max) == (TEMPS[3], TEMPS[4])
    assert region.count == 12
    assert (region.i_rho, region.i_T) == ((6, 11), (3, 4))


def test_u_and_P_unchanged_from_one_isotherm_to_the_next_are_held():
    P, u = smooth()
    P[4, 6], u[4, 6] = P[4, 5], u[4, 5]  # u must rise with T at fixed rho
    trust = classify(RHO, TEMPS, P, u)
    assert np.argwhere(trust.mask(Kind.HELD)).tolist() == [[4, 5], [4, 6]]


def test_a_coexistence_plateau_is_not_held_even_where_u_is_flat():
    P, u = smooth()
    # at three isotherms P is flat from row 2 to row 7 (P_sat) and rises onto the condensed branch at
    # row 8; at low T u is flat too (vapour mass fraction ~ 0), as in ANEOS_iron's dome
    for j in (2, 3, 4):
        P[2:8, j] = P[2, j]
        u[2:8, j] = u[2, j]
    trust = classify(RHO, TEMPS, P, u)
    assert not trust.mask(Kind.HELD).any()
    assert not trust.mask(Kind.P_FALLS).any()


def test_a_floor_tension_and_a_falling_column_are_found_apart():
    P, u = smooth()
    P[0:2, 0:4] = 1e-21  # a placeholder floor over two rows and four columns
    P[5, 1:3] = -2.0e6  # tension
    P[9, 6] = 0.01 * P[9, 5]  # P falls by 99 % from one isotherm to the next
    trust = classify(RHO, TEMPS, P, u)
    floor = np.zeros(P.shape, bool)
    floor[0:2, 0:4] = True
    np.testing.assert_array_equal(trust.mask(Kind.FLOOR), floor)
    assert np.argwhere(trust.mask(Kind.TENSION)).tolist() == [[5, 1], [5, 2]]
    # the falling step (5 -> 6) and the rise after it (6 -> 7) is no fall
    assert np.argwhere(trust.mask(Kind.P_FALLS)).tolist() == [[9, 5], [9, 6]]
    kinds = [r.kind for r in trust.regions()]
    assert kinds == [Kind.FLOOR, Kind.P_FALLS, Kind.TENSION]


def test_a_small_fall_of_P_with_T_is_physics_not_a_defect():
    P, u = smooth()
    # water near 4 C at P ~ 0: (dP/dT)_rho = alpha K < 0, about 1e-4 of K over a grid step
    R, TT = np.meshgrid(RHO, TEMPS, indexing="ij")
    K = 2.2e9  # Pa
    P = K * np.log(R / RHO[5]) + 1e3 * TT  # P ~ 0 at row 5, rising with rho at the bulk modulus K
    P[5, 6] = P[5, 5] - 1e-4 * K
    assert P[5, 6] < P[5, 5] * (1 - 0.01)  # much more than 1 % of P ...
    trust = classify(RHO, TEMPS, P, u)
    assert not trust.mask(Kind.P_FALLS).any()  # ... but far less than 1 % of K


def test_u_below_that_of_a_colder_node_is_below_the_cold_curve():
    P, u = smooth()
    u[3, 6] = 0.9 * u[3, 4]  # below both colder nodes 4 and 5
    trust = classify(RHO, TEMPS, P, u)
    # the node and the colder ones above it (SWIFT's monotonic fix rewrites 4 and 5 to it)
    assert np.argwhere(trust.mask(Kind.BELOW_COLD)).tolist() == [[3, 4], [3, 5], [3, 6]]
    u[3, 6] = u[3, 5] * (1 - 1e-7)  # a fall at the 7th digit changes nothing a user would see
    assert not classify(RHO, TEMPS, P, u).mask(Kind.BELOW_COLD).any()


def test_components_are_four_connected():
    mask = np.array([[1, 1, 0, 0], [0, 1, 0, 1], [1, 0, 0, 1], [1, 0, 1, 1]], bool)
    labels, count = components(mask)
    assert count == 3
    assert labels[0, 0] == labels[0, 1] == labels[1, 1]
    assert labels[2, 0] == labels[3, 0] != labels[0, 0]  # diagonal contact is not a connection
    assert labels[1, 3] == labels[2, 3] == labels[3, 3] == labels[3, 2]
    assert (labels > 0).sum() == mask.sum()


# --- flags on query points --------------------------------------------------------------------------
def held_eos() -> Sesame:
    P, u = smooth()
    P[7:, 3:5] = P[6, 3:5]
    u[7:, 3:5] = u[6, 3:5]
    return Sesame(table_of(P, u), precision="float64")


def test_a_rho_T_point_in_a_cell_with_a_held_corner_carries_the_held_flag():
    eos = held_eos()
    inside = np.sqrt(RHO[8] * RHO[9]), np.sqrt(TEMPS[3] * TEMPS[4])
    edge = np.sqrt(RHO[8] * RHO[9]), np.sqrt(TEMPS[4] * TEMPS[5])  # corners at T_4 (held) and T_5
    away = np.sqrt(RHO[2] * RHO[3]), np.sqrt(TEMPS[7] * TEMPS[8])
    flags = eos.flags_rho_T([inside[0], edge[0], away[0]], [inside[1], edge[1], away[1]])
    # (the copies also fall below the P of colder nodes: P_FALLS_WITH_T where that step is read)
    assert [int(f) & Flag.HELD for f in flags] == [Flag.HELD, Flag.HELD, 0]
    assert flags[2] == 0
    # on the node T_5 itself the held T_4 nodes have zero weight
    assert eos.flags_rho_T(RHO[8], TEMPS[5]) == 0


def test_a_rho_u_point_reading_held_nodes_carries_the_held_flag():
    eos = held_eos()
    _, u = smooth()
    rho = np.sqrt(RHO[2] * RHO[3])  # a trusted cell: no flag
    assert eos.flags(rho, np.sqrt(u[2, 6] * u[2, 7])) == 0
    rho = RHO[9]  # between the held u of T_3 and T_4 at a held density
    u_held = np.sqrt(u[6, 3] * u[6, 4])
    assert eos.flags(rho, u_held) & Flag.HELD
    assert "held" in Flag.describe(int(eos.flags(rho, u_held))).split("|")


def test_tension_and_floor_nodes_flag_the_points_that_read_them():
    P, u = smooth()
    P[0:2, 0:4] = 1e-21
    P[5, 1:3] = -2.0e6
    eos = Sesame(table_of(P, u))
    assert eos.flags_rho_T(np.sqrt(RHO[0] * RHO[1]), np.sqrt(TEMPS[1] * TEMPS[2])) & Flag.FLOOR
    assert eos.flags_rho_T(np.sqrt(RHO[5] * RHO[6]), np.sqrt(TEMPS[1] * TEMPS[2])) & Flag.TENSION
    assert Flag.describe(int(Flag.TENSION | Flag.FLOOR)) == "floor|tension"


# --- the real tables ----------------------------------------------------------------------------------
def real(real_table, name: str) -> SesameTable:
    return read_table(real_table(f"swift/{name}"))


def test_aneos_forsterite_held_block_is_found_and_flagged(real_table):
    table = real(real_table, "ANEOS_forsterite_S19.txt.gz")
    rho, P, u = np.asarray(table.rho), np.asarray(table.P), np.asarray(table.u)
    trust = classify(table.rho, table.T, table.P, table.u)
    held = [r for r in trust.regions() if r.kind == Kind.HELD]
    assert len(held) == 1
    (region,) = held
    # by hand: at T = 119.9 K (column 4) every density from 3466 kg/m^3 (row 463) up holds the same
    # P = 8.615 GPa and u = 91105 J/kg; the rows below differ
    j = 4
    same = (P[:, j] == P[463, j]) & (u[:, j] == u[463, j])
    assert np.flatnonzero(same).tolist() == list(range(463, rho.size))
    assert region.rho_min == rho[463] == 3466.0
    assert region.rho_max == rho[-1]
    assert region.T_min == pytest.approx(119.8953)
    assert region.T_max == pytest.approx(1433, rel=1e-3)
    assert trust.mask(Kind.HELD)[463:, j].all()
    assert not trust.mask(Kind.HELD)[:463, j].any()
    # the issue's query point reads them
    eos = Sesame(table, precision="float32")
    assert eos.flags(6018.0, 1.0e6) & Flag.HELD


def test_aneos_iron_floor_is_flagged_and_its_dome_is_not_held(real_table):
    table = real(real_table, "ANEOS_iron_S20.txt.gz")
    P, u = np.asarray(table.P), np.asarray(table.u)
    trust = classify(table.rho, table.T, table.P, table.u)
    floor = P[P > 0].min()
    assert floor == pytest.approx(1e-21, rel=1e-6)
    np.testing.assert_array_equal(trust.mask(Kind.FLOOR) & (P > 0) & (u > 1e-4), (P == floor) & (u > 1e-4))
    eos = Sesame(table, precision="float32")
    flags = eos.flags_rho_T([7850.0, 8000.0], [300.0, 300.0])
    assert all(int(f) & Flag.FLOOR for f in flags)
    # the dome at T = 1896 K: P flat (0.1723 Pa) and u flat to 7 digits from 0.26 to 6750 kg/m^3
    j = int(np.argmin(np.abs(np.asarray(table.T) - 1896.0)))
    plateau = P[:, j] == P[150, j]
    assert plateau.sum() > 100
    assert not (trust.bits[plateau, j] & ~np.uint8(Kind.PHASE_EDGE)).any()
    # only the plateau's two ends border a single phase: the vapour and the liquid edge
    edge = np.nonzero(plateau & trust.mask(Kind.PHASE_EDGE)[:, j])[0]
    assert edge.tolist() == [np.nonzero(plateau)[0][0], np.nonzero(plateau)[0][-1]]
    # the held nodes: the cold 50-144 K columns above 9605 kg/m^3, one region
    (held,) = [r for r in trust.regions() if r.kind == Kind.HELD]
    assert (held.rho_min, held.rho_max, held.T_min, held.T_max) == (9605.0, 29900.0, 50.0, 144.0)


#: What each real table holds, as the data shows (see the report of issue 19): kinds with regions.
#: Phase edges wherever a table has flat-P plateaus: the ANEOS domes and melting, SESAME iron's dome,
#: SS08's sublimation plateau, CMS19's flat runs.
CONTENTS = {
    "ANEOS_forsterite_S19.txt.gz": {Kind.FLOOR, Kind.HELD, Kind.BELOW_COLD, Kind.PHASE_EDGE},
    "ANEOS_iron_S20.txt.gz": {Kind.FLOOR, Kind.HELD, Kind.BELOW_COLD, Kind.PHASE_EDGE},
    # floor: the rho = 0 placeholder row (P = 0); held: u flat in T at >2.8e5 kg/m^3
    "SESAME_iron_2140.txt": {Kind.FLOOR, Kind.HELD, Kind.TENSION, Kind.PHASE_EDGE},
    "SESAME_basalt_7530.txt": {Kind.FLOOR, Kind.HELD, Kind.TENSION},
    "SESAME_water_7154.txt": {Kind.FLOOR, Kind.TENSION, Kind.BELOW_COLD},
    # its sublimation plateau is not held; P zig-zags in T by ~3 % at 4667-5000 kg/m^3, 1800-2600 K
    "SS08_water.txt": {Kind.FLOOR, Kind.P_FALLS, Kind.TENSION, Kind.BELOW_COLD, Kind.PHASE_EDGE},
    # floor: one u = inf node
    "CMS19_H.txt": {Kind.FLOOR, Kind.HELD, Kind.P_FALLS, Kind.BELOW_COLD, Kind.PHASE_EDGE},
    "CMS19_He.txt": {Kind.HELD, Kind.P_FALLS, Kind.BELOW_COLD, Kind.PHASE_EDGE},
    "CD21_HHe.txt": {Kind.HELD, Kind.P_FALLS, Kind.BELOW_COLD},
}


@pytest.mark.parametrize("name", sorted(CONTENTS), ids=lambda n: n.split(".")[0])
def test_every_real_table_is_classified_as_its_data_shows(real_table, name):
    table = real(real_table, name)
    P = np.asarray(table.P)
    trust = classify(table.rho, table.T, table.P, table.u)
    regions = trust.regions()
    assert {r.kind for r in regions} == CONTENTS[name]
    # tension is exactly the negative pressures of the file; region counts add up to the masks
    np.testing.assert_array_equal(trust.mask(Kind.TENSION), P < 0)
    for kind in Kind:
        if kind:
            assert sum(r.count for r in regions if r.kind == kind) == trust.mask(kind).sum()


def test_the_material_api_and_the_issue_query_flag_held(real_table):
    path = real_table("swift/ANEOS_forsterite_S19.txt.gz")
    eos = eostool.material("ANEOS_forsterite", table=path)
    out = eos.evaluate(6018.0, 1.0e6)
    assert out["P"] == pytest.approx(3.61e10, rel=1e-2)  # the held nodes' number, now flagged
    assert Flag.describe(int(eos.flags(6018.0, 1.0e6))) == "held"


class DictStore:
    """An ArrayStore in memory."""

    def __init__(self):
        self.sets = {}

    def load(self, name):
        return self.sets.get(name)

    def save(self, name, arrays):
        self.sets[name] = {k: np.array(v) for k, v in arrays.items()}


def test_the_classification_is_kept_in_the_store_and_read_back():
    P, u = smooth()
    P[7:, 3:5], u[7:, 3:5] = P[6, 3:5], u[6, 3:5]
    store = DictStore()
    first = Sesame(table_of(P, u), store=store).trust
    (key,) = [k for k in store.sets if k.startswith("trust-")]
    store.sets[key]["bits"][0, 0] = int(Kind.TENSION)  # what is read back is the kept copy
    again = Sesame(table_of(P, u), store=store).trust
    assert again.mask(Kind.TENSION)[0, 0]
    np.testing.assert_array_equal(again.mask(Kind.HELD), first.mask(Kind.HELD))


def test_a_cell_across_the_dome_edge_is_flagged_and_one_off_it_is_not(real_table):
    # ANEOS_iron's 1-bar liquid at 2000 K (rho ~6865 kg/m^3) is a fraction 1e-6 of its bulk modulus
    # away from the dome's liquid edge, so its cell has corners in the dome, where the table's c is
    # the two-phase mixture's (~3e-6 m/s): ln c interpolated across the edge gives ~1.5 m/s, where
    # liquid iron's is ~3.8 km/s. The look-up says so.
    table = real(real_table, "ANEOS_iron_S20.txt.gz")
    eos = Sesame(table)
    rho, T = eos.density_from_pressure_temperature(1e5, 2000.0), 2000.0
    assert 6800 < rho < 6950
    u = eos.internal_energy_from_temperature(rho, T)
    assert eos.sound_speed(rho, u) < 100  # the interpolation across the edge
    assert eos.flags(rho, u) & Flag.PHASE_EDGE
    assert eos.flags_rho_T(rho, T) & Flag.PHASE_EDGE
    # at 10 GPa the same liquid is well inside the condensed branch: c is a liquid's, no flag
    rho_deep = eos.density_from_pressure_temperature(1e10, 2000.0)
    u_deep = eos.internal_energy_from_temperature(rho_deep, T)
    assert 3000 < eos.sound_speed(rho_deep, u_deep) < 6000
    assert not eos.flags(rho_deep, u_deep) & Flag.PHASE_EDGE
    assert not eos.flags_rho_T(rho_deep, T) & Flag.PHASE_EDGE


def test_phase_edges_of_a_tabulated_vdw_fluid_follow_its_exact_binodal():
    from tests.vdw_fluid import VdW, vdw_grid, vdw_table

    fluid = VdW()
    rho, T = vdw_grid(fluid)
    table = vdw_table(fluid, rho, T)
    trust = classify(table.rho, table.T, table.P, table.u)
    edge = trust.mask(Kind.PHASE_EDGE)
    assert edge.any()
    cell = np.diff(np.log(rho)).max()
    for j in np.nonzero(edge.any(axis=0))[0]:
        if T[j] > 0.95 * fluid.T_c:  # few nodes near T_c: the edges of neighbouring isotherms meet
            continue
        _, rho_l, rho_v = fluid.binodal(T[j])
        at = rho[edge[:, j]]
        # every marked node of the isotherm is within two cells of one of the two exact edges
        near = np.minimum(np.abs(np.log(at / rho_l)), np.abs(np.log(at / rho_v)))
        assert (near < 2 * cell).all(), T[j]
    # no node above T_c borders a plateau
    assert not edge[:, T > 1.05 * fluid.T_c].any()


def _reference_by_rows(trust, P, nodes):
    """The reference pressure the slow way: each row's trusted nodes, the nearest each side of j."""
    logT = np.log(np.where(trust.T > 0, trust.T, np.nan))
    out = np.full(len(nodes), np.nan)
    for k, (i, j) in enumerate(nodes):
        trusted = [t for t in range(trust.T.size) if (int(trust.bits[i, t]) & ~Kind.PHASE_EDGE) == 0]
        good = [t for t in trusted if np.isfinite(P[i, t] + logT[t])]
        if not good:
            continue
        after = [t for t in good if t >= j]
        above = after[0] if after else good[-1]
        earlier = [t for t in good if t < above]
        below = earlier[-1] if earlier else above
        x0, x1 = logT[below], logT[above]
        w = float(np.clip((logT[j] - x0) / (x1 - x0), 0, 1)) if x1 != x0 else 0.0
        out[k] = P[i, below] + w * (P[i, above] - P[i, below])
    return out


def test_held_nodes_are_measured_against_the_trusted_nodes_beside_them_in_log_T():
    from eostool.eos.trust import NodeTrust
    from eostool.validate.trust import _reference_pressure

    rng = np.random.default_rng(7)
    rho, T = np.geomspace(1.0, 1e4, 30), np.concatenate(([0.0], np.geomspace(10.0, 1e5, 24)))
    bits = (rng.random((30, 25)) < 0.4).astype(np.uint8)
    bits[rng.random((30, 25)) < 0.2] |= np.uint8(Kind.PHASE_EDGE)  # an edge node is a trusted value
    bits[3] = 1  # a row with no trusted node: NaN
    bits[4, :] = 1
    bits[4, 0] = 0  # only T = 0 trusted in that row: log T undefined, so none
    bits[5, :-1] = 1  # only the last node trusted
    P = rng.random((30, 25)) * 1e9
    P[7, 10] = np.nan
    nodes = np.argwhere(np.ones((30, 25), bool))
    found = _reference_pressure(NodeTrust(rho, T, bits), P, nodes)
    np.testing.assert_allclose(found, _reference_by_rows(NodeTrust(rho, T, bits), P, nodes), rtol=1e-12)
    assert np.isnan(found[nodes[:, 0] == 3]).all()
    assert np.isnan(found[nodes[:, 0] == 4]).all()
    np.testing.assert_allclose(found[nodes[:, 0] == 5], P[5, -1])
