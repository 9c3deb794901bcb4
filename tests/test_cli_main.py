"""The eostool command group: one-line errors, exit codes, and clean-up when the process is killed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

from click.testing import CliRunner

from eostool.cli.main import cli


def test_library_errors_are_one_line_with_exit_1():
    result = CliRunner().invoke(cli, ["query", "unobtainium", "--rho", "1", "--u", "1"])
    assert result.exit_code == 1
    assert result.output.startswith("eostool: error: unknown material 'unobtainium'")
    assert len(result.output.strip().splitlines()) == 1


def test_tracebacks_only_with_vv():
    result = CliRunner().invoke(cli, ["-vv", "query", "unobtainium", "--rho", "1", "--u", "1"])
    assert result.exit_code == 1
    assert result.exception is not None
    assert type(result.exception).__name__ == "MaterialError"


def test_misuse_is_exit_2():
    result = CliRunner().invoke(cli, ["query", "Til_iron", "--rho", "1"])
    assert result.exit_code == 2


def test_sigterm_removes_the_temporary_output(tmp_path):
    script = textwrap.dedent(
        f"""
        import time
        from pathlib import Path
        from eostool.cli.main import _exit_on_sigterm
        from eostool.files import atomic_path

        _exit_on_sigterm()
        with atomic_path(Path({str(tmp_path / "out.txt")!r})) as tmp:
            tmp.write_text("half a table")
            print("writing", flush=True)
            time.sleep(30)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "writing"
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=20) == 128 + signal.SIGTERM
    assert os.listdir(tmp_path) == []


def test_broken_pipe_is_quiet():
    code = "from eostool.cli.main import main; main()"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "query", "idg_def", "--rho", ",".join(["1"] * 20000), "--u", "1"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.readline()
    proc.stdout.close()
    time.sleep(0.1)
    _, err = proc.communicate(timeout=30)
    assert b"Traceback" not in err
    assert b"Broken pipe" not in err


def _broken_material(*args, **kwargs):
    raise ZeroDivisionError("a bug")


def test_an_unexpected_exception_is_one_line_naming_the_file(monkeypatch, tmp_path):
    import eostool.cli.query_args

    table = tmp_path / "t.txt"
    table.write_text("anything")
    monkeypatch.setattr(eostool.cli.query_args, "material_set", _broken_material)
    monkeypatch.delenv("EOSTOOL_DEBUG", raising=False)
    result = CliRunner().invoke(cli, ["query", str(table), "--rho", "1", "--u", "1"])
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    assert line == (
        f"eostool: error: {table}: unexpected ZeroDivisionError: a bug "
        "(please report this; --debug shows the traceback)"
    )


def test_debug_and_eostool_debug_let_the_traceback_through(monkeypatch):
    import eostool.cli.query_args

    monkeypatch.setattr(eostool.cli.query_args, "material_set", _broken_material)
    result = CliRunner().invoke(cli, ["--debug", "query", "Til_iron", "--rho", "1", "--u", "1"])
    assert isinstance(result.exception, ZeroDivisionError)
    monkeypatch.setenv("EOSTOOL_DEBUG", "1")
    result = CliRunner().invoke(cli, ["query", "Til_iron", "--rho", "1", "--u", "1"])
    assert isinstance(result.exception, ZeroDivisionError)


def test_messages_never_show_temporary_names_or_passwords():
    from eostool.cli.main import error_line

    err = OSError(28, "No space left on device", "/data/.x.h5.ab12cd_9.part")
    assert error_line(err) == "/data/x.h5: No space left on device"
    assert error_line(ValueError("GET http://me:pw@host/x failed")).startswith(
        "unexpected ValueError: GET http://***@host/x failed"
    )


def test_python_warnings_become_one_eostool_line(monkeypatch):
    import warnings

    import eostool.cli.query_args

    def warn_then_fail(*args, **kwargs):
        warnings.warn("something odd\nover two lines", UserWarning, stacklevel=1)
        raise ZeroDivisionError("stop")

    monkeypatch.setattr(eostool.cli.query_args, "material_set", warn_then_fail)
    monkeypatch.delenv("EOSTOOL_DEBUG", raising=False)
    result = CliRunner().invoke(cli, ["query", "Til_iron", "--rho", "1", "--u", "1"])
    lines = result.stderr.splitlines()
    assert lines[0] == "eostool: warning: something odd over two lines"
    assert "UserWarning" not in result.stderr
