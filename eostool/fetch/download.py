"""Get the tables SWIFT uses: a manifest of the published files, verified download, local import.

The manifest (:mod:`eostool.fetch.manifest`) lists every table SWIFT's download script knows, with its
published size and SHA-256 hash and any known variants (real tables distributed under the same name,
e.g. by WoMa).

Every file is written to a temporary name in the data directory (``.<file>.<random>.part``, made by
:func:`eostool.files.atomic_path`, which deletes it in a ``finally``), checked for size
and hash, read by eostool's reader (structure and ``version_date``), and only then renamed into
place: a failed, interrupted (Ctrl-C, or SIGTERM with the command line's handler) or corrupt transfer
leaves nothing behind and never touches a good file already there. A run killed outright (SIGKILL)
can leave its temporary file; the next fetch of that table into the directory removes it.

Downloads use pooch's ``HTTPDownloader`` (requests streaming and a tqdm progress bar). Pooch's own
``retrieve`` is not used: it retries permanent failures (404) and hash mismatches alike with fixed
waits of 1 s, 2 s, ..., renames a file once its hash matches (before eostool has parsed it) and
knows no ``file://`` URLs; retries, temporary names and validation are therefore done here.
"""

from __future__ import annotations

import contextlib
import gzip
import hashlib
import logging
import os
import re
import sys
import time
import zipfile
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Protocol
from urllib.parse import quote, urlsplit
from urllib.request import url2pathname

from eostool import materials
from eostool.errors import EosToolError, FetchError, MaterialError
from eostool.fetch.datadir import data_dir, find_file
from eostool.fetch.manifest import (
    MISSING,
    MODIFIED,
    VARIANT,
    VERIFIED,
    Manifest,
    ManifestEntry,
    default_manifest_path,
    load_manifest,
)
from eostool.files import GZIP_MAGIC

__all__ = [
    "FAILED",
    "FETCHED",
    "IMPORTED",
    "MISSING",
    "MODIFIED",
    "PRESENT",
    "VARIANT",
    "VERIFIED",
    "FetchResult",
    "Manifest",
    "ManifestEntry",
    "TableStatus",
    "default_manifest_path",
    "fetch",
    "fetch_iter",
    "file_digest",
    "list_tables",
    "load_manifest",
    "remove_stale_parts",
    "stale_parts",
    "swift_params_lines",
    "table_status",
]

logger = logging.getLogger("eostool")

ENV_MIRROR = "EOSTOOL_MIRROR"

#: What fetching did with a table.
FETCHED = "fetched"
IMPORTED = "imported"
PRESENT = "present"
FAILED = "failed"

_NETWORK_HINT = "try another server with --mirror URL, or a local copy with --from PATH"
_CHUNK = 1 << 16


# --------------------------------------------------------------------------------------------------
# States of the tables in the data directory


@dataclass(frozen=True)
class TableStatus:
    """A manifest table in a data directory: where it is (or would be), its state, its size."""

    entry: ManifestEntry
    path: Path
    state: str
    size: int | None = None


def file_digest(path: str | Path, *, gunzip: bool = True) -> tuple[int, str]:
    """(size in bytes, SHA-256 hex) of a file's content, decompressed when the file is gzip
    (unless ``gunzip`` is false: then of its bytes as they are)."""
    path = Path(path)
    digest = hashlib.sha256()
    size = 0
    with path.open("rb") as raw:
        gzipped = gunzip and raw.read(2) == GZIP_MAGIC
        raw.seek(0)
        stream: IO[bytes] = gzip.GzipFile(fileobj=raw) if gzipped else raw
        try:
            while chunk := stream.read(1 << 20):
                digest.update(chunk)
                size += len(chunk)
        except (OSError, EOFError, zlib.error) as err:
            msg = f"{path}: cannot read ({err})"
            raise FetchError(msg) from err
    return size, digest.hexdigest()


def locate(entry: ManifestEntry, directory: str | Path | None = None) -> Path | None:
    """The entry's file in the data directory, plain or ``.gz`` (as eostool looks it up), or None."""
    return find_file(entry.file, directory)


def table_status(entry: ManifestEntry, directory: str | Path | None = None) -> TableStatus:
    """Hash the entry's file in the data directory and say whether it is the published one."""
    path = locate(entry, directory)
    if path is None:
        return TableStatus(entry, data_dir(directory) / entry.file, MISSING)
    size, sha256 = file_digest(path)
    return TableStatus(entry, path, entry.state_of(size, sha256), size)


def list_tables(
    names: Iterable[str | int] | None = None,
    *,
    directory: str | Path | None = None,
    manifest: Manifest | str | Path | None = None,
) -> list[TableStatus]:
    """The state of each named table (all of the manifest's when ``names`` is None), by hashing."""
    found = load_manifest(manifest)
    entries = found.entries if names is None else tuple(found.select(names))
    return [table_status(entry, directory) for entry in entries]


# --------------------------------------------------------------------------------------------------
# Sources: the network, a file:// mirror, a local directory or archive


class _TransferError(Exception):
    """A failed transfer; ``transient`` ones are worth retrying."""

    def __init__(self, message: str, transient: bool):
        super().__init__(message)
        self.transient = transient


class _Source(Protocol):
    action: str

    def describe(self, entry: ManifestEntry) -> str: ...

    def retrieve(self, entry: ManifestEntry, out: Path, progress: bool) -> None: ...


class _HttpSource:
    """A base URL served over http(s), downloaded with pooch's HTTPDownloader."""

    action = FETCHED

    def __init__(self, base_url: str, timeout: float):
        self.base_url = base_url if base_url.endswith("/") else base_url + "/"
        self.timeout = timeout

    def describe(self, entry: ManifestEntry) -> str:
        return self.base_url + quote(entry.file)

    def retrieve(self, entry: ManifestEntry, out: Path, progress: bool) -> None:
        import pooch
        import requests

        url = self.describe(entry)
        bar = _progress_bar(entry) if progress else False
        downloader = pooch.HTTPDownloader(progressbar=bar, chunk_size=_CHUNK, timeout=self.timeout)
        try:
            downloader(url, str(out), None)
        except requests.RequestException as err:
            raise _classify(err, url) from err
        finally:
            if bar:
                bar.close()


def _classify(err: Exception, url: str) -> _TransferError:
    """Tell transient network failures (timeouts, 5xx, dropped connections) from permanent ones."""
    import requests
    import urllib3.exceptions

    host = urlsplit(url).netloc
    if isinstance(err, requests.HTTPError) and err.response is not None:
        status = err.response.status_code
        transient = status >= 500 or status in (408, 425, 429)
        return _TransferError(f"HTTP {status} {err.response.reason} from {url}", transient)
    if isinstance(err, requests.Timeout):
        return _TransferError(f"timed out talking to {host}", True)
    causes = list(_causes(err))
    if any(isinstance(c, urllib3.exceptions.NameResolutionError) for c in causes):
        return _TransferError(f"cannot resolve the host name {host}", False)
    if any(isinstance(c, urllib3.exceptions.NewConnectionError) for c in causes):
        return _TransferError(f"cannot connect to {host} (refused or no route)", False)
    if isinstance(err, requests.ConnectionError | requests.exceptions.ChunkedEncodingError):
        return _TransferError(f"connection to {host} dropped ({_innermost(causes)})", True)
    return _TransferError(f"{type(err).__name__} for {url}: {err}", False)


def _causes(err: BaseException) -> Iterator[BaseException]:
    seen: set[int] = set()
    todo: list[BaseException] = [err]
    while todo:
        current = todo.pop()
        if id(current) in seen:
            continue
        seen.add(id(current))
        yield current
        linked = [current.__cause__, current.__context__, getattr(current, "reason", None)]
        linked += list(current.args)
        todo += [x for x in linked if isinstance(x, BaseException)]


def _innermost(causes: list[BaseException]) -> str:
    last = causes[-1] if causes else None
    return type(last).__name__ if last is not None else "unknown reason"


def _progress_bar(entry: ManifestEntry) -> Any:
    from tqdm import tqdm

    return tqdm(
        total=entry.size,
        desc=entry.file,
        unit="B",
        unit_scale=True,
        leave=False,
        file=sys.stderr,
        dynamic_ncols=True,
    )


class _LocalSource:
    """Files found by name in a directory tree, a zip archive (a wheel too), or one given table file."""

    def __init__(self, root: Path, *, recursive: bool, action: str):
        self.root = root
        self.action = action
        self.is_zip = root.is_file() and zipfile.is_zipfile(root)
        self._index: dict[str, list[str]] = {}
        if self.is_zip:
            try:
                with zipfile.ZipFile(root) as archive:
                    names = [i.filename for i in archive.infolist() if not i.is_dir()]
            except (OSError, zipfile.BadZipFile) as err:
                msg = f"{root} is not a readable zip archive ({err})"
                raise FetchError(msg) from err
        elif root.is_file():
            names = [root.name]
        elif recursive:
            names = [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()]
        else:
            names = [p.name for p in root.iterdir() if p.is_file()]
        for name in names:
            self._index.setdefault(Path(name).name.lower(), []).append(name)

    def _candidate(self, entry: ManifestEntry) -> str | None:
        key = entry.file.lower()
        found = self._index.get(key, []) + self._index.get(key + ".gz", [])
        # The shallowest copy wins, plain before gzip (a wheel's woma/data/ before any test copy).
        found.sort(key=lambda n: (len(Path(n).parts), n.lower().endswith(".gz"), n))
        return found[0] if found else None

    def describe(self, entry: ManifestEntry) -> str:
        member = self._candidate(entry)
        return str(self.root) if member is None else self._where(member)

    def _where(self, member: str) -> str:
        if self.is_zip:
            return f"{self.root}:{member}"
        return str(self.root if self.root.is_file() else self.root / member)

    def retrieve(self, entry: ManifestEntry, out: Path, progress: bool) -> None:
        """Copy the entry's file (gunzipped) to ``out``. Errors reading the source are
        _TransferErrors naming it; errors writing ``out`` are left as OSErrors for the caller."""
        member = self._candidate(entry)
        if member is None:
            msg = f"no {entry.file} (or {entry.file}.gz) in {self.root}"
            raise _TransferError(msg, False)
        with contextlib.ExitStack() as stack:
            try:
                if self.is_zip:
                    archive = stack.enter_context(zipfile.ZipFile(self.root))
                    src: IO[bytes] = stack.enter_context(archive.open(member))
                else:
                    path = self.root if self.root.is_file() else self.root / member
                    src = stack.enter_context(path.open("rb"))
                if member.lower().endswith(".gz"):
                    src = stack.enter_context(gzip.GzipFile(fileobj=src))
            except _READ_ERRORS as err:
                raise self._read_error(member, err) from err
            dst = stack.enter_context(out.open("wb"))
            while True:
                try:
                    chunk = src.read(1 << 20)
                except _READ_ERRORS as err:
                    raise self._read_error(member, err) from err
                if not chunk:
                    break
                dst.write(chunk)

    def _read_error(self, member: str, err: BaseException) -> _TransferError:
        reason = getattr(err, "strerror", None) or str(err) or type(err).__name__
        return _TransferError(f"cannot read {self._where(member)}: {reason}", False)


#: What reading a local source can raise: a truncated gzip file raises EOFError or zlib.error, a zip
#: member zipfile.BadZipFile, an encrypted one RuntimeError, an unknown compression NotImplementedError.
_READ_ERRORS = (OSError, EOFError, zlib.error, zipfile.BadZipFile, RuntimeError, NotImplementedError)


def _make_source(
    mirror: str | None, from_path: str | Path | None, manifest: Manifest, timeout: float
) -> _Source:
    if mirror is not None and from_path is not None:
        raise FetchError("give either a mirror or --from PATH, not both")
    if from_path is not None:
        root = Path(from_path).expanduser()
        if not root.exists():
            msg = f"--from {root}: no such file or directory"
            raise FetchError(msg)
        if root.is_file() and not zipfile.is_zipfile(root) and manifest.entry(root.name) is None:
            # a single table file is fine (its name says which); anything else would fail every table
            msg = f"{root} is not a zip archive (or wheel), nor a directory"
            raise FetchError(msg)
        return _LocalSource(root, recursive=True, action=IMPORTED)
    base = mirror or os.environ.get(ENV_MIRROR) or manifest.url_base
    scheme = urlsplit(base).scheme.lower()
    if scheme in ("http", "https"):
        return _HttpSource(base, timeout)
    if scheme == "file":
        root = Path(url2pathname(urlsplit(base).path))
        if not root.is_dir():
            msg = f"mirror {base}: {root} is not a directory"
            raise FetchError(msg)
        return _LocalSource(root, recursive=False, action=FETCHED)
    msg = f"mirror {base!r}: expected an http://, https:// or file:// URL"
    raise FetchError(msg)


# --------------------------------------------------------------------------------------------------
# Fetching


@dataclass(frozen=True)
class FetchResult:
    """What happened to one table: ``action`` is fetched, imported, present or failed."""

    entry: ManifestEntry
    path: Path
    action: str
    state: str
    source: str = ""
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.action != FAILED


def fetch(names: Iterable[str | int] | None = None, **options: Any) -> list[FetchResult]:
    """Fetch tables and return what happened to each; see :func:`fetch_iter` for the options."""
    return list(fetch_iter(names, **options))


def fetch_iter(
    names: Iterable[str | int] | None = None,
    *,
    directory: str | Path | None = None,
    manifest: Manifest | str | Path | None = None,
    mirror: str | None = None,
    from_path: str | Path | None = None,
    force: bool = False,
    progress: bool = False,
    retries: int = 3,
    backoff: float = 1.0,
    timeout: float = 30.0,
) -> Iterator[FetchResult]:
    """Fetch the named tables (material names, IDs or file names; all when None) into the data dir.

    ``directory`` is the data directory (default :func:`eostool.fetch.datadir.data_dir`). The source is
    ``from_path`` (a directory, zip or wheel searched for the file names), else ``mirror`` (an
    http(s) or file:// base URL), else ``$EOSTOOL_MIRROR``, else the manifest's URL. A table already
    there and verified (or a known variant) is kept unless ``force``; one that differs is replaced
    only with ``force``. Transient network failures are retried ``retries`` times, waiting
    ``backoff`` s, then twice that, and so on; ``timeout`` (s) bounds each network wait. A failure
    is reported in its result and the other tables go on. Yields one result per table.

    Temporary files that a killed run left in the directory for these tables are removed first.
    """
    found = load_manifest(manifest)
    entries = list(found.entries) if names is None else found.select(names)
    source = _make_source(mirror, from_path, found, timeout)
    target_dir = data_dir(directory)
    remove_stale_parts(entries, target_dir)
    for entry in entries:
        yield _fetch_one(
            entry, target_dir, source, force=force, progress=progress, retries=retries, backoff=backoff
        )


def stale_parts(entry: ManifestEntry, directory: str | Path | None = None) -> list[Path]:
    """The temporary files (``.<file>.<random>.part``) of ``entry``'s table in the data directory.

    Fetching makes them through :func:`eostool.files.atomic_path` and deletes them
    when it ends, even on an error or interruption, so any found before a fetch starts were left by
    a run that was killed outright (SIGKILL, a crash, a power cut).
    """
    base = data_dir(directory)
    pattern = re.compile(rf"\.{re.escape(entry.file)}\.[^.]+\.part")
    try:
        return sorted(p for p in base.iterdir() if pattern.fullmatch(p.name) and p.is_file())
    except OSError:  # no directory yet (or an unreadable one, which the fetch itself reports)
        return []


def remove_stale_parts(entries: Iterable[ManifestEntry], directory: str | Path | None = None) -> list[Path]:
    """Delete the leftover temporary files of these tables (see :func:`stale_parts`); return them."""
    removed = []
    for entry in entries:
        for path in stale_parts(entry, directory):
            try:
                path.unlink()
            except OSError as err:  # gone already (FileNotFoundError), or not ours to remove
                if not isinstance(err, FileNotFoundError):
                    logger.warning("cannot remove %s, left by an interrupted fetch: %s", path, err.strerror)
                continue
            logger.info("removed %s, a partial %s left by an interrupted fetch", path, entry.file)
            removed.append(path)
    return removed


def _fetch_one(
    entry: ManifestEntry,
    target_dir: Path,
    source: _Source,
    *,
    force: bool,
    progress: bool,
    retries: int,
    backoff: float,
) -> FetchResult:
    target = target_dir / entry.file
    where = source.describe(entry)
    if target.is_file() and not force:
        try:
            state = table_status(entry, target_dir).state
        except EosToolError as err:
            return FetchResult(entry, target, FAILED, MODIFIED, where, str(err))
        except OSError as err:
            msg = f"{entry.file}: cannot read {target}: {err.strerror or err}"
            return FetchResult(entry, target, FAILED, MODIFIED, where, msg)
        if state in (VERIFIED, VARIANT):
            return FetchResult(entry, target, PRESENT, state, str(target))
        msg = (
            f"{target} exists but is not the published file (nor a known variant); use --force to replace it"
        )
        return FetchResult(entry, target, FAILED, state, where, msg)
    from eostool.files import atomic_path

    # The temporary file is made and deleted by atomic_path, whose ``finally`` also runs on
    # KeyboardInterrupt and SystemExit (the command line turns SIGTERM into one).
    tmp: Path | None = None
    try:
        with atomic_path(target, force=force) as tmp:
            _transfer(source, entry, tmp, progress, retries, backoff)
            state = _check_content(entry, tmp, where)
            _check_structure(entry, tmp, where)
            tmp.chmod(0o644)  # mkstemp made it private; tables are meant to be shared and read
    except _TransferError as err:
        hint = _NETWORK_HINT if source.action == FETCHED else "check the --from source"
        msg = f"{entry.file}: {err}; {hint}"
    except EosToolError as err:
        msg = str(err)
    except OSError as err:
        msg = f"{entry.file}: cannot write {target}: {err.strerror or err}"
    else:
        return FetchResult(entry, target, source.action, state, where)
    # Messages name the table, never the temporary file it was being written to.
    if tmp is not None:
        msg = msg.replace(str(tmp), str(target)).replace(tmp.name, entry.file)
    return FetchResult(entry, target, FAILED, _state_after(entry, target_dir), where, msg)


def _state_after(entry: ManifestEntry, target_dir: Path) -> str:
    try:
        return table_status(entry, target_dir).state
    except (EosToolError, OSError):
        return MODIFIED


def _transfer(
    source: _Source, entry: ManifestEntry, tmp: Path, progress: bool, retries: int, backoff: float
) -> None:
    for attempt in range(retries + 1):
        try:
            source.retrieve(entry, tmp, progress)
            return
        except _TransferError as err:
            if not err.transient:
                raise
            if attempt == retries:
                msg = f"{err} (gave up after {attempt + 1} attempts)"
                raise _TransferError(msg, True) from err
            wait = backoff * 2**attempt
            logger.warning(
                "%s: %s; retrying in %.3g s (attempt %d of %d)",
                entry.file,
                err,
                wait,
                attempt + 2,
                retries + 1,
            )
            time.sleep(wait)


def _check_content(entry: ManifestEntry, tmp: Path, where: str) -> str:
    """The state (VERIFIED or VARIANT) of the transferred bytes, which must be the published ones
    exactly: sources are gunzipped while copied, so ``tmp`` is hashed as it is, never unzipped."""
    size = tmp.stat().st_size
    if not entry.accepts_size(size):
        msg = f"{entry.file} from {where} has {size} bytes, the published file {entry.size}; rejected"
        raise FetchError(msg)
    size, sha256 = file_digest(tmp, gunzip=False)
    state = entry.state_of(size, sha256)
    if state == MODIFIED:
        msg = f"{entry.file} from {where} has SHA-256 {sha256}, the published file {entry.sha256}; rejected"
        raise FetchError(msg)
    return state


def _check_structure(entry: ManifestEntry, tmp: Path, where: str) -> None:
    """Read the file as SWIFT would, so that a table that verifies also loads."""
    from eostool.formats.registry import read_table

    try:
        table = read_table(tmp, format=entry.format)
    except EosToolError as err:
        # a FormatError's reason leaves out the (temporary) file name; _fetch_one scrubs the rest
        reason = getattr(err, "reason", str(err))
        line = getattr(err, "line", None)
        at = f" (line {line})" if line else ""
        msg = f"{entry.file} from {where} is not a valid {entry.format} table{at}: {reason}"
        raise FetchError(msg) from err
    wanted = {m.version_date for m in entry.materials if m.version_date is not None}
    got = getattr(table, "version_date", None)
    if wanted and got not in wanted:
        msg = (
            f"{entry.file} from {where} has version_date {got}; SWIFT requires "
            f"{' or '.join(str(w) for w in sorted(wanted))}"
        )
        raise FetchError(msg)


# --------------------------------------------------------------------------------------------------
# SWIFT parameter-file lines


def _params_item(item: str | int) -> tuple[materials.MaterialInfo, Path | None]:
    """(material, file) for one ``--swift-params`` item: NAME, ID, NAME=FILE or a table file name."""
    text = str(item).strip()
    if "=" in text:
        name, file = (part.strip() for part in text.split("=", 1))
        info = materials.lookup(name)
        if not info.needs_file or not file:
            what = "reads no file" if not info.needs_file else "needs a file after '='"
            msg = f"{text!r}: {info.name} {what}; NAME=FILE names the file of a tabulated or custom material"
            raise MaterialError(msg)
        return info, Path(file)
    published = materials.by_table_file(text)
    if published is not None:
        return published, Path(text) if Path(text).is_file() else None
    return materials.lookup(text), None


def swift_params_lines(names: Iterable[str | int], directory: str | Path | None = None) -> list[str]:
    """The ``EoS:`` parameter lines SWIFT needs to use these materials (names or IDs).

    Table files are given by absolute path in the data directory; a table that is not there yet
    is still named, with a warning. ``NAME=FILE`` (``Til_custom_0=my_til.txt``, ``custom_3=t.txt``,
    ``ANEOS_iron=mine.txt``) names the file for a material, and a published table's file name
    (``SESAME_iron_2140.txt``) stands for its material, with that file when it exists here.
    Parameter names follow SWIFT's ``src/equation_of_state/planetary/equation_of_state.h``
    (``eos_init``: ``planetary_use_<name>``, ``planetary_<name>_table_file``,
    ``planetary_Til_custom_<i>_param_file``). Every name is looked up before anything is said, so
    an unknown one raises :class:`MaterialError` alone.
    """
    base = data_dir(directory)
    chosen: dict[int, tuple[materials.MaterialInfo, Path | None]] = {}
    for item in names:
        info, given = _params_item(item)
        chosen[info.id] = (info, given)
    lines: list[str] = []
    for info, given in chosen.values():
        lines.append(f"planetary_use_{info.name}: 1")
        key = "param_file" if info.kind == materials.TILLOTSON else "table_file"
        if given is not None:
            path = Path(os.path.abspath(given))
            if not path.is_file():
                logger.warning("%s does not exist (yet); SWIFT will look for it there", path)
            lines.append(f"planetary_{info.name}_{key}: {path}")
        elif info.user_file:
            lines.append(f"planetary_{info.name}_{key}: FILE  # the file you provide")
        elif info.table_file is not None:
            path = Path(os.path.abspath(base / info.table_file))
            if not path.is_file():
                logger.warning(
                    "%s is not in %s yet; run `eostool fetch %s`", info.table_file, base, info.name
                )
            lines.append(f"planetary_{info.name}_table_file: {path}")
    return lines
