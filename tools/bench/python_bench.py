#!/usr/bin/env python3
"""The Python package against scipy, side by side in one run (issue #20's speed targets).

    PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_bench.py [--repeat N] [--quick]

Prints, for each target, both times, their ratio and PASS/FAIL:
  * stabilis.shifted_lyap(A_C, S, psi) at n = 800, in process, against
    scipy.linalg.solve_continuous_lyapunov on the same matrices (the shifted equation as scipy's
    A X + X A^T = Q with A = (A_C + psi/2 I)^T): ratio <= 0.6;
  * stabilis.place at n = 50, m = 10 (YT) against scipy.signal.place_poles (YT): ratio <= 0.1,
    and kappa(X) no worse than scipy's (each on its own eigenvectors with unit columns);
  * `import stabilis` against `import scipy.signal`, each in a fresh interpreter (numpy is
    imported by both): ratio <= 0.5;
  * the binding's overhead on a 4x4 place: a Python call's time minus the C++ PlacePoles time
    (stabilis._stabilis._time_place_native): <= 20 us.
Times are the best of --repeat runs (wall clock). Machines differ; the ratios are the figures.
"""
import argparse
import subprocess
import sys
import time

import numpy as np


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def verdict(ok):
    return "PASS" if ok else "FAIL"


def lyapunov(stabilis, scipy_linalg, n, repeat):
    """Timed twice: as called by default (with the sep / condition estimate, which scipy does not
    compute) and with estimate_sep=False (the work scipy does: Schur, transform, triangular solve).
    The target is checked on the default call."""
    rng = np.random.default_rng(800)
    M = rng.standard_normal((n, n)) / np.sqrt(n)
    A_C = M - (np.abs(np.linalg.eigvals(M)).max() + 1.0) * np.eye(n)
    G = rng.standard_normal((n, n)) / np.sqrt(n)
    S = G @ G.T + np.eye(n)
    psi = 0.5
    A_shift = (A_C + 0.5 * psi * np.eye(n)).T
    ours = best(lambda: stabilis.shifted_lyap(A_C, S, psi), repeat)
    ours_nosep = best(lambda: stabilis.shifted_lyap(A_C, S, psi, estimate_sep=False), repeat)
    theirs = best(lambda: scipy_linalg.solve_continuous_lyapunov(A_shift, -S), repeat)
    schur = best(lambda: scipy_linalg.schur(A_C), repeat)
    sol = stabilis.shifted_lyap(A_C, S, psi)
    R_scipy = scipy_linalg.solve_continuous_lyapunov(A_shift, -S)
    difference = np.linalg.norm(sol.R - R_scipy) / np.linalg.norm(R_scipy)
    ratio = ours / theirs
    print(f"shifted_lyap n={n}: stabilis {ours:.3f} s (without the sep estimate {ours_nosep:.3f} s), scipy "
          f"{theirs:.3f} s (its Schur form alone {schur:.3f} s); ratio {ratio:.3f} (target <= 0.6) "
          f"{verdict(ratio <= 0.6)}, without sep {ours_nosep / theirs:.3f}; status {sol.status}, residual "
          f"{sol.residual:.2e}, sep {sol.sep:.3g}, ||R - R_scipy||/||R_scipy|| = {difference:.1e}")
    return ratio <= 0.6


def placement(stabilis, scipy_signal, n, m, repeat, seeds=(50, 51, 52)):
    """Both maximise |det X| from different starts and reach different local optima, so kappa(X)
    is compared over several cases (geometric mean of the ratios) and the times summed."""
    import warnings
    ours_total = theirs_total = 0.0
    kappa_ratios = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        pairs = n // 4
        real = -np.linspace(1.0, 10.0, n - 2 * pairs)
        centres = -np.linspace(1.5, 8.0, pairs)
        widths = np.linspace(0.5, 4.0, pairs)
        poles = np.concatenate([real, centres + 1j * widths, centres - 1j * widths])
        ours = best(lambda: stabilis.place(A, B, poles), repeat)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy: "Convergence was not reached after maxiter iterations"
            t0 = time.perf_counter()
            s = scipy_signal.place_poles(A, B, poles, method="YT")
            theirs = time.perf_counter() - t0  # one run: seconds each, its noise is small
        r = stabilis.place(A, B, poles)
        kappa_scipy = np.linalg.cond(s.X)
        kappa_ratios.append(r.eigenvector_condition / kappa_scipy)
        ours_total += ours
        theirs_total += theirs
        print(f"  place n={n} m={m} seed {seed}: stabilis {ours * 1e3:.0f} ms ({r.nb_iter} sweeps), scipy "
              f"{theirs * 1e3:.0f} ms ({s.nb_iter} iterations); kappa(X) {r.eigenvector_condition:.5g} vs "
              f"{kappa_scipy:.5g}; pole error {r.pole_error:.1e}")
    ratio = ours_total / theirs_total
    kappa = float(np.exp(np.mean(np.log(kappa_ratios))))
    ok = ratio <= 0.1 and kappa <= 1.0
    print(f"place n={n} m={m}: time ratio {ratio:.4f} (target <= 0.1), kappa(X) ratio geometric mean {kappa:.4f} "
          f"(target <= 1) {verdict(ok)}")
    return ok


def import_time(repeat):
    def fresh(statement):
        code = f"import time, numpy; t = time.perf_counter(); {statement}; print(time.perf_counter() - t)"
        runs = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
                for _ in range(repeat)]
        return min(runs)

    ours = fresh("import stabilis")
    theirs = fresh("import scipy.signal")
    ratio = ours / theirs
    print(f"import: stabilis {ours * 1e3:.1f} ms, scipy.signal {theirs * 1e3:.1f} ms (numpy preloaded in both), "
          f"ratio {ratio:.3f} (target <= 0.5) {verdict(ratio <= 0.5)}")
    return ratio <= 0.5


def binding_overhead(stabilis, repeat):
    A = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [1, 2, 3, 4.0]])
    B = np.array([[0, 0], [0, 1], [1, 0], [0, 1.0]])
    poles = np.array([-1, -2, -3 + 4j, -3 - 4j])
    calls = 2000
    native = min(stabilis._stabilis._time_place_native(A, B, poles, calls)[0] for _ in range(repeat))
    python = best(lambda: [stabilis.place(A, B, poles) for _ in range(calls)], repeat) / calls
    overhead = python - native
    print(f"place 4x4: Python call {python * 1e6:.1f} us, C++ alone {native * 1e6:.1f} us, binding overhead "
          f"{overhead * 1e6:.1f} us (target <= 20 us) {verdict(overhead <= 20e-6)}")
    return overhead <= 20e-6


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="n = 200 for the Lyapunov case (a smoke run)")
    args = parser.parse_args()
    import stabilis
    import scipy.linalg as scipy_linalg
    import scipy.signal as scipy_signal
    results = [
        lyapunov(stabilis, scipy_linalg, 200 if args.quick else 800, args.repeat),
        placement(stabilis, scipy_signal, 50, 10, args.repeat),
        import_time(args.repeat),
        binding_overhead(stabilis, args.repeat),
    ]
    print(f"{sum(results)}/{len(results)} targets met")
    return 0 if all(results) else 1


if __name__ == "__main__":
    sys.exit(main())
