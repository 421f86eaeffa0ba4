"""Pipeline calls release the GIL (another Python thread runs meanwhile) and are serialised by
the library's lock, so concurrent calls from several threads give the same results as one
after the other."""
import threading
import time

import numpy as np

import stabilis
from conftest import problem_path


def test_other_threads_run_during_a_pipeline_call():
    problem = stabilis.Problem.load(problem_path("fuel_cell_certified"))
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    t0 = time.perf_counter()
    stabilis.design(problem)  # about a second or two of C++ work
    t1 = time.perf_counter()
    stop.set()
    thread.join()
    during = [t for t in ticks if t0 < t < t1]
    # the ticker would get nothing in while the GIL is held
    assert len(during) >= 0.2 * (t1 - t0) / 0.001 / 4, (len(during), t1 - t0)


def test_concurrent_calls_give_the_serial_results():
    names = ["fuel_cell", "fuel_cell_certified", "fuel_cell_eigenvalues", "manipulator"]
    serial = {name: stabilis.design(problem_path(name)).K for name in names}
    results, errors = {}, []

    def work(name):
        try:
            problem = stabilis.Problem.load(problem_path(name))
            results[name] = stabilis.design(problem).K
            problem.check()
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(name,)) for name in names * 2]
    for t in threads:
        t.start()
    # matrix-level calls meanwhile, on this thread (no lock)
    for _ in range(50):
        stabilis.place(np.diag([1.0, 2.0]), np.eye(2), [-1, -2])
    for t in threads:
        t.join()
    assert not errors
    for name in names:
        assert np.array_equal(results[name], serial[name])
