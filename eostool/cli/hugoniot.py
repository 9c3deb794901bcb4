"""``eostool hugoniot``: the principal Hugoniot of a material from a state at rest, in SI units."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import click

from eostool import files
from eostool.cli.options import (
    FINITE,
    FINITE_NON_NEGATIVE,
    FINITE_POSITIVE,
    complete_material_or_file,
    curve_format_option,
    cv_option,
    data_dir_option,
    force_option,
    gamma_option,
    output_option,
    points_option,
    table_option,
    text_format,
)
from eostool.files import atomic_path

if TYPE_CHECKING:
    from eostool.eos.base import EoS
    from eostool.shock.curve import ShockCurve

POSITIVE = FINITE_POSITIVE  # nan and inf are usage errors


def load(
    material: str, table: Path | None, data_dir: Path | None, gamma: float | None, c_v: float | None
) -> EoS:
    """The material's EoS in float64: shock curves are smooth curves, not SWIFT's float32 look-ups."""
    from eostool.api import material as load_material

    return load_material(material, table=table, data_dir=data_dir, gamma=gamma, c_v=c_v, precision="float64")


def check_output(output: Path | None, force: bool) -> None:
    """Refuse an output before any work is done, as writing it would (see files.check_output)."""
    if output is not None:
        files.check_output(output, force=force)


def emit(curve: ShockCurve, fmt: str | None, output: Path | None, force: bool) -> None:
    """Render a Hugoniot or isentrope to stdout or ``output`` (atomically), and say on stderr how many
    rows are flagged and why."""
    from eostool.shock.curve import render_curve

    text = render_curve(curve, text_format(fmt, output))
    if output is None:
        click.echo(text, nl=False)
    else:
        with atomic_path(output, force=force) as tmp:
            tmp.write_text(text, encoding="utf-8")
        click.echo(f"wrote {len(curve)} states to {output}", err=True)
    if curve.flagged.any():
        reasons = ", ".join(f"{name} {count}" for name, count in curve.flag_counts().items())
        logging.getLogger("eostool").warning(
            "%d of %d rows flagged (%s): see the flags column", int(curve.flagged.sum()), len(curve), reasons
        )


@click.command()
@click.argument("material", metavar="MATERIAL", shell_complete=complete_material_or_file)
@click.option("--rho0", type=POSITIVE, required=True, help="Initial density, kg/m^3.")
@click.option("--T0", "T0", type=FINITE_NON_NEGATIVE, default=None, help="Initial temperature, K.")
@click.option("--u0", type=FINITE, default=None, help="Initial specific internal energy, J/kg.")
@click.option("--rho-max", type=POSITIVE, default=None, help="Last density, kg/m^3 (default 2 rho0).")
@click.option(
    "--P-max", "P_max", type=POSITIVE, default=None, help="End where the pressure reaches P_max, Pa."
)
@points_option
@table_option
@data_dir_option
@gamma_option
@cv_option
@curve_format_option
@output_option
@force_option
def hugoniot(
    material: str,
    rho0: float,
    T0: float | None,
    u0: float | None,
    rho_max: float | None,
    P_max: float | None,
    num_points: int,
    table: Path | None,
    data_dir: Path | None,
    gamma: float | None,
    c_v: float | None,
    fmt: str | None,
    output: Path | None,
    force: bool,
) -> None:
    """The principal Hugoniot of MATERIAL from the state at rest (--rho0, --T0 or --u0).

    Each row is the state a single shock reaches at one density, from the Rankine-Hugoniot energy
    equation u - u0 = (P + P0)(1/rho0 - 1/rho)/2: rho (kg/m^3), T (K) or u (J/kg) as solved for, then
    P (Pa), s (J/K/kg, where the material has it), particle and shock velocities u_p and U_s (m/s), and
    flags (no_root: no state in the table; not_single_shock: U_s below the start's sound speed c0 or
    below an earlier row's U_s, so no single steady shock reaches the row: a precursor runs ahead or
    the wave splits at a phase transition; floor, lowest_t_fallback, *_above/_below: see
    `eostool query --flags`). Computed in float64. MATERIAL is a SWIFT material name or ID, or a table file.

    \b
    $ eostool hugoniot ANEOS_forsterite --rho0 3220 --T0 298 --P-max 5e11 -n 50
    $ eostool hugoniot Til_iron --rho0 7800 --u0 0 --rho-max 15000 --format csv -o iron.csv
    """
    from eostool.shock import hugoniot as solve_hugoniot

    if (T0 is None) == (u0 is None):
        raise click.UsageError("give exactly one of --T0 and --u0")
    if rho_max is not None and P_max is not None:
        raise click.UsageError("give --rho-max or --P-max, not both")
    check_output(output, force)
    eos = load(material, table, data_dir, gamma, c_v)
    curve = solve_hugoniot(eos, rho0=rho0, T0=T0, u0=u0, rho_max=rho_max, P_max=P_max, n=num_points)
    emit(curve, fmt, output, force)
