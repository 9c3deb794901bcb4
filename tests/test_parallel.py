"""Large arrays on every core: the same numbers to the bit with any number of threads, and no
threads where the caller runs its own."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import eostool
from eostool.eos import parallel

N = parallel.PARALLEL_MIN * 2 + 12345  # large enough to be split, and not a multiple of anything


@pytest.fixture(params=["Til_iron", "Til_water", "idg_def"])
def analytic(request):
    return eostool.material(request.param)


def _states(seed=3):
    rng = np.random.default_rng(seed)
    return rng.uniform(100.0, 20000.0, N), 10 ** rng.uniform(3.0, 8.5, N)


def _each_thread_count(monkeypatch, call):
    results = []
    for count in ("1", "2", "3"):
        monkeypatch.setenv(parallel.THREADS_ENV, count)
        results.append(call())
    return results


def test_analytic_models_give_the_same_bits_on_any_number_of_threads(monkeypatch, analytic):
    rho, u = _states()
    for method in ("pressure", "sound_speed"):
        one, two, three = _each_thread_count(monkeypatch, lambda m=method: getattr(analytic, m)(rho, u))
        np.testing.assert_array_equal(one, two)
        np.testing.assert_array_equal(one, three)


def test_tables_give_the_same_bits_and_flags_on_any_number_of_threads(monkeypatch, real_table):
    iron = eostool.material("ANEOS_iron", table=real_table("swift/ANEOS_iron_S20.txt.gz"))
    rho, u = _states(5)
    for method in ("pressure", "temperature", "flags"):
        one, two, three = _each_thread_count(monkeypatch, lambda m=method: getattr(iron, m)(rho, u))
        np.testing.assert_array_equal(one, two)
        np.testing.assert_array_equal(one, three)
    cut = N // 5 * 5
    shaped = iron.pressure(rho[:cut].reshape(-1, 5), u[:cut].reshape(-1, 5))
    np.testing.assert_array_equal(shaped.ravel(), iron.pressure(rho[:cut], u[:cut]))


def test_hm80_gives_the_same_bits_on_any_number_of_threads(monkeypatch, real_table):
    rock = eostool.material("HM80_rock", table=real_table("swift/HM80_rock.txt"))
    rho, u = _states(7)
    one, two = _each_thread_count(monkeypatch, lambda: rock.pressure(rho, u))[:2]
    np.testing.assert_array_equal(one, two)


def test_a_call_from_a_worker_thread_is_not_split_again(monkeypatch):
    seen = []

    def record(*arrays):
        seen.append((threading.current_thread().name, arrays[0].size))
        return arrays[0] * 2

    monkeypatch.setenv(parallel.THREADS_ENV, "4")
    x = np.arange(N, dtype=float)
    np.testing.assert_array_equal(parallel.split_map(record, [x]), 2 * x)
    assert len(seen) == 4
    assert sum(size for _, size in seen) == N
    seen.clear()
    worker = threading.Thread(target=lambda: parallel.split_map(record, [x]))
    worker.start()
    worker.join()
    assert [size for _, size in seen] == [N]


def test_the_thread_count_comes_from_the_environment(monkeypatch):
    monkeypatch.setenv(parallel.THREADS_ENV, "3")
    assert parallel.threads() == 3
    monkeypatch.setenv(parallel.THREADS_ENV, "none")
    assert parallel.threads() == parallel.usable_cores()
    monkeypatch.delenv(parallel.THREADS_ENV)
    assert parallel.threads() == parallel.usable_cores()


def test_the_ideal_gas_products_stay_in_the_calling_thread(monkeypatch):
    """P = (gamma - 1) u rho and T = u / c_v are bound by memory bandwidth: on the numpy path
    threads only add copies (2 threads measured 0.8x one), so they are not split; s (powf) is."""
    from eostool.eos.compiled import KERNELS_ENV
    from eostool.eos.ideal_gas import IdealGas

    monkeypatch.setenv(KERNELS_ENV, "numpy")
    monkeypatch.setenv(parallel.THREADS_ENV, "2")
    gas = IdealGas(c_v=700.0)
    rho, u = _states()
    seen = []
    real_split_map = parallel.split_map

    def spy(func, arrays):
        seen.append(arrays[0].size)
        return real_split_map(func, arrays)

    monkeypatch.setattr(parallel, "split_map", spy)
    np.testing.assert_array_equal(gas.pressure(rho, u), (gas.gamma - 1.0) * u * rho)
    np.testing.assert_array_equal(gas.temperature(rho, u), u / 700.0)
    assert seen == []
    gas.entropy(rho, u)
    assert seen == [N]
