#!/usr/bin/env python3
"""Compare Stabilis' shifted Stein solver with scipy and GNU Octave (SLICOT SB03MD, DICO='D').

Run through tools/bench/stein_vs_scipy.sh (which installs python3-scipy, and Octave with
octave-control when asked, from Debian). Builds nothing: it expects BUILD/bin/bench_stein.

The equation is  Φᵀ R Φ − γ R = −S,  γ = e^(−ψ Tₛ)  (ψ = 1, Tₛ = 0.01, S = I), i.e. the plain Stein
equation  a R aᵀ − R + q = 0  of a = Φᵀ/√γ, q = S/γ, which is what scipy's
solve_discrete_lyapunov(a, q) and Octave's dlyap(a, q) solve. For n in SIZES it writes Φ_n
(Matrix Market) for bench_stein, Φ_n = expm(A_n h) with A_n the matrices of lyap_vs_scipy.py
(Gaussian/√n + upper/n, abscissa −0.5: complex pairs, non-normal) and h such that ρ(Φ_n) = 0.95,
then times in this one run:
  * scipy: scipy.linalg.schur(Φ) alone; solve_discrete_lyapunov method 'bilinear' (every n) and
    'direct' (a Kronecker solve of order n², only for n ≤ DIRECT_MAX_N);
  * Octave (if present with the control package): schur(Φ) and dlyap(a, q) (SLICOT SB03MD);
  * Stabilis: bench_stein --matrices=DIR (LAPACK Schur alone, SolveShiftedStein with the Schur of the
    same Φ timed in the same iterations).
Every time is the best of REPEAT wall-clock runs. Targets (n ≥ 400) are printed with PASS/FAIL.
"""
import argparse
import os
import shutil
import sys
import tempfile

import numpy as np
import scipy.linalg

from vs_scipy import best_of, make_matrix, run_google_benchmark, run_octave, write_mtx

PSI = 1.0
TS = 0.01
RHO = 0.95
SIZES = [10, 40, 100, 400, 800]
DIRECT_MAX_N = 40  # 'direct' factors an n² × n² matrix


def make_phi(n, seed):
    """Φ = expm(A h), A the matrix of lyap_vs_scipy.py (abscissa −0.5), h with e^(−0.5 h) = ρ(Φ) = RHO."""
    h = -np.log(RHO) / 0.5
    return scipy.linalg.expm(make_matrix(n, seed) * h)


def gamma():
    return np.exp(-PSI * TS)


def scaled_residual(Phi, R, S, g):
    E = Phi.T @ R @ Phi - g * R + S
    return np.linalg.norm(E) / ((np.linalg.norm(Phi) ** 2 + g) * np.linalg.norm(R) + np.linalg.norm(S))


def time_scipy(Phi, repeat):
    n = Phi.shape[0]
    g = gamma()
    a = (Phi.T / np.sqrt(g)).copy()
    S = np.eye(n)
    q = S / g
    out = {"schur": best_of(repeat, lambda: scipy.linalg.schur(Phi))}
    for method in ("bilinear", "direct"):
        if method == "direct" and n > DIRECT_MAX_N:
            continue
        R = None

        def solve():
            nonlocal R
            R = scipy.linalg.solve_discrete_lyapunov(a, q, method=method)

        out[method] = best_of(repeat, solve)
        out[method + "_res"] = scaled_residual(Phi, R, S, g)
    return out


def time_octave(dirname, sizes, phis, repeat):
    """Returns {n: (schur_s, dlyap_s, residual)} or None if Octave/control is unavailable."""
    if shutil.which("octave") is None:
        return None
    g = gamma()
    script = os.path.join(dirname, "bench.m")
    with open(script, "w") as f:
        f.write("pkg load control\n")
        for n in sizes:
            f.write(
                f"P = load('{dirname}/Phi_{n}.txt'); n = rows(P); g = {g!r}; a = P' / sqrt(g); S = eye(n);\n"
                f"ts = inf; tl = inf;\n"
                f"for k = 1:{repeat}\n  t = tic; [U, T] = schur(P); ts = min(ts, toc(t));\n"
                f"  t = tic; R = dlyap(a, S / g); tl = min(tl, toc(t));\nend\n"
                f"E = P'*R*P - g*R + S;\n"
                f"res = norm(E, 'fro') / ((norm(P, 'fro')^2 + g)*norm(R, 'fro') + norm(S, 'fro'));\n"
                f"printf('OCTAVE %d %.6g %.6g %.3g\\n', n, ts, tl, res);\n"
            )
    for n in sizes:
        np.savetxt(os.path.join(dirname, f"Phi_{n}.txt"), phis[n], fmt="%.17g")
    return run_octave(script)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="build directory holding bin/bench_stein")
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-octave", action="store_true")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    bench = os.path.join(args.build, "bin", "bench_stein")
    if not os.access(bench, os.X_OK):
        sys.exit(f"missing {bench}: build it first (cmake --build {args.build} --target bench_stein)")

    with tempfile.TemporaryDirectory(prefix="stein_vs_scipy_") as dirname:
        phis = {}
        for n in sizes:
            phis[n] = make_phi(n, 1000 + n)
            write_mtx(os.path.join(dirname, f"Phi_{n}.mtx"), phis[n])
        rho = {n: np.abs(np.linalg.eigvals(phis[n])).max() for n in sizes}
        print(f"psi = {PSI}, Ts = {TS}, gamma = {gamma():.6g}, sqrt(gamma) = {np.sqrt(gamma()):.6g}; "
              f"rho(Phi) = " + ", ".join(f"{rho[n]:.4f}" for n in sizes))
        print(f"load average before: {os.getloadavg()}  (times are wall clock, best of {args.repeat})")
        scipy_t = {n: time_scipy(phis[n], args.repeat) for n in sizes}
        octave_t = None if args.no_octave else time_octave(dirname, sizes, phis, args.repeat)
        ours = run_google_benchmark(bench, dirname, sizes, args.repeat)

        print()
        hdr = (f"{'n':>5} {'schur':>8} {'stabilis':>8} {'/schur':>7} {'resid':>8} | "
               f"{'sp schur':>8} {'bilinear':>8} {'resid':>8} {'direct':>8} {'ours/bil':>8} | "
               f"{'oc schur':>8} {'dlyap':>8} {'resid':>8} {'ours/oct':>8}")
        print(hdr)
        print("-" * len(hdr))
        checks = []
        for n in sizes:
            schur = ours[("BM_SteinSchurOnly", n)][0]
            solve, b = ours[("BM_Stein", n)]
            vs_schur = b.get("vs_schur", solve / schur)
            resid = b.get("residual", float("nan"))
            sp = scipy_t[n]
            direct = f"{sp['direct']:8.4f}" if "direct" in sp else f"{'-':>8}"
            line = (f"{n:5d} {schur:8.4f} {solve:8.4f} {vs_schur:7.2f} {resid:8.1e} | "
                    f"{sp['schur']:8.4f} {sp['bilinear']:8.4f} {sp['bilinear_res']:8.1e} {direct} "
                    f"{solve / sp['bilinear']:8.2f} |")
            if octave_t and n in octave_t:
                o_sch, o_lyap, o_res = octave_t[n]
                line += f" {o_sch:8.4f} {o_lyap:8.4f} {o_res:8.1e} {solve / o_lyap:8.2f}"
            print(line)
            checks.append((f"n={n}: scaled residual <= 1e-14", resid <= 1e-14, resid))
            if n >= 400:
                checks.append((f"n={n}: <= 0.5 x scipy bilinear", solve / sp["bilinear"] <= 0.5,
                               solve / sp["bilinear"]))
                if octave_t and n in octave_t:
                    checks.append((f"n={n}: <= 1.0 x Octave dlyap (SB03MD)", solve / octave_t[n][1] <= 1.0,
                                   solve / octave_t[n][1]))
                checks.append((f"n={n}: <= 1.4 x its own Schur decomposition (same iterations)", vs_schur <= 1.4,
                               vs_schur))
        print("\n'schur'/'stabilis': LAPACK dgees alone and SolveShiftedStein (bench_stein); '/schur' is their ratio "
              "from the same iterations. 'sp schur': scipy.linalg.schur; 'bilinear'/'direct': "
              "solve_discrete_lyapunov; 'oc': Octave schur and dlyap.")
        if not octave_t:
            print("(Octave with the control package not found: run with --with-octave to include SB03MD)")
        print()
        for text, ok, value in checks:
            print(f"{'PASS' if ok else 'FAIL'}  {text}  ({value:.3g})")
        print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
