"""eostool.files.gunzip: gzip content built a block at a time, checked as gzip checks it."""

from __future__ import annotations

import gzip
import zlib

import numpy as np
import pytest

from eostool import files
from eostool.errors import FormatError
from eostool.files import gunzip, read_buffer


@pytest.fixture(params=["isal", "zlib"])
def inflater(request, monkeypatch):
    """Each test runs with ISA-L (where installed) and with Python's zlib."""
    if request.param == "isal":
        pytest.importorskip("isal")
    else:
        monkeypatch.setattr(files, "_inflater", lambda: zlib)
    return request.param


def _text(size: int) -> bytes:
    rng = np.random.default_rng(5)
    return "\n".join(f"{x:.8e}" for x in rng.standard_normal(size)).encode()


@pytest.mark.parametrize("block", [1 << 20, 1000, 1])
def test_gunzip_gives_what_gzip_gives(inflater, block):
    data = _text(20000)
    assert gunzip(gzip.compress(data), block=block) == data


def test_every_member_of_a_multi_member_file_is_read(inflater):
    parts = [b"first\n", _text(3000), b"", b"last"]
    assert gunzip(b"".join(gzip.compress(p) for p in parts)) == b"".join(parts)


def test_an_empty_member_and_trailing_zero_padding(inflater):
    assert gunzip(gzip.compress(b"")) == b""
    assert gunzip(gzip.compress(b"abc") + b"\0" * 16) == b"abc"


def test_a_truncated_stream_is_an_eof_error(inflater):
    packed = gzip.compress(_text(5000))
    for cut in (len(packed) // 2, len(packed) - 3):
        with pytest.raises(EOFError):
            gunzip(packed[:cut])


def test_a_wrong_checksum_or_corrupt_data_is_a_zlib_error(inflater):
    packed = bytearray(gzip.compress(_text(5000)))
    bad_crc = bytes(packed[:-8]) + bytes(8)
    with pytest.raises(zlib.error):
        gunzip(bad_crc)
    packed[len(packed) // 2] ^= 0xFF
    with pytest.raises((zlib.error, EOFError)):
        gunzip(bytes(packed))


def test_read_buffer_pads_the_gunzipped_content_with_spaces(inflater, tmp_path):
    data = _text(4000)
    path = tmp_path / "t.txt.gz"
    path.write_bytes(gzip.compress(data))
    buf, size, gzipped = read_buffer(path, pad=7)
    assert gzipped
    assert size == len(data)
    assert bytes(buf[:size]) == data
    assert bytes(buf[size:]) == b" " * 7


def test_read_buffer_names_the_file_of_a_truncated_gzip(inflater, tmp_path):
    path = tmp_path / "cut.txt.gz"
    path.write_bytes(gzip.compress(_text(4000))[:-20])
    with pytest.raises(FormatError, match="is it truncated") as info:
        read_buffer(path)
    assert "cut.txt.gz" in str(info.value)
