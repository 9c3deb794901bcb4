"""A batch conversion stops on Ctrl-C or SIGTERM: nothing more is scheduled, its workers end, and no
temporary file is left (the run is a process of its own, its conversions slowed down to be caught)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from fetch_helpers import sesame_text

INPUTS = 12

SCRIPT = textwrap.dedent(
    """
    import sys, time
    import eostool.convert.batch as batch

    real = batch.convert_file

    def slow(source, output, options):  # each file takes a second: the batch is caught mid-way
        print("started", source, flush=True)
        time.sleep(1.0)
        return real(source, output, options)

    batch.convert_file = slow
    from eostool.cli.main import main

    sys.argv = ["eostool", *sys.argv[1:]]
    main()
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_a_stopped_batch_schedules_nothing_more_and_its_workers_end(tmp_path, how):
    source = tmp_path / "in"
    source.mkdir()
    for i in range(INPUTS):
        (source / f"t{i:02d}.txt").write_text(sesame_text("SESAME_iron"))
    out = tmp_path / "out"
    command = [sys.executable, "-c", SCRIPT, "convert", str(source), "--to", "hdf5", "--out-dir", str(out)]
    proc = subprocess.Popen(
        [*command, "-j", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    assert proc.stdout.readline().startswith("started")  # a worker is converting its first file
    workers = _worker_pids(proc.pid)
    if how == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)  # as the terminal does: the whole process group
    else:
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "Traceback" not in err
    written = sorted(p.name for p in out.iterdir()) if out.exists() else []
    assert len(written) <= 2  # at most the files being converted when it was stopped; never all 12
    assert not [name for name in written if name.endswith(".part")]
    deadline = time.monotonic() + 10
    while any(_alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not [pid for pid in workers if _alive(pid)]


def _worker_pids(parent: int) -> list[int]:
    """The child processes of ``parent`` (its pool's workers), from /proc."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == parent:
                found.append(int(entry.name))
    return found
