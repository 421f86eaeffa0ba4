"""scipy.integrate.solve_ivp on the closed loop bench_sim integrates (same model, gains, x0,
tolerances, analytic Jacobian), and a tight reference for the accuracy comparison.
Usage: sim_vs_scipy.py MODEL.py [LABEL OURS_MS X1 .. X6]...   (one group per integrator of ours)"""
import importlib.util
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

spec = importlib.util.spec_from_file_location("model", sys.argv[1])
model = importlib.util.module_from_spec(spec)
spec.loader.exec_module(model)
ours = []  # (label, ms, final state)
for i in range(2, len(sys.argv), 8):
    ours.append((sys.argv[i], float(sys.argv[i + 1]), np.array([float(v) for v in sys.argv[i + 2:i + 8]])))
K = np.array(model.K, dtype=float)
u_star = np.array(model.u_star)


def control(x):
    return u_star - K @ x


def rhs(t, x):
    return model.f(x, control(x))


def jac(t, x):
    u = control(x)
    return np.array(model.dfdx(x, u)) + np.array(model.dfdu(x, u)) @ (-K)


x0 = np.full(6, 5.0)
ref = solve_ivp(rhs, (0, 10), x0, method="Radau", jac=jac, rtol=1e-13, atol=1e-15).y[:, -1]
scale = np.linalg.norm(ref)
print(f"reference final state (Radau rtol 1e-13): {ref}")
print(f"{'method':18} {'ms':>9} {'final-state error / |x|':>24}")
lsoda_ms = None
for method in ["LSODA", "BDF", "Radau", "RK45"]:
    best = 1e300
    for _ in range(3):
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0, 10), x0, method=method, jac=jac if method != "RK45" else None, rtol=1e-8, atol=1e-10)
        best = min(best, (time.perf_counter() - t0) * 1e3)
    if method == "LSODA":
        lsoda_ms = best
    err = np.linalg.norm(sol.y[:, -1] - ref) / scale
    print(f"scipy {method:12} {best:9.2f} {err:24.3e}")
for label, ms, final in ours:
    err = np.linalg.norm(final - ref) / scale
    print(f"stabilis {label:9} {ms:9.2f} {err:24.3e}   ours / LSODA = {ms / lsoda_ms:.3f}  (target <= 1.0)")
