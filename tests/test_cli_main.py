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
