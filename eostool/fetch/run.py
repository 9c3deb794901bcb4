"""One call per ``eostool fetch`` run: fetch, list, verify or print SWIFT parameter lines.

:func:`run` does what a :class:`FetchRequest` asks and returns a :class:`FetchOutcome` that the
command line only renders: statuses, results, parameter lines, and ``error`` (the one-line reason
the run failed, or None). Nothing here prints.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from eostool.errors import FetchError
from eostool.fetch import download as fetching
from eostool.fetch.datadir import data_dir

#: The modes of a run.
FETCH, LIST, VERIFY, PARAMS = "fetch", "list", "verify", "swift-params"


@dataclass(frozen=True)
class FetchRequest:
    """What to do (``mode``), for which tables (``names``; all when empty and ``all_tables``), and how."""

    mode: str = FETCH
    names: tuple[str, ...] = ()
    all_tables: bool = False
    directory: Path | None = None
    manifest: Path | None = None
    mirror: str | None = None
    from_path: Path | None = None
    force: bool = False
    progress: bool = False
    retries: int = 3
    backoff: float = 1.0
    timeout: float = 30.0
    deadline: float | None = None


@dataclass
class FetchOutcome:
    """What a run found or did; ``error`` is the reason it failed (exit 1), None when it did not."""

    mode: str
    data_dir: Path
    statuses: list[fetching.TableStatus] = field(default_factory=list)
    results: list[fetching.FetchResult] = field(default_factory=list)
    params_lines: list[str] = field(default_factory=list)
    error: str | None = None


def run(
    request: FetchRequest, on_result: Callable[[fetching.FetchResult], None] | None = None
) -> FetchOutcome:
    """Carry out ``request``; ``on_result`` sees each fetched table's result as it is done."""
    selected = list(request.names) or None
    outcome = FetchOutcome(request.mode, data_dir(request.directory))
    if request.mode in (LIST, VERIFY):
        statuses = fetching.list_tables(selected, directory=request.directory, manifest=request.manifest)
        if request.mode == VERIFY and selected is None:
            statuses = [s for s in statuses if s.state != fetching.MISSING]
            if not statuses:
                msg = "no tables in the data directory to verify; run `eostool fetch --all`"
                raise FetchError(msg)
        outcome.statuses = statuses
        outcome.error = _verify_error(statuses) if request.mode == VERIFY else None
        return outcome
    if request.mode == PARAMS:
        if selected is None:
            selected = [e.name for e in fetching.load_manifest(request.manifest).entries]
        outcome.params_lines = fetching.swift_params_lines(selected, request.directory)
        return outcome
    for result in fetching.fetch_iter(
        selected,
        directory=request.directory,
        manifest=request.manifest,
        mirror=request.mirror,
        from_path=request.from_path,
        force=request.force,
        progress=request.progress,
        retries=request.retries,
        backoff=request.backoff,
        timeout=request.timeout,
        deadline=request.deadline,
    ):
        outcome.results.append(result)
        if on_result is not None:
            on_result(result)
    failed = [r for r in outcome.results if not r.ok]
    if failed:
        names = ", ".join(r.entry.file for r in failed)
        outcome.error = f"{len(failed)} of {len(outcome.results)} tables failed: {names}"
    return outcome


def _verify_error(statuses: list[fetching.TableStatus]) -> str | None:
    bad = [s for s in statuses if s.state == fetching.MODIFIED]
    unreadable = [s for s in statuses if s.state == fetching.UNREADABLE]
    missing = [s for s in statuses if s.state == fetching.MISSING]
    parts = []
    if bad:
        names = ", ".join(s.entry.file for s in bad)
        parts.append(f"modified (not the published file): {names}; fetch them anew with --force")
    if unreadable:
        names = ", ".join(s.entry.file for s in unreadable)
        parts.append(f"unreadable (truncated or corrupt): {names}; fetch them anew with --force")
    if missing:
        names = ", ".join(s.entry.file for s in missing)
        parts.append(f"missing: {names}; run `eostool fetch` for them")
    return "; ".join(parts) or None
