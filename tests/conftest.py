"""Shared test fixtures: where the real tables are, and a skip when they are absent."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
#: A whole-suite run (at least this many tests) compiles the numba kernels beside it.
WARMUP_MIN_TESTS = 500
_warmup: list[subprocess.Popen] = []
#: Test modules that call the compiled kernels: on a whole-suite run they go last and wait for the
#: warm-up, so that they find the kernels compiled instead of compiling them a second time on the
#: first core (the inverse solves take about two minutes per precision to compile).
KERNEL_MODULES = ("test_kernels_", "test_out_arrays")
#: Seconds a kernel test waits for the warm-up at most (then it compiles what it needs itself).
WARMUP_WAIT = 600


def _uses_kernels(item: pytest.Item) -> bool:
    return item.path.name.startswith(KERNEL_MODULES)


def pytest_collection_modifyitems(session, config, items):
    if len(items) >= WARMUP_MIN_TESTS:
        items.sort(key=_uses_kernels)  # stable: the order within each group is kept


def pytest_collection_finish(session):
    """On a run of the whole suite, compile the numba kernels into their cache beside it
    (tests/kernel_warmup.py, one process per precision: the tests before the kernel tests take less
    time than one process compiling both), so that the kernel tests find them compiled."""
    if len(session.items) < WARMUP_MIN_TESTS or importlib.util.find_spec("numba") is None:
        return
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return
    paths = os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env = {**os.environ, "PYTHONPATH": paths}
    script = str(Path(__file__).with_name("kernel_warmup.py"))
    for precision in ("float64", "float32"):
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        _warmup.append(subprocess.Popen([sys.executable, script, precision], env=env, **quiet))


def pytest_runtest_setup(item):
    if not _uses_kernels(item):
        return
    for process in _warmup:
        if process.poll() is None:
            try:
                process.wait(timeout=WARMUP_WAIT)
            except subprocess.TimeoutExpired:
                process.terminate()


@pytest.fixture(autouse=True)
def _auto_kernels_count_each_test_afresh(monkeypatch):
    """In auto mode the kernels load once a process has asked a family for enough points, over any
    number of calls: across a whole suite that made whichever test came next compile them, mid-run and
    beside the warm-up. Each test starts the count afresh (its own calls still add up)."""
    from eostool.eos import compiled

    monkeypatch.setattr(compiled, "_ASKED", {})


def pytest_sessionfinish(session, exitstatus):
    for process in _warmup:
        if process.poll() is None:
            process.terminate()
        process.wait(timeout=30)


def real_tables_dir() -> Path | None:
    """``$EOSTOOL_REAL_TABLES`` or ``../shared/tables`` beside the repo, when it exists."""
    env = os.environ.get("EOSTOOL_REAL_TABLES")
    candidates = [Path(env)] if env else []
    candidates.append(REPO.parent / "shared" / "tables")
    for candidate in candidates:
        if candidate.is_dir():
            return candidate
    return None


def real_table_path(relative: str) -> Path:
    """The path of a real table (e.g. ``swift/SESAME_iron_2140.txt``), or skip the test."""
    base = real_tables_dir()
    if base is None:
        pytest.skip("real tables not found: set EOSTOOL_REAL_TABLES or provide ../shared/tables")
    path = base / relative
    if not path.exists():
        pytest.skip(f"real table {relative} not found under {base}")
    return path


@pytest.fixture
def real_table():
    """A function: ``real_table("swift/HM80_ice.txt")`` gives the path or skips the test."""
    return real_table_path


def load_repo_script(relative: str):
    """Import one of the repository's scripts (``tables/make_tables.py``, ...) as a module."""
    import importlib.util

    path = REPO / relative
    name = f"eostool_repo_{path.stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the file runs
    spec.loader.exec_module(module)
    return module


@pytest.fixture(autouse=True, scope="session")
def _table_cache_in_a_temporary_directory(tmp_path_factory):
    """Tests never write to the user's cache directory: the HDF5 copies of tables go to a temporary
    one shared by the session (subprocesses inherit it)."""
    saved = os.environ.get("EOSTOOL_CACHE_DIR")
    os.environ["EOSTOOL_CACHE_DIR"] = str(tmp_path_factory.mktemp("eostool-cache"))
    yield
    if saved is None:
        os.environ.pop("EOSTOOL_CACHE_DIR", None)
    else:
        os.environ["EOSTOOL_CACHE_DIR"] = saved
