"""The compiled kernels' disk cache is stamped with all of the kernels package's sources: a kernel
inlines code from other files of the package, so an edit to any of them must compile it afresh."""

from __future__ import annotations

import shutil
import sys
import textwrap

import pytest

pytest.importorskip("numba", reason="the fast extra (numba) is not installed: no compiled kernels to test")

from eostool.eos import kernels
from eostool.eos.kernels import ideal_gas, sesame_inverse


@pytest.mark.parametrize("dispatcher", [ideal_gas.entropy32, sesame_inverse.settle], ids=lambda d: d.__name__)
def test_a_kernels_cache_is_stamped_with_every_source_of_the_package(dispatcher):
    locator = dispatcher._cache._impl.locator
    assert type(locator).__name__.startswith("Package")
    assert locator.get_source_stamp() == kernels.sources_digest()


def test_an_edit_to_any_kernel_file_changes_the_stamp(tmp_path):
    copy = tmp_path / "kernels"
    shutil.copytree(kernels.FOLDER, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert kernels.sources_digest(copy) == kernels.sources_digest()
    sesame = copy / "sesame.py"
    sesame.write_text(sesame.read_text() + "\n# an edit\n")
    assert kernels.sources_digest(copy) != kernels.sources_digest()


def test_numba_functions_elsewhere_keep_numbas_own_stamp(tmp_path, monkeypatch):
    (tmp_path / "elsewhere_kernel.py").write_text(
        textwrap.dedent(
            """
            import numba

            @numba.njit(cache=True)
            def twice(x):
                return 2 * x
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    import elsewhere_kernel

    try:
        assert elsewhere_kernel.twice(21) == 42
        locator = elsewhere_kernel.twice._cache._impl.locator
        assert not type(locator).__name__.startswith("Package")
        assert locator.get_source_stamp() != kernels.sources_digest()
    finally:
        sys.modules.pop("elsewhere_kernel", None)


def test_a_numba_without_the_locator_classes_keeps_its_own_stamps(monkeypatch, caplog):
    from numba.core import caching

    for name in ("CacheImpl", "_CacheImpl"):
        monkeypatch.delattr(caching, name, raising=False)
    with caplog.at_level("DEBUG", logger="eostool"):
        kernels._install()  # no error: the kernels still load, with numba's per-file stamps
    assert "cache locators not found" in caplog.text
