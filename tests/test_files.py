"""eostool.files: atomic outputs that refuse non-regular targets and inputs, and bounded reading."""

from __future__ import annotations

import gzip
import os
import zlib

import numpy as np
import pytest

from eostool import files
from eostool.errors import FormatError, InputError, OutputError, OutputExistsError
from eostool.files import (
    DEFAULT_MAX_BYTES,
    atomic_path,
    check_allocation,
    gunzip,
    max_bytes,
    read_buffer,
    read_bytes,
    read_head,
)


def _leftovers(directory):
    return sorted(p.name for p in directory.iterdir() if p.name.endswith(".part"))


def test_atomic_path_writes_and_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "out.txt"
    with atomic_path(target) as tmp:
        tmp.write_text("table")
    assert target.read_text() == "table"
    assert _leftovers(tmp_path) == []


def test_a_file_that_appears_while_writing_is_kept_and_the_run_fails(tmp_path):
    target = tmp_path / "out.txt"

    def lose_the_race() -> None:
        with atomic_path(target) as tmp:
            tmp.write_text("mine")
            target.write_text("the other run's")  # the other run wins the race

    with pytest.raises(OutputError, match="appeared while writing"):
        lose_the_race()
    assert target.read_text() == "the other run's"
    assert _leftovers(tmp_path) == []


def test_an_existing_output_needs_force(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(OutputExistsError, match="use --force"), atomic_path(target):
        pass
    with atomic_path(target, force=True) as tmp:
        tmp.write_text("new")
    assert target.read_text() == "new"


@pytest.mark.parametrize("kind", ["symlink", "fifo", "directory"])
def test_a_target_that_is_not_a_regular_file_is_refused_even_with_force(tmp_path, kind):
    target = tmp_path / "out.txt"
    kept = tmp_path / "kept.txt"
    kept.write_text("keep me")
    {
        "symlink": lambda: target.symlink_to(kept),
        "fifo": lambda: os.mkfifo(target),
        "directory": target.mkdir,
    }[kind]()
    with pytest.raises(OutputError, match=r"symbolic link|not a regular file|is a directory"):  # noqa: SIM117
        with atomic_path(target, force=True):
            pass
    assert kept.read_text() == "keep me"
    assert os.path.lexists(target)
    assert _leftovers(tmp_path) == []


def test_a_device_is_never_replaced(tmp_path):
    with (
        pytest.raises(OutputError, match="/dev/null is not a regular file"),
        atomic_path("/dev/null", force=True),
    ):
        pass


def test_an_input_is_never_overwritten_even_through_a_hard_link(tmp_path):
    source = tmp_path / "in.txt"
    source.write_text("input")
    alias = tmp_path / "alias.txt"
    os.link(source, alias)
    for target in (source, alias):
        with pytest.raises(OutputError, match="is an input of this command"):  # noqa: SIM117
            with atomic_path(target, force=True, inputs=[source]):
                pass
    assert source.read_text() == "input"


def test_a_parent_that_is_a_file_is_named(tmp_path):
    (tmp_path / "afile").write_text("x")
    with pytest.raises(OutputError, match=r"afile/x\.h5: .*afile is not a directory"):  # noqa: SIM117
        with atomic_path(tmp_path / "afile" / "x.h5"):
            pass


def test_a_full_disk_names_the_users_path_not_the_temporary_one(tmp_path):
    import errno

    target = tmp_path / "x.txt"
    with pytest.raises(OutputError) as caught, atomic_path(target) as tmp:
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp))
    assert str(caught.value) == f"cannot write {target}: No space left on device"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    ("text", "expected"),
    [("", DEFAULT_MAX_BYTES), ("1000", 1000), ("4k", 4096), ("2M", 2 << 20), ("1.5G", 3 << 29), ("x", None)],
)
def test_max_bytes_reads_the_environment(monkeypatch, text, expected):
    monkeypatch.setenv("EOSTOOL_MAX_BYTES", text)
    assert max_bytes() == (DEFAULT_MAX_BYTES if expected is None else expected)


def test_inflation_stops_at_the_cap_and_says_how_to_raise_it(tmp_path, monkeypatch):
    monkeypatch.setenv("EOSTOOL_MAX_BYTES", "64k")
    bomb = tmp_path / "t.txt.gz"
    bomb.write_bytes(gzip.compress(b" " * (1 << 20)))
    with pytest.raises(FormatError, match=r"more than 64 KiB .*EOSTOOL_MAX_BYTES=BYTES") as caught:
        read_bytes(bomb)
    assert caught.value.path == bomb
    small = tmp_path / "s.txt.gz"
    small.write_bytes(gzip.compress(b"x" * 1000))
    assert read_bytes(small) == b"x" * 1000


@pytest.mark.parametrize("path", ["/dev/zero", "fifo"])
def test_only_regular_files_are_read(tmp_path, path):
    if path == "fifo":
        path = tmp_path / "f"
        os.mkfifo(path)
    for read in (read_bytes, read_head):
        with pytest.raises(FormatError, match="not a regular file"):
            read(path)


def test_an_allocation_above_the_cap_is_refused(monkeypatch):
    monkeypatch.setenv("EOSTOOL_MAX_BYTES", "1M")
    check_allocation(1000, 8, "the grid")
    with pytest.raises(InputError, match=r"the grid: 1000000 points need about 7\.63 MiB"):
        check_allocation(1_000_000, 8, "the grid")


# --- gunzip: ISA-L or zlib, a block at a time into one buffer ---------------------------------------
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
def test_gunzip_gives_what_gzip_gives(inflater, block, monkeypatch):
    monkeypatch.setattr(files, "_CHUNK", block)
    data = _text(20000)
    assert gunzip(gzip.compress(data), "t.gz") == data


def test_every_member_of_a_multi_member_file_is_read(inflater):
    parts = [b"first\n", _text(3000), b"", b"last"]
    assert gunzip(b"".join(gzip.compress(p) for p in parts), "t.gz") == b"".join(parts)


def test_an_empty_member_and_trailing_zero_padding(inflater):
    assert gunzip(gzip.compress(b""), "t.gz") == b""
    assert gunzip(gzip.compress(b"abc") + b"\0" * 16, "t.gz") == b"abc"


def test_a_truncated_or_corrupt_stream_names_the_file(inflater):
    packed = gzip.compress(_text(5000))
    flipped = bytearray(packed)
    flipped[len(flipped) // 2] ^= 0xFF
    for bad in (packed[: len(packed) // 2], packed[:-3], packed[:-8] + bytes(8), bytes(flipped)):
        with pytest.raises(FormatError, match="not a valid gzip file") as caught:
            gunzip(bad, "t.gz")
        assert str(caught.value.path) == "t.gz"


def test_the_cap_holds_with_either_inflater(inflater):
    data = b"y" * 5000
    assert gunzip(gzip.compress(data), "t.gz", limit=5000) == data
    with pytest.raises(FormatError, match="decompresses to more than"):
        gunzip(gzip.compress(data), "t.gz", limit=4999)


def test_read_buffer_pads_the_gunzipped_content_with_spaces(inflater, tmp_path):
    data = _text(4000)
    path = tmp_path / "t.txt.gz"
    path.write_bytes(gzip.compress(data))
    buf, size, gzipped = read_buffer(path, pad=7)
    assert gzipped
    assert size == len(data)
    assert bytes(buf[:size]) == data
    assert bytes(buf[size:]) == b" " * 7
