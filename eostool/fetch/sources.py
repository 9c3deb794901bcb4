"""Where fetched tables come from: an http(s) server, a ``file://`` mirror, a local directory or archive.

Every source writes at most the manifest size of a table (its largest accepted variant): an HTTP
body is counted as it arrives, on the wire and after ``Content-Encoding`` is decoded, and the
transfer stops at one byte past the size; a zip or gzip member is refused when its declared size
is too large and cut off when its real size is. A whole download has a deadline (not only each
read), redirects are followed only within the mirror's own host, and a password in a URL is never
shown (:func:`redact`).
"""

from __future__ import annotations

import contextlib
import gzip
import sys
import time
import zipfile
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any, Protocol
from urllib.parse import quote, urljoin, urlsplit, urlunsplit
from urllib.request import url2pathname

from eostool.errors import FetchError
from eostool.fetch.manifest import Manifest, ManifestEntry

#: What a source did with a table.
FETCHED = "fetched"
IMPORTED = "imported"

#: The slowest transfer rate (bytes/s) a download may average before its deadline: the deadline of
#: a table of ``size`` bytes is ``timeout + size / MIN_RATE`` seconds unless one is given.
MIN_RATE = 20_000
MAX_REDIRECTS = 5
_CHUNK = 1 << 16


class TransferError(Exception):
    """A failed transfer; ``transient`` ones are worth retrying."""

    def __init__(self, message: str, transient: bool):
        super().__init__(message)
        self.transient = transient


class Source(Protocol):
    action: str

    def describe(self, entry: ManifestEntry) -> str: ...

    def retrieve(self, entry: ManifestEntry, out: Path, progress: bool) -> None: ...


def redact(url: str) -> str:
    """``url`` with any ``user:password@`` replaced by ``***@``, as every message shows it."""
    try:
        parts = urlsplit(url)
    except ValueError:
        return url.split("@", 1)[-1] if "@" in url else url
    if "@" not in parts.netloc:
        return url
    return urlunsplit(parts._replace(netloc="***@" + parts.netloc.rsplit("@", 1)[1]))


def size_limit(entry: ManifestEntry) -> int:
    """The most bytes a source may write for ``entry``: its published size or its largest variant's."""
    return max([entry.size, *(v.size for v in entry.variants)])


def _too_large(entry: ManifestEntry, where: str) -> TransferError:
    return TransferError(
        f"{where} sends more than {size_limit(entry)} bytes for {entry.file} "
        f"(the published file {entry.size} bytes); stopped there",
        False,
    )


# --------------------------------------------------------------------------------------------------
# HTTP


def _origin(url: str) -> tuple[str, str | None, int | None]:
    parts = urlsplit(url)
    port = parts.port or {"http": 80, "https": 443}.get(parts.scheme.lower())
    return parts.scheme.lower(), parts.hostname, port


class HttpSource:
    """A base URL served over http(s), streamed with requests, bounded in size and time."""

    action = FETCHED

    def __init__(self, base_url: str, timeout: float, deadline: float | None = None):
        self.base_url = base_url if base_url.endswith("/") else base_url + "/"
        parts = urlsplit(self.base_url)
        self.auth = (parts.username or "", parts.password or "") if parts.username else None
        netloc = parts.netloc.rsplit("@", 1)[-1]
        self.plain_base = urlunsplit(parts._replace(netloc=netloc))
        self.timeout = timeout
        self.deadline = deadline

    def describe(self, entry: ManifestEntry) -> str:
        return self.plain_base + quote(entry.file)

    def retrieve(self, entry: ManifestEntry, out: Path, progress: bool) -> None:
        import requests
        import urllib3.exceptions

        url = self.describe(entry)
        allowed = self.deadline if self.deadline is not None else self.timeout + entry.size / MIN_RATE
        deadline = time.monotonic() + allowed
        bar = _progress_bar(entry) if progress else None
        try:
            with requests.Session() as session, out.open("wb") as sink:
                response = self._open(session, url, deadline)
                with contextlib.closing(response):
                    self._stream(response, entry, sink, deadline, allowed, bar)
        except (requests.RequestException, urllib3.exceptions.HTTPError) as err:
            raise classify(err, url) from err
        finally:
            if bar is not None:
                bar.close()

    def _open(self, session: Any, url: str, deadline: float) -> Any:
        """GET ``url``, following at most MAX_REDIRECTS redirects, each within the mirror's host."""
        origin = _origin(self.base_url)
        for _ in range(MAX_REDIRECTS + 1):
            remaining = max(deadline - time.monotonic(), 0.001)
            wait = min(self.timeout, remaining)
            response = session.get(
                url,
                stream=True,
                timeout=(wait, wait),
                allow_redirects=False,
                auth=self.auth,
                headers={"Accept-Encoding": "gzip, deflate"},  # what _BodyDecoder decodes
            )
            if not response.is_redirect:
                response.raise_for_status()
                return response
            target = urljoin(url, response.headers.get("Location", ""))
            response.close()
            try:
                same = _origin(target) == origin
            except ValueError:
                same = False
            if not same:
                msg = f"{url} redirects to another host ({redact(target)}); not followed"
                raise TransferError(msg, False)
            url = target
        msg = f"{url}: more than {MAX_REDIRECTS} redirects"
        raise TransferError(msg, False)

    def _stream(
        self, response: Any, entry: ManifestEntry, sink: IO[bytes], deadline: float, allowed: float, bar: Any
    ) -> None:
        """Copy the body to ``sink``, decoding its Content-Encoding here, so that every read of the
        wire is counted and timed (a body that inflates to nothing cannot keep a read going)."""
        limit = size_limit(entry)
        where = urlsplit(response.url).netloc.rsplit("@", 1)[-1]
        declared = response.headers.get("Content-Length", "")
        if declared.isdigit() and int(declared) > limit and "Content-Encoding" not in response.headers:
            raise _too_large(entry, where)
        decode = _BodyDecoder(response.headers.get("Content-Encoding", ""), where)
        wire_limit = limit + limit // 8 + 4096  # gzip of incompressible bytes is a little larger
        wire = written = 0
        while True:
            if time.monotonic() > deadline:
                msg = f"{where} did not send {entry.file} within {allowed:.3g} s (too slow); gave up"
                raise TransferError(msg, True)
            data = response.raw.read1(_CHUNK, decode_content=False)
            if not data:
                break
            wire += len(data)
            chunk = decode(data, limit + 1 - written)
            written += len(chunk)
            if written > limit or wire > wire_limit:
                raise _too_large(entry, where)
            sink.write(chunk)
            if bar is not None:
                bar.update(len(chunk))
        decode.finish(entry.file)


class _BodyDecoder:
    """Inflates an HTTP body (``gzip``, several members allowed, or ``deflate``) chunk by chunk,
    never producing more than asked for; ``identity`` (or none) passes it through."""

    def __init__(self, encoding: str, where: str):
        self.encoding = encoding.strip().lower()
        if self.encoding not in ("", "identity", "gzip", "x-gzip", "deflate"):
            msg = f"{where} sent the table with Content-Encoding {encoding!r}, which eostool does not decode"
            raise TransferError(msg, False)
        self.where = where
        self._raw_tried = self._decoded = False
        self._start = b""
        self._inflater = self._new() if self.encoding not in ("", "identity") else None

    def _new(self, raw_deflate: bool = False) -> Any:
        if self.encoding == "deflate":
            return zlib.decompressobj(-zlib.MAX_WBITS if raw_deflate else zlib.MAX_WBITS)
        return zlib.decompressobj(16 + zlib.MAX_WBITS)

    def __call__(self, data: bytes, room: int) -> bytes:
        """The decoded bytes of ``data``, at most ``room`` of them (more would be too large anyway)."""
        if self._inflater is None:
            return data[:room]
        out = b""
        if not self._decoded and not self._raw_tried and self.encoding == "deflate":
            self._start += data  # kept until the stream proves its kind (zlib-wrapped or raw deflate)
        while data and len(out) < room:
            try:
                out += self._inflater.decompress(data, room - len(out))
            except zlib.error as err:
                if self.encoding == "deflate" and not self._raw_tried and not self._decoded:
                    self._raw_tried = True  # some servers send raw deflate, without the zlib wrapper
                    self._inflater, data = self._new(raw_deflate=True), self._start
                    continue
                msg = f"{self.where} sent a corrupt {self.encoding} body ({err})"
                raise TransferError(msg, True) from err
            if out:
                self._decoded, self._start = True, b""
            data = self._inflater.unconsumed_tail
            if self._inflater.eof:  # the next gzip member, if any, starts in unused_data
                data = self._inflater.unused_data + data
                self._inflater = self._new() if data else self._inflater
        return out

    def finish(self, file: str) -> None:
        """A compressed body must end with its stream (else it was cut off)."""
        if self._inflater is not None and not self._inflater.eof:
            msg = f"{self.where} sent {file} cut off inside its {self.encoding} stream"
            raise TransferError(msg, True)


def classify(err: Exception, url: str) -> TransferError:
    """Tell transient network failures (timeouts, 5xx, dropped connections) from permanent ones."""
    import requests
    import urllib3.exceptions

    url = redact(url)
    host = urlsplit(url).netloc.rsplit("@", 1)[-1]
    if isinstance(err, requests.HTTPError) and err.response is not None:
        status = err.response.status_code
        transient = status >= 500 or status in (408, 425, 429)
        return TransferError(f"HTTP {status} {err.response.reason} from {url}", transient)
    if isinstance(err, requests.Timeout | urllib3.exceptions.TimeoutError):
        return TransferError(f"timed out talking to {host}", True)
    if isinstance(err, urllib3.exceptions.DecodeError):
        return TransferError(f"{host} sent a body that does not decode ({err})", False)
    causes = list(_causes(err))
    if any(isinstance(c, urllib3.exceptions.NameResolutionError) for c in causes):
        return TransferError(f"cannot resolve the host name {host}", False)
    if any(isinstance(c, urllib3.exceptions.NewConnectionError) for c in causes):
        return TransferError(f"cannot connect to {host} (refused or no route)", False)
    dropped = (
        requests.ConnectionError,
        requests.exceptions.ChunkedEncodingError,
        urllib3.exceptions.ProtocolError,
    )
    if isinstance(err, dropped):
        return TransferError(f"connection to {host} dropped ({_innermost(causes)})", True)
    if isinstance(err, requests.exceptions.ContentDecodingError):
        return TransferError(f"{host} sent a body that does not decode ({_innermost(causes)})", False)
    return TransferError(f"{type(err).__name__} for {url}", False)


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


# --------------------------------------------------------------------------------------------------
# Local files and archives


#: What reading a local source can raise: a truncated gzip file raises EOFError or zlib.error, a zip
#: member zipfile.BadZipFile, an encrypted one RuntimeError, an unknown compression NotImplementedError.
_READ_ERRORS = (OSError, EOFError, zlib.error, zipfile.BadZipFile, RuntimeError, NotImplementedError)


class LocalSource:
    """Files found by name in a directory tree, a zip archive (a wheel too), or one given table file."""

    def __init__(self, root: Path, *, recursive: bool, action: str):
        self.root = root
        self.action = action
        self.is_zip = root.is_file() and zipfile.is_zipfile(root)
        self._index: dict[str, list[str]] = {}
        self._sizes: dict[str, int] = {}
        if self.is_zip:
            try:
                with zipfile.ZipFile(root) as archive:
                    infos = [i for i in archive.infolist() if not i.is_dir()]
            except (OSError, zipfile.BadZipFile) as err:
                msg = f"{root} is not a readable zip archive ({err})"
                raise FetchError(msg) from err
            names = [i.filename for i in infos]
            self._sizes = {i.filename: i.file_size for i in infos}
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
        """Copy the entry's file (gunzipped) to ``out``, at most its manifest size plus one byte.
        Errors reading the source are TransferErrors naming it; errors writing ``out`` are OSErrors."""
        member = self._candidate(entry)
        if member is None:
            msg = f"no {entry.file} (or {entry.file}.gz) in {self.root}"
            raise TransferError(msg, False)
        limit = size_limit(entry)
        gzipped = member.lower().endswith(".gz")
        declared = self._sizes.get(member)
        if declared is not None and not gzipped and declared > limit:
            msg = f"{self._where(member)} declares {declared} bytes (the published file {entry.size} bytes)"
            raise TransferError(msg, False)
        with contextlib.ExitStack() as stack:
            try:
                if self.is_zip:
                    archive = stack.enter_context(zipfile.ZipFile(self.root))
                    src: IO[bytes] = stack.enter_context(archive.open(member))
                else:
                    path = self.root if self.root.is_file() else self.root / member
                    src = stack.enter_context(path.open("rb"))
                if gzipped:
                    src = stack.enter_context(gzip.GzipFile(fileobj=src))
            except _READ_ERRORS as err:
                raise self._read_error(member, err) from err
            dst = stack.enter_context(out.open("wb"))
            self._copy(src, dst, member, entry, limit)

    def _copy(self, src: IO[bytes], dst: IO[bytes], member: str, entry: ManifestEntry, limit: int) -> None:
        written = 0
        while True:
            try:
                chunk = src.read(min(1 << 20, limit + 1 - written))
            except _READ_ERRORS as err:
                raise self._read_error(member, err) from err
            if not chunk:
                return
            written += len(chunk)
            if written > limit:
                msg = (
                    f"{self._where(member)} holds more than {limit} bytes "
                    f"(the published file {entry.size} bytes); stopped there"
                )
                raise TransferError(msg, False)
            dst.write(chunk)

    def _read_error(self, member: str, err: BaseException) -> TransferError:
        reason = getattr(err, "strerror", None) or str(err) or type(err).__name__
        return TransferError(f"cannot read {self._where(member)}: {reason}", False)


def make_source(
    mirror: str | None,
    from_path: str | Path | None,
    manifest: Manifest,
    timeout: float,
    deadline: float | None = None,
) -> Source:
    """The source of a fetch: ``from_path`` (directory, zip, wheel or one table file), else the
    ``mirror`` URL (http, https or file), else the manifest's URL."""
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
        return LocalSource(root, recursive=True, action=IMPORTED)
    base = mirror or manifest.url_base
    check_url(base)
    scheme = urlsplit(base).scheme.lower()
    if scheme in ("http", "https"):
        return HttpSource(base, timeout, deadline)
    root = Path(url2pathname(urlsplit(base).path))
    if not root.is_dir():
        msg = f"mirror {redact(base)}: {root} is not a directory"
        raise FetchError(msg)
    return LocalSource(root, recursive=False, action=FETCHED)


def check_url(url: str) -> str:
    """``url`` if it is a well-formed http://, https:// or file:// URL, else a FetchError (redacted)."""
    try:
        parts = urlsplit(url)
        _ = parts.port  # raises on a port that is not a number
    except ValueError as err:
        msg = f"mirror {redact(url)!r} is not a valid URL ({err})"
        raise FetchError(msg) from None
    if parts.scheme.lower() not in ("http", "https", "file"):
        msg = f"mirror {redact(url)!r}: expected an http://, https:// or file:// URL"
        raise FetchError(msg)
    if parts.scheme.lower() != "file" and not parts.hostname:
        msg = f"mirror {redact(url)!r} names no host"
        raise FetchError(msg)
    return url
