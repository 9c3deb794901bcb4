"""What ``validate`` says SWIFT would load, eostool reads (query, convert, plot), and the other way
round: over the real tables, the bundled ones and a custom Tillotson parameter file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import REPO, real_tables_dir

import eostool
from eostool.cli.main import cli
from eostool.validate import validate_file

#: The formats SWIFT itself reads: for these, "SWIFT would load it" and "eostool reads it" must agree.
SWIFT_FORMATS = ("swift", "hm80", "tillotson_params")


def bundled() -> list[Path]:
    return sorted(
        p for p in (REPO / "tables").iterdir() if p.suffix in (".txt", ".h5") and p.name != "README.md"
    )


def real() -> list[Path]:
    base = real_tables_dir()
    return sorted(p for p in base.rglob("*") if p.is_file() and p.name != "README.md") if base else []


def evaluates(path: Path) -> bool:
    """Whether eostool reads the file as a material and evaluates it at one state."""
    try:
        eos = eostool.material(path)
        rho = 1000.0
        values = eos.evaluate(rho, 1e6) if eos.quantities_rho_u else eos.evaluate(rho, T=1000.0)
    except eostool.errors.EosToolError:
        return False
    return all(np.isfinite(v) or np.isnan(v) for v in values.values())


def agree(path: Path) -> None:
    report = validate_file(path)
    readable = evaluates(path)
    if report.swift_loads:
        assert readable, f"validate says SWIFT loads {path.name}, but eostool cannot read it"
    if report.format in SWIFT_FORMATS and readable:
        assert report.swift_loads, (
            f"eostool reads {path.name}, but validate says SWIFT would not: {report.summary()}"
        )


@pytest.mark.parametrize("path", bundled(), ids=lambda p: p.name)
def test_bundled_tables_validate_read_and_convert_alike(path, tmp_path):
    agree(path)
    out = tmp_path / (path.stem + (".txt" if path.suffix == ".h5" else ".h5"))
    result = CliRunner().invoke(cli, ["convert", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert validate_file(out).swift_loads is (out.suffix == ".txt")
    assert evaluates(out)
    figure = tmp_path / "map.png"
    result = CliRunner().invoke(cli, ["plot", "map", str(path), "-o", str(figure)])
    assert result.exit_code == 0, result.output
    assert figure.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("path", real(), ids=lambda p: p.name)
def test_real_tables_validate_and_read_alike(path):
    agree(path)


def test_a_parameter_file_validates_and_reads_alike(tmp_path):
    path = tmp_path / "granite.txt"
    assert (
        CliRunner()
        .invoke(cli, ["convert", "Til_granite", "--to", "tillotson-params", "-o", str(path)])
        .exit_code
        == 0
    )
    agree(path)
    figure = tmp_path / "map.png"
    assert CliRunner().invoke(cli, ["plot", "map", str(path), "-o", str(figure)]).exit_code == 0
    path.write_text(path.read_text().replace("3500000", "3;5e6"))  # fscanf stops there
    agree(path)
    assert not validate_file(path).swift_loads


def test_an_hm80_hdf5_file_records_its_material_and_query_uses_it(tmp_path):
    source = REPO / "tables" / "Til_water_hm80.txt"
    out = tmp_path / "hm.h5"
    assert CliRunner().invoke(cli, ["convert", str(source), "-o", str(out)]).exit_code == 0
    result = CliRunner().invoke(cli, ["query", str(out), "--rho", "1000", "--u", "1e6", "--format", "csv"])
    assert result.exit_code == 0, result.output
    assert eostool.material(out).info.name == "HM80_ice"
    c = float(result.output.splitlines()[1].split(",")[3])
    assert c == pytest.approx(np.sqrt(2.0e9 / 1000.0), rel=1e-6)  # hm80.h: HM80_ice's bulk modulus
