"""Bytes in and files out: reading (gzip by content, not name) and atomic outputs.

Every output eostool writes goes through :func:`atomic_path`: a temporary name beside the target,
renamed into place on success and removed on failure, so that no partial file is ever left.
"""

from __future__ import annotations

import contextlib
import gzip
import os
import tempfile
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from eostool.errors import FormatError, OutputExistsError

HEAD_BYTES = 4096
GZIP_MAGIC = b"\x1f\x8b"


def _read_umask() -> int:
    umask = os.umask(0)  # the only way to read it; done once, at import
    os.umask(umask)
    return umask


_UMASK = _read_umask()


def read_head(path: str | Path, size: int = HEAD_BYTES) -> bytes:
    """The first ``size`` bytes of a file's content, decompressed when the file is gzip."""
    path = Path(path)
    try:
        with path.open("rb") as raw:
            head = raw.read(size)
            if head[:2] != GZIP_MAGIC:
                return head
        with gzip.open(path, "rb") as unzipped:
            return unzipped.read(size)
    except OSError as err:
        msg = f"cannot read the file: {err.strerror or err}"
        raise FormatError(msg, path) from err
    except (EOFError, zlib.error) as err:
        msg = f"not a valid gzip file ({err or 'truncated'})"
        raise FormatError(msg, path) from err


@contextlib.contextmanager
def atomic_path(path: str | Path, *, force: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it into place, on failure delete it.

    Raises :class:`OutputExistsError` up front when ``path`` exists and ``force`` is false.
    """
    path = Path(path)
    if path.exists() and not force:
        msg = f"{path} exists; use --force to overwrite it"
        raise OutputExistsError(msg)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    tmp = Path(tmp_name)
    try:
        try:  # mkstemp makes the file owner-only; outputs get the ordinary mode the umask allows
            os.fchmod(fd, 0o666 & ~_UMASK)
        finally:
            os.close(fd)
        yield tmp
        if path.exists() and not force:
            msg = f"{path} appeared while writing; use --force to overwrite it"
            raise OutputExistsError(msg)
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def read_bytes(path: str | Path) -> bytes:
    """The whole content of a file, gunzipped when it is gzip; errors name the file."""
    buf, size, _ = read_buffer(path)
    return bytes(buf) if len(buf) == size else bytes(buf[:size])


def read_buffer(path: str | Path, pad: int = 0) -> tuple[bytearray, int, bool]:
    """A file's content (gunzipped when it is gzip, by content) in a buffer with ``pad`` spare bytes
    (spaces) after it, its size in bytes, and whether the file was gzip.

    An unreadable file or a corrupt gzip stream is a :class:`FormatError` naming the file (its
    ``__cause__`` is the OSError, or the gzip error).
    """
    path = Path(path)
    try:
        with path.open("rb") as handle:
            size = os.fstat(handle.fileno()).st_size
            buf = bytearray(size + pad)
            size = handle.readinto(memoryview(buf)[:size])
    except OSError as err:
        msg = f"cannot read the file: {err.strerror or err}"
        raise FormatError(msg, path) from err
    gzipped = buf[:2] == GZIP_MAGIC
    if gzipped:
        try:
            buf = gunzip(memoryview(buf)[:size])
        except (OSError, EOFError, zlib.error) as err:  # BadGzipFile is an OSError
            msg = (
                f"not a valid gzip file: it starts like gzip but does not decompress ({err}); "
                "is it truncated?"
            )
            raise FormatError(msg, path) from err
        size = len(buf)
        buf += b" " * pad
    buf[size:] = b" " * (len(buf) - size)
    return buf, size, gzipped


def _inflater() -> Any:
    """The zlib-compatible module to inflate with: ``isal.isal_zlib`` (Intel's ISA-L, about twice as
    fast; the optional extra ``eostool[bulk]``) when installed, else Python's ``zlib``."""
    try:
        from isal import isal_zlib
    except ImportError:
        return zlib
    return isal_zlib


def gunzip(data: memoryview | bytes, block: int = 1 << 20) -> bytearray:
    """The content of gzip ``data`` (every member, each checked against its CRC-32 and size), built
    in one growing buffer a block at a time rather than as a whole copy of the decompressed bytes.

    Raises ``zlib.error`` for a corrupt stream and EOFError for a truncated one, as gzip does.
    """
    inflate = _inflater()
    view = memoryview(data)
    # the last member's size, mod 2**32, ends the file: for one member, the buffer's exact size
    size = int.from_bytes(view[-4:], "little") if view.nbytes >= 18 else 0
    out = bytearray(min(size, 1032 * view.nbytes))  # deflate expands at most 1032-fold
    filled = 0
    while view.nbytes:
        member = inflate.decompressobj(31)  # wbits 16 + 15: a gzip header and trailer
        try:
            for start in range(0, view.nbytes, block):
                piece = member.decompress(view[start : start + block])
                out[filled : filled + len(piece)] = piece  # grows the buffer past its end
                filled += len(piece)
                if member.eof:
                    break
        except inflate.error as err:  # ISA-L's own error type, as zlib's
            raise zlib.error(str(err)) from None
        if not member.eof:
            raise EOFError("Compressed file ended before the end-of-stream marker was reached")
        view = memoryview(member.unused_data)
        if view.nbytes and bytes(view).strip(b"\0") == b"":  # gzip's trailing zero padding
            break
    del out[filled:]
    return out


def is_unreadable(err: FormatError) -> bool:
    """Whether ``err``, raised by :func:`read_buffer` or :func:`read_bytes`, means that the file could
    not be opened or read at all (rather than that its gzip stream is corrupt)."""
    cause = err.__cause__
    return isinstance(cause, OSError) and not isinstance(cause, gzip.BadGzipFile)
