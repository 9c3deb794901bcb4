"""Small tables built for the validation tests, and tests that the builders make what they claim.

The clean SESAME-style table is an ideal gas on log-spaced (rho, T) grids with SWIFT's zero
placeholders first: P = (gamma - 1) rho u, u = c_v T, s = c_v ln T - R ln rho with R = (gamma - 1) c_v,
c = sqrt(gamma (gamma - 1) u). It satisfies every thermodynamic identity the physics checks test. The
clean HM80 table is the same gas on a uniform (ln rho, ln u) grid, T = u / c_v. Other test modules
import these builders (``from test_validate_tables import ...``) and break one thing at a time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from eostool.formats import hm80 as hm80_format
from eostool.formats import swift as swift_format
from eostool.model import HM80Table, SesameTable

GAMMA = 5.0 / 3.0
C_V = 1.0e4  # J/K/kg
R_GAS = (GAMMA - 1.0) * C_V  # J/K/kg

SESAME_HEADER = (
    "# Material custom ideal gas",
    "# version_date                                                (YYYYMMDD)",
    "# num_rho  num_T",
    "# rho[0]   rho[1]  ...  rho[num_rho-1]                        (kg/m^3)",
    "# T[0]     T[1]    ...  T[num_T-1]                            (K)",
    "# u[0, 0]                 P[0, 0]     c[0, 0]     s[0, 0]     (J/kg, Pa, m/s, J/K/kg)",
    "# u[1, 0]                 ...         ...         ...",
    "# ...                     ...         ...         ...",
    "# u[num_rho-1, 0]         ...         ...         ...",
    "# u[0, 1]                 ...         ...         ...",
    "# ...                     ...         ...         ...",
    "# u[num_rho-1, num_T-1]   ...         ...         s[num_rho-1, num_T-1]",
)


def ideal_gas(num_rho: int = 48, num_T: int = 40) -> SesameTable:
    """The clean table: rho = 0 then 0.1..10 kg/m^3, T = 0 then 100..1e4 K, log-spaced."""
    rho = np.concatenate([[0.0], np.geomspace(0.1, 10.0, num_rho - 1)])
    T = np.concatenate([[0.0], np.geomspace(100.0, 1.0e4, num_T - 1)])
    rr, TT = np.meshgrid(rho, T, indexing="ij")
    u = C_V * TT
    P = R_GAS * rr * TT
    c = np.sqrt(GAMMA * (GAMMA - 1.0) * u)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where((rr > 0) & (TT > 0), C_V * np.log(TT) - R_GAS * np.log(rr), 0.0)
    return SesameTable(rho=rho, T=T, u=u, P=P, c=c, s=s, version_date=20220714, header=SESAME_HEADER)


def copy_table(table: SesameTable, **changes: np.ndarray) -> SesameTable:
    """A copy of ``table`` with some arrays replaced."""
    arrays = {q: np.array(getattr(table, q), dtype=float) for q in ("rho", "T", "u", "P", "c", "s")}
    arrays.update({k: np.asarray(v, dtype=float) for k, v in changes.items()})
    return SesameTable(
        version_date=table.version_date, header=tuple(table.header), material=table.material, **arrays
    )


def sesame_text(
    table: SesameTable, version_date: int | None = None, header: tuple[str, ...] | None = None
) -> str:
    """SWIFT's SESAME-style text: 12 header lines, version_date, sizes, grids, then u P c s rows with rho
    varying fastest, numbers as ``%.8e`` followed by a space (as SWIFT's files)."""
    lines = list(SESAME_HEADER if header is None else header)
    lines.append(f"{table.version_date if version_date is None else version_date} ")
    lines.append(f"{table.num_rho} {table.num_T} ")
    lines.append("".join(f"{x:.8e} " for x in table.rho))
    lines.append("".join(f"{x:.8e} " for x in table.T))
    for i_T in range(table.num_T):
        for i_rho in range(table.num_rho):
            values = (table.u[i_rho, i_T], table.P[i_rho, i_T], table.c[i_rho, i_T], table.s[i_rho, i_T])
            lines.append("".join(f"{x:.8e} " for x in values))
    return "\n".join(lines) + "\n"


def write_sesame(path: Path, table: SesameTable | None = None, **options) -> Path:
    """Write ``table`` (default: the clean ideal gas) as SESAME-style text; returns ``path``."""
    path.write_text(sesame_text(ideal_gas() if table is None else table, **options), encoding="latin-1")
    return path


def row_line(table: SesameTable, i_rho: int, i_T: int) -> int:
    """The 1-based line of point (i_rho, i_T) in :func:`sesame_text` output."""
    return 17 + i_T * table.num_rho + i_rho


def ideal_gas_hm80(num_rho: int = 40, num_u: int = 50) -> HM80Table:
    """The clean HM80 table: the same gas on ln rho in [ln 0.1, ln 10], ln u in [ln 1e6, ln 1e8]."""
    log_rho = np.linspace(np.log(0.1), np.log(10.0), num_rho)
    log_u = np.linspace(np.log(1e6), np.log(1e8), num_u)
    rr, uu = np.meshgrid(np.exp(log_rho), np.exp(log_u), indexing="ij")
    return HM80Table(
        log_rho_min=float(log_rho[0]),
        log_rho_max=float(log_rho[-1]),
        log_u_min=float(log_u[0]),
        log_u_max=float(log_u[-1]),
        P=(GAMMA - 1.0) * rr * uu,
        T=uu / C_V,
        version_date=20230710,
        header=hm80_format.default_header("HM80_ice"),
    )


def hm80_text(table: HM80Table, header: tuple[str, ...] | None = None) -> str:
    """SWIFT's HM80 text: 11 header lines, version_date, the grid line, the P block, the T block."""
    lines = list(table.header if header is None else header)
    lines.append(f"{table.version_date} ")
    lines.append(
        f"{table.log_rho_min:.6e} {table.log_rho_max:.6e} {table.num_rho} "
        f"{table.log_u_min:.6e} {table.log_u_max:.6e} {table.num_u} "
    )
    for block in (table.P, table.T):
        lines.extend("".join(f"{x:.6e} " for x in row) for row in block)
    return "\n".join(lines) + "\n"


def write_hm80(path: Path, table: HM80Table | None = None, **options) -> Path:
    path.write_text(hm80_text(ideal_gas_hm80() if table is None else table, **options), encoding="latin-1")
    return path


# --- the builders make what they claim ---------------------------------------------------------------


def test_ideal_gas_table_obeys_its_equations():
    table = ideal_gas()
    assert table.rho[0] == 0
    assert table.T[0] == 0
    np.testing.assert_allclose(table.P, (GAMMA - 1) * table.rho[:, None] * table.u, rtol=1e-14)
    np.testing.assert_allclose(table.c**2, GAMMA * (GAMMA - 1) * table.u, rtol=1e-14)
    # Entropy differences by hand: ds = c_v dT/T at fixed rho, ds = -R drho/rho at fixed T.
    assert np.isclose(table.s[10, 9] - table.s[10, 5], C_V * np.log(table.T[9] / table.T[5]))
    assert np.isclose(table.s[20, 5] - table.s[10, 5], -R_GAS * np.log(table.rho[20] / table.rho[10]))


def test_sesame_text_reads_back_through_the_swift_reader(tmp_path):
    table = ideal_gas()
    read = swift_format.read(write_sesame(tmp_path / "gas.txt", table))
    assert (read.num_rho, read.num_T, read.version_date) == (table.num_rho, table.num_T, 20220714)
    for q in ("rho", "T", "u", "P", "c", "s"):
        np.testing.assert_allclose(getattr(read, q), getattr(table, q), rtol=1e-8)
    lines = (tmp_path / "gas.txt").read_text().split("\n")
    u, P, _, _ = (float(x) for x in lines[row_line(table, 7, 3) - 1].split())
    assert (u, P) == (float(f"{table.u[7, 3]:.8e}"), float(f"{table.P[7, 3]:.8e}"))


def test_hm80_text_reads_back_through_the_hm80_reader(tmp_path):
    table = ideal_gas_hm80()
    read = hm80_format.read(write_hm80(tmp_path / "gas_hm80.txt", table))
    assert read.P.shape == (40, 50)
    np.testing.assert_allclose(read.P, table.P, rtol=1e-6)
    np.testing.assert_allclose(read.T, table.T, rtol=1e-6)
