"""Builders of hostile inputs and a hostile HTTP server on 127.0.0.1, for tests/test_hostile.py.

The server chooses its misbehaviour from the first part of the path, so one server serves every
case at once: ``<url>forever/X`` streams without end, ``gzipbomb/X`` sends a small gzip body that
inflates far past X's size, ``emptygzip/X`` streams a gzip body that inflates to nothing, without
end, ``slow/X`` drips one byte every 0.25 s, ``offhost/X`` redirects to
another server, ``samehost/X`` redirects to ``ok/X``, ``loop/X`` redirects to itself, ``huge/X``
declares a Content-Length of 10 GB, ``auth/X`` wants HTTP basic credentials, ``ok/X`` serves X.
Nothing is sent beyond the loopback address; every handler ends by itself within a few seconds.
"""

from __future__ import annotations

import base64
import contextlib
import gzip
import http.server
import threading
import time
from pathlib import Path
from urllib.parse import unquote

from fetch_helpers import SESAME_HEADER, sesame_text

#: How long a never-ending response is kept up (s): longer than any bounded client waits.
ENDLESS_SECONDS = 8.0


class HostileServer:
    """A threaded HTTP server on 127.0.0.1 serving ``files`` with the misbehaviours named above."""

    def __init__(self, files: dict[str, bytes], redirect_to: str | None = None):
        self.files = dict(files)
        self.redirect_to = redirect_to
        self.requests: list[str] = []
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._bombs: dict[str, bytes] = {}
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), self._handler())
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/"
        self._thread = threading.Thread(target=self.httpd.serve_forever, args=(0.02,), daemon=True)

    def bomb(self, name: str, data: bytes) -> bytes:
        """``data`` and 16 MiB of blanks, gzipped (made once per name: about 16 kB)."""
        with self._lock:
            if name not in self._bombs:
                self._bombs[name] = gzip.compress(data + b" " * (16 << 20), compresslevel=6)
            return self._bombs[name]

    def _handler(self) -> type[http.server.BaseHTTPRequestHandler]:
        server = self

        class Handler(http.server.BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def do_GET(self) -> None:
                server.requests.append(self.path)
                mode, _, name = unquote(self.path.lstrip("/")).partition("/")
                data = server.files.get(name)
                if data is None and mode != "loop":
                    self.send_error(404, "Not Found")
                    return
                with contextlib.suppress(OSError):  # the client hung up, as a bounded client does
                    getattr(self, f"_{mode}", self._missing)(name, data)

            def _missing(self, name: str, data: bytes) -> None:
                self.send_error(404, "Not Found")

            def _head(self, length: int | None, **headers: str) -> None:
                self.send_response(200)
                self.send_header("Content-Type", "text/plain")
                if length is not None:
                    self.send_header("Content-Length", str(length))
                for key, value in headers.items():
                    self.send_header(key.replace("_", "-"), value)
                self.end_headers()

            def _ok(self, name: str, data: bytes) -> None:
                self._head(len(data))
                self.wfile.write(data)

            def _forever(self, name: str, data: bytes) -> None:
                self.close_connection = True
                self._head(None)
                line = b"1.0e+00 " * 8 + b"\n"
                end = time.monotonic() + ENDLESS_SECONDS
                while time.monotonic() < end and not server._stop.is_set():
                    self.wfile.write(line * 512)

            def _huge(self, name: str, data: bytes) -> None:
                self.close_connection = True
                self._head(10_000_000_000)
                self.wfile.write(data)

            def _gzipbomb(self, name: str, data: bytes) -> None:
                body = server.bomb(name, data)
                self._head(len(body), Content_Encoding="gzip")
                self.wfile.write(body)

            def _emptygzip(self, name: str, data: bytes) -> None:
                self.close_connection = True  # one gzip member of empty deflate blocks, without end
                self._head(None, Content_Encoding="gzip")
                self.wfile.write(b"\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff")
                empty_block = b"\x00\x00\x00\xff\xff"  # stored, not final, no bytes: inflates to nothing
                end = time.monotonic() + ENDLESS_SECONDS
                while time.monotonic() < end and not server._stop.is_set():
                    self.wfile.write(empty_block * 4096)

            def _slow(self, name: str, data: bytes) -> None:
                self.close_connection = True
                self._head(len(data))
                for i in range(len(data)):
                    if server._stop.wait(0.25):
                        return
                    self.wfile.write(data[i : i + 1])
                    self.wfile.flush()

            def _redirect(self, location: str) -> None:
                self.send_response(302)
                self.send_header("Location", location)
                self.send_header("Content-Length", "0")
                self.end_headers()

            def _offhost(self, name: str, data: bytes) -> None:
                self._redirect(f"{server.redirect_to}ok/{name}")

            def _samehost(self, name: str, data: bytes) -> None:
                self._redirect(f"/ok/{name}")

            def _loop(self, name: str, data: bytes) -> None:
                self._redirect(f"/loop/{name}")

            def _auth(self, name: str, data: bytes) -> None:
                wanted = "Basic " + base64.b64encode(b"user:secret").decode()
                if self.headers.get("Authorization") != wanted:
                    self.send_error(401, "Unauthorized")
                    return
                self._ok(name, data)

            def log_message(self, format: str, *args: object) -> None:
                pass

        return Handler

    def __enter__(self) -> HostileServer:
        for name, data in self.files.items():  # made before any client waits for them
            self.bomb(name, data)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self.httpd.shutdown()
        self.httpd.server_close()
        self._thread.join(timeout=5)


# --------------------------------------------------------------------------------------------------
# Hostile table files


def sesame_with_counts(num_rho: str, num_T: str) -> str:
    """A tiny SWIFT table whose count line claims ``num_rho num_T`` points."""
    lines = sesame_text("SESAME_iron").splitlines()
    lines[len(SESAME_HEADER) + 1] = f"{num_rho} {num_T} "
    return "\n".join(lines) + "\n"


def sesame_with_value(row: int, column: int, value: str) -> str:
    """A tiny SWIFT table with one ``u P c s`` value replaced by ``value`` (e.g. nan)."""
    lines = sesame_text("SESAME_iron").splitlines()
    index = len(SESAME_HEADER) + 4 + row
    words = lines[index].split()
    words[column] = value
    lines[index] = " ".join(words) + " "
    return "\n".join(lines) + "\n"


def gzip_bomb(inflated: int) -> bytes:
    """A valid SWIFT table gzipped with ``inflated`` bytes of blanks after it (tiny on disk)."""
    return gzip.compress(sesame_text("SESAME_iron").encode() + b" " * inflated, compresslevel=9)


def hostile_hdf5(path: Path, kind: str) -> Path:
    """An HDF5 file in eostool's sesame layout made hostile: ``huge`` (a 10^12-point chunked dataset,
    nothing stored), ``string`` or ``compound`` data, a ``string-attr`` version_date, a soft-link
    ``loop``, or an array-valued ``layout`` attribute."""
    import h5py
    import numpy as np

    with h5py.File(path, "w") as f:
        f.attrs["eostool_layout"] = "sesame" if kind != "layout" else np.array([1, 2])
        f.attrs["eostool_layout_version"] = 1
        f.attrs["material"] = "SESAME_iron"
        f.attrs["version_date"] = 20220714 if kind != "string-attr" else "yesterday"
        good = {"rho": np.array([1e3, 2e3]), "T": np.array([1e2, 1e3])}
        for name in ("u", "P", "c", "s"):
            good[name] = np.ones((2, 2))
        if kind == "huge":
            for name in ("rho", "T"):
                f.create_dataset(name, shape=(10**6,), dtype="f8", chunks=(1000,))
            for name in ("u", "P", "c", "s"):
                f.create_dataset(name, shape=(10**6, 10**6), dtype="f8", chunks=(100, 100))
            return path
        if kind == "string":
            good["rho"] = np.array([b"a", b"b"])
        if kind == "compound":
            good["P"] = np.zeros((2, 2), dtype=[("a", "f8"), ("b", "i4")])
        if kind == "loop":
            del good["rho"], good["T"]
            f["rho"] = h5py.SoftLink("/T")
            f["T"] = h5py.SoftLink("/rho")
        for name, values in good.items():
            f.create_dataset(name, data=values)
    return path
