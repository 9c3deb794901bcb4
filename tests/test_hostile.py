"""The hostile corpus: files, options, outputs and servers meant to break eostool, run against the
real command line (``python -m eostool`` in subprocesses, several at a time).

Each case asserts the exit code, one error line that says what is wrong and names the file, no
traceback, no ``.part`` file left anywhere, and that the files it must not touch are unchanged (the
same bytes, still regular files; devices, FIFOs and symlinks are still what they were). The HTTP
cases run against :class:`hostile_helpers.HostileServer` on 127.0.0.1, one per module; every
subprocess has a timeout, so no case can hang the suite.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hostile_cases import SERVED, TIMEOUT, Case, _bad_utf8_name
from hostile_cases_in import IN_CASES
from hostile_cases_net import NET_CASES
from hostile_cases_out import OUT_CASES
from hostile_helpers import HostileServer

CASES = [*NET_CASES, *OUT_CASES, *IN_CASES]


# --------------------------------------------------------------------------------------------------
# Running


def _make(d: Path, name: str, spec: Any) -> None:
    path = d / name
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(spec, bytes):
        path.write_bytes(spec)
    elif isinstance(spec, str) and spec.startswith("hardlink:"):
        os.link(d / spec.removeprefix("hardlink:"), path)
    else:
        spec(path)


def _snapshot(path: Path) -> tuple:
    info = os.lstat(path)
    kind = stat.S_IFMT(info.st_mode)
    if stat.S_ISLNK(info.st_mode):
        return kind, os.readlink(path)
    if stat.S_ISREG(info.st_mode):
        return kind, path.read_bytes()
    return (kind,)


def _part_files(d: Path) -> list[str]:
    return sorted(str(p) for p in d.rglob("*.part"))


RUNNER = Path(__file__).with_name("hostile_runner.py")


def _prepare(case: Case, d: Path, servers: dict[str, str]) -> dict[str, Any]:
    """Make the case's files; the run (for hostile_runner.py) and what to compare afterwards."""
    d.mkdir(parents=True)
    for name, spec in case.files.items():
        _make(d, name, spec)
    values = {"d": str(d), "data": str(d / "data"), "bad": _bad_utf8_name(d), **servers}
    env = {
        **os.environ,
        "EOSTOOL_DATA_DIR": str(d / "data"),
        "NO_PROXY": "127.0.0.1",
        "no_proxy": "127.0.0.1",
    }
    for key in ("EOSTOOL_MIRROR", "EOSTOOL_DEBUG", "EOSTOOL_MAX_BYTES"):
        env.pop(key, None)
    env.update(case.env)
    return {
        "argv": [a.format(**values) for a in case.args],
        "cwd": str(d),
        "env": env,
        "fsize": case.fsize,
        "timeout": TIMEOUT,
        "stdout": str(d.parent / f"{d.name}.out"),
        "stderr": str(d.parent / f"{d.name}.err"),
        "before": {name: _snapshot(d / name) for name in case.unchanged},
    }


def _result(case: Case, d: Path, run: dict[str, Any], code: int) -> dict[str, Any]:
    after = {name: _snapshot(d / name) if os.path.lexists(d / name) else None for name in case.unchanged}
    return {
        "code": code,
        "stderr": Path(run["stderr"]).read_bytes().decode("utf-8", "backslashreplace"),
        "stdout": Path(run["stdout"]).read_bytes().decode("utf-8", "backslashreplace"),
        "parts": _part_files(d),
        "changed": [name for name in case.unchanged if run["before"][name] != after[name]],
    }


def _run_cases(cases: list[Case], root: Path, servers: dict[str, str], *, forked: bool) -> dict[str, Any]:
    """Run ``cases``: with ``forked``, as children of one warmed-up interpreter (hostile_runner.py,
    four at a time); else each as ``python -m eostool``, one after the other."""
    dirs = [root / f"case{i:03d}" for i in range(len(cases))]
    runs = [_prepare(case, d, servers) for case, d in zip(cases, dirs, strict=True)]
    if forked:
        payload = json.dumps([{k: v for k, v in r.items() if k != "before"} for r in runs])
        proc = subprocess.run(
            [sys.executable, str(RUNNER), "--jobs", "4"],
            input=payload.encode(),
            capture_output=True,
            timeout=TIMEOUT * 4,
            check=True,
        )
        codes = json.loads(proc.stdout)
    else:
        codes = []
        for run in runs:
            with open(run["stdout"], "wb") as out, open(run["stderr"], "wb") as err:
                codes.append(
                    subprocess.run(
                        [sys.executable, "-m", "eostool", *run["argv"]],
                        stdout=out,
                        stderr=err,
                        cwd=run["cwd"],
                        env=run["env"],
                        timeout=TIMEOUT,
                        check=False,
                    ).returncode
                )
    return {
        case.id: _result(case, d, run, code)
        for case, d, run, code in zip(cases, dirs, runs, codes, strict=True)
    }


@pytest.fixture(scope="module")
def servers():
    """The hostile server, and the other host its ``offhost/`` redirects point to."""
    with HostileServer(SERVED) as other, HostileServer(SERVED, redirect_to=other.url) as server:
        yield {"url": server.url, "userurl": server.url.replace("http://", "http://user:secret@")}, other


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory, servers):
    """Every case run once."""
    urls, other = servers
    results = _run_cases(CASES, tmp_path_factory.mktemp("hostile"), urls, forked=True)
    results["<off-host requests>"] = list(other.requests)
    return results


def test_the_corpus_has_at_least_100_cases():
    assert len(CASES) >= 100
    assert len({c.id for c in CASES}) == len(CASES)


def _param(case: Case) -> Any:
    marks = [pytest.mark.xfail(reason=case.xfail, strict=False)] if case.xfail else []
    return pytest.param(case, id=case.id, marks=marks)


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_case(case, outcomes):
    _check(case, outcomes[case.id])


def _check(case: Case, result: dict[str, Any]) -> None:
    stderr = result["stderr"]
    said = result["stdout"] if case.stdout else stderr
    assert "Traceback" not in stderr, stderr
    assert result["code"] == case.code, stderr
    assert case.message in said, said
    errors = [
        line
        for line in stderr.splitlines()
        if line.startswith(("eostool: error", "Error:", "eostool: failed"))
    ]
    assert len(errors) <= 1, stderr
    if case.names is not None:
        named = errors[0] if errors and not case.stdout else said
        assert case.names in named, said
    assert "secret" not in stderr + result["stdout"]
    assert not [text for text in case.absent if text in stderr], stderr
    assert result["parts"] == []
    assert result["changed"] == []


def test_no_redirect_reached_the_other_host(outcomes):
    assert outcomes["<off-host requests>"] == []


#: Cases also run as plain ``python -m eostool`` processes: the fork runner must change nothing.
PLAIN = ("fetch-gzip-bomb", "convert-to-fifo", "query-huge-counts", "csv-latin-1", "non-utf8-name-junit")


def test_plain_processes_behave_as_the_forked_ones(tmp_path, servers):
    urls, _ = servers
    cases = [c for c in CASES if c.id in PLAIN]
    plain = _run_cases(cases, tmp_path, urls, forked=False)
    for case in cases:
        _check(case, plain[case.id])
