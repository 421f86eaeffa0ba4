#!/usr/bin/env python3
"""Compare Stabilis' shifted Lyapunov solver with scipy and GNU Octave (SLICOT SB03MD).

Run through tools/bench/lyap_vs_scipy.sh (which installs python3-scipy, and Octave with
octave-control when asked, from Debian). Builds nothing: it expects BUILD/bin/bench_lyap and,
for the process comparison, BUILD/bin/stabilis (subcommand `lyap`).

For n in {10, 100, 400, 800, 1200} it writes the same matrices A_n (Matrix Market) that
bench_lyap reads, then times in this one run:
  * scipy: scipy.linalg.schur(A) alone and solve_continuous_lyapunov(Ãᵀ, −S), Ã = A + ψ/2 I;
  * Octave (if present with the control package): schur(A) and lyap(Ãᵀ, S) (SB03MD);
  * Stabilis: bench_lyap --matrices=DIR (Schur alone, solve without and with the sep estimate);
  * at n = 800, the whole process `stabilis lyap --a A.mtx --psi ψ -o R.mtx` against a Python
    process doing the same with scipy (mmread, solve, mmwrite).
Every time is the best of REPEAT wall-clock runs. Targets of issue 4 are printed with PASS/FAIL.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import scipy.linalg

from vs_scipy import best_of, make_matrix, run_google_benchmark, run_octave, write_mtx

PSI = 0.2
SIZES = [10, 100, 400, 800, 1200]


def scaled_residual(A, R, S, psi):
    E = A.T @ R + R @ A + psi * R + S
    return np.linalg.norm(E) / ((2 * np.linalg.norm(A) + abs(psi)) * np.linalg.norm(R) + np.linalg.norm(S))


def time_scipy(A, repeat):
    n = A.shape[0]
    At = (A + 0.5 * PSI * np.eye(n)).T.copy()
    S = np.eye(n)
    schur = best_of(repeat, lambda: scipy.linalg.schur(A))
    R = None

    def solve():
        nonlocal R
        R = scipy.linalg.solve_continuous_lyapunov(At, -S)

    lyap = best_of(repeat, solve)
    return schur, lyap, scaled_residual(A, R, S, PSI)


def time_octave(dirname, sizes, repeat):
    """Returns {n: (schur_s, lyap_s, residual)} or None if Octave/control is unavailable."""
    if shutil.which("octave") is None:
        return None
    script = os.path.join(dirname, "bench.m")
    with open(script, "w") as f:
        f.write("pkg load control\n")
        for n in sizes:
            f.write(
                f"A = load('{dirname}/A_{n}.txt'); n = rows(A); At = (A + {PSI / 2!r}*eye(n))'; S = eye(n);\n"
                f"ts = inf; tl = inf;\n"
                f"for k = 1:{repeat}\n  t = tic; [U, T] = schur(A); ts = min(ts, toc(t));\n"
                f"  t = tic; R = lyap(At, S); tl = min(tl, toc(t));\nend\n"
                f"E = A'*R + R*A + {PSI!r}*R + S;\n"
                f"res = norm(E, 'fro') / ((2*norm(A, 'fro') + {PSI!r})*norm(R, 'fro') + norm(S, 'fro'));\n"
                f"printf('OCTAVE %d %.6g %.6g %.3g\\n', n, ts, tl, res);\n"
            )
    for n in sizes:
        np.savetxt(os.path.join(dirname, f"A_{n}.txt"), _cache[n], fmt="%.17g")
    return run_octave(script)


def time_processes(stabilis, dirname, n, repeat):
    a = os.path.join(dirname, f"A_{n}.mtx")
    r_ours = os.path.join(dirname, f"R_{n}_stabilis.mtx")
    r_py = os.path.join(dirname, f"R_{n}_scipy.mtx")
    ours = best_of(repeat, lambda: subprocess.run([stabilis, "lyap", "--a", a, "--psi", repr(PSI), "-o", r_ours],
                                                  check=True, stdout=subprocess.DEVNULL))
    code = ("import sys, numpy as np, scipy.io, scipy.linalg\n"
            "A = np.asarray(scipy.io.mmread(sys.argv[1])); n = A.shape[0]; psi = float(sys.argv[3])\n"
            "R = scipy.linalg.solve_continuous_lyapunov((A + psi/2*np.eye(n)).T, -np.eye(n))\n"
            "scipy.io.mmwrite(sys.argv[2], (R + R.T) / 2)\n")
    py = best_of(repeat, lambda: subprocess.run([sys.executable, "-c", code, a, r_py, repr(PSI)], check=True))
    import scipy.io
    R1 = np.asarray(scipy.io.mmread(r_ours))
    R2 = np.asarray(scipy.io.mmread(r_py))
    return ours, py, np.linalg.norm(R1 - R2) / np.linalg.norm(R2)


_cache = {}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="build directory holding bin/bench_lyap, bin/stabilis")
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-octave", action="store_true")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    bench = os.path.join(args.build, "bin", "bench_lyap")
    stabilis = os.path.join(args.build, "bin", "stabilis")
    if not os.access(bench, os.X_OK):
        sys.exit(f"missing {bench}: build the project first (cmake --build {args.build} --target bench_lyap)")

    with tempfile.TemporaryDirectory(prefix="lyap_vs_scipy_") as dirname:
        for n in sizes:
            _cache[n] = make_matrix(n, 1000 + n)
            write_mtx(os.path.join(dirname, f"A_{n}.mtx"), _cache[n])
        print(f"load average before: {os.getloadavg()}  (times are wall clock, best of {args.repeat})")
        scipy_t = {n: time_scipy(_cache[n], args.repeat) for n in sizes}
        octave_t = None if args.no_octave else time_octave(dirname, sizes, args.repeat)
        ours = run_google_benchmark(bench, dirname, sizes)

        print()
        hdr = (f"{'n':>5} {'schur':>9} {'stabilis':>9} {'+sep':>9} {'/schur':>7} {'resid':>8} | "
               f"{'scipy sch':>9} {'scipy lyap':>10} {'/its sch':>8} {'ours/scipy':>10} | "
               f"{'oct sch':>8} {'oct lyap':>8} {'ours/oct':>8}")
        print(hdr)
        print("-" * len(hdr))
        checks = []
        for n in sizes:
            schur = ours[("BM_SchurOnly", n)][0]
            solve, b = ours[("BM_Lyapunov", n)]
            solve_sep, _ = ours[("BM_LyapunovSep", n)]
            vs_schur = b.get("vs_schur", solve / schur)
            resid = b.get("residual", float("nan"))
            s_sch, s_lyap, s_res = scipy_t[n]
            line = (f"{n:5d} {schur:9.4f} {solve:9.4f} {solve_sep:9.4f} {vs_schur:7.2f} {resid:8.1e} | "
                    f"{s_sch:9.4f} {s_lyap:10.4f} {s_lyap / s_sch:8.2f} {solve / s_lyap:10.2f} |")
            if octave_t and n in octave_t:
                o_sch, o_lyap, _ = octave_t[n]
                line += f" {o_sch:8.4f} {o_lyap:8.4f} {solve / o_lyap:8.2f}"
            print(line)
            if n >= 100:
                checks.append((f"n={n}: solve <= 1.3 x Schur-only (same iterations)", vs_schur <= 1.3, vs_schur))
            checks.append((f"n={n}: scaled residual <= 1e-14", resid <= 1e-14, resid))
            if n == 800:
                checks.append(("n=800: <= 0.5 x scipy", solve / s_lyap <= 0.5, solve / s_lyap))
                if octave_t and n in octave_t:
                    checks.append(("n=800: <= 0.7 x Octave/SLICOT", solve / octave_t[n][1] <= 0.7,
                                   solve / octave_t[n][1]))
            if n == 1200:
                checks.append(("n=1200: <= 0.25 x scipy", solve / s_lyap <= 0.25, solve / s_lyap))
        print("\n'stabilis' = SolveShiftedLyapunov without sep (the work scipy/SB03MD JOB='X' do); '+sep' adds "
              "sep₂ = 1 / lambda_max(H) and the 2-norm condition (the default: one more triangular solve).")

        if 800 in sizes:
            if os.access(stabilis, os.X_OK):
                p_ours, p_py, diff = time_processes(stabilis, dirname, 800, args.repeat)
                print(f"\nprocess at n=800: stabilis lyap {p_ours:.3f} s, python+scipy {p_py:.3f} s, "
                      f"ratio {p_ours / p_py:.2f}, ||R_ours - R_scipy||_F/||R_scipy||_F = {diff:.2e}")
                checks.append(("n=800: stabilis lyap process <= 0.7 x python+scipy process", p_ours / p_py <= 0.7,
                               p_ours / p_py))
            else:
                print(f"\n(no {stabilis}: process comparison skipped)")
        print()
        for text, ok, value in checks:
            print(f"{'PASS' if ok else 'FAIL'}  {text}  ({value:.3g})")
        print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
