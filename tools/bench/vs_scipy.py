"""Shared by lyap_vs_scipy.py and stein_vs_scipy.py (imported from their folder): the test
matrices, Matrix Market output, best-of timing, running an Octave script, and reading
Google Benchmark's JSON."""
import json
import subprocess
import sys
import time

import numpy as np


def make_matrix(n, seed):
    """Stable non-normal test matrix: Gaussian/sqrt(n) + strictly upper Gaussian/n, abscissa −0.5."""
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n)) / np.sqrt(n) + np.triu(rng.standard_normal((n, n)), 1) / n
    A -= (np.linalg.eigvals(A).real.max() + 0.5) * np.eye(n)
    return A


def write_mtx(path, A):
    n, m = A.shape
    with open(path, "w") as f:
        f.write("%%%%MatrixMarket matrix array real general\n%d %d\n" % (n, m))
        np.savetxt(f, A.reshape(-1, order="F"), fmt="%.17g")


def best_of(repeat, fn):
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run_octave(script):
    """Runs an Octave script whose lines 'OCTAVE n schur_s solve_s residual' are the results;
    returns {n: (schur_s, solve_s, residual)}, or None (with the reason on stderr)."""
    try:
        out = subprocess.run(["octave", "--no-gui", "--quiet", "--no-window-system", script],
                             capture_output=True, text=True, timeout=3600)
    except (OSError, subprocess.TimeoutExpired) as e:
        print(f"octave failed: {e}", file=sys.stderr)
        return None
    results = {}
    for line in out.stdout.splitlines():
        if line.startswith("OCTAVE"):
            _, n, ts, tl, res = line.split()
            results[int(n)] = (float(ts), float(tl), float(res))
    if not results:
        print("octave produced no timings (is octave-control installed?):\n" + out.stderr[-2000:], file=sys.stderr)
        return None
    return results


def run_google_benchmark(bench, dirname, sizes, repetitions=1):
    """Runs BENCH --matrices=DIR on the benchmarks named KIND/n for n in SIZES; returns
    {(kind, n): (best seconds over the repetitions, that benchmark's JSON entry)}."""
    pattern = "/(" + "|".join(str(n) for n in sizes) + ")(/|$)"
    command = [bench, f"--matrices={dirname}", f"--benchmark_filter={pattern}", "--benchmark_format=json"]
    if repetitions > 1:
        command += [f"--benchmark_repetitions={repetitions}", "--benchmark_report_aggregates_only=false"]
    out = subprocess.run(command, capture_output=True, text=True, check=True)
    results = {}
    for b in json.loads(out.stdout)["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        name = b["name"].split("/")
        kind, n = name[0], int(name[1])
        seconds = b["real_time"] / {"ms": 1e3, "us": 1e6, "ns": 1e9, "s": 1.0}[b["time_unit"]]
        if (kind, n) not in results or seconds < results[(kind, n)][0]:
            results[(kind, n)] = (seconds, b)  # the best repetition, like best_of for the others
    return results
