"""place, lyap, shifted_lyap, ctrb and controllability: residuals scaled by the data, and the
errors a numpy user meets (dtype, shape, non-finite entries)."""
import numpy as np
import pytest

import stabilis


def random_pair(rng, n, m):
    return rng.standard_normal((n, n)), rng.standard_normal((n, m))


def matched_error(achieved, requested):
    """max relative distance after greedy matching (independent of the library's matching)."""
    left = list(achieved)
    worst = 0.0
    for p in requested:
        k = int(np.argmin([abs(a - p) for a in left]))
        worst = max(worst, abs(left.pop(k) - p) / max(abs(p), 1.0))
    return worst


@pytest.mark.parametrize("seed", range(8))
def test_place_random_cases_reach_the_poles(seed):
    rng = np.random.default_rng(seed)
    n, m = 6, 2
    A, B = random_pair(rng, n, m)
    poles = np.array([-1, -2, -3, -4 + 2j, -4 - 2j, -5.5])
    r = stabilis.place(A, B, poles)
    assert r.K.shape == (m, n)
    assert np.array_equal(r.K, r.gain_matrix)
    eig = np.linalg.eigvals(A - B @ r.K)
    scale = np.linalg.norm(A) + np.linalg.norm(B) * np.linalg.norm(r.K)
    assert matched_error(eig, poles) <= 1e-9 * scale
    assert r.converged and r.success and r.path == "eigenvectors"
    assert 1 <= r.eigenvector_condition < 1e6
    assert r.pole_error <= 1e-9 * scale


def test_place_single_input_and_knv0():
    A = np.array([[0, 1.0], [2.0, -1.0]])
    B = np.array([0.0, 1.0])  # 1-D: a column
    r = stabilis.place(A, B, [-2, -3], method="KNV0")
    assert np.allclose(sorted(np.linalg.eigvals(A - B[:, None] @ r.K).real), [-3, -2], atol=1e-12)


def test_place_repeated_pole_beyond_rank_b_takes_the_schur_path():
    A = np.array([[0, 1, 0], [0, 0, 1], [1, 2, 3.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    r = stabilis.place(A, B, [-2, -2, -2])
    assert r.path == "schur" and r.defective
    assert np.isinf(r.eigenvector_condition)
    # char poly (s + 2)^3 is accurate even though the triple pole itself moves by O(eps^(1/3))
    assert np.allclose(np.poly(A - B @ r.K), np.poly([-2, -2, -2]), atol=1e-9)


def test_place_errors():
    A = np.eye(3)
    B = np.ones((3, 1))
    with pytest.raises(ValueError, match="needs 3 poles"):
        stabilis.place(A, B, [-1, -2])
    with pytest.raises(ValueError, match="B must have 3 rows"):
        stabilis.place(A, np.ones((2, 1)), [-1, -2, -3])
    with pytest.raises(ValueError, match="square"):
        stabilis.place(np.ones((2, 3)), B, [-1, -2, -3])
    with pytest.raises(TypeError, match="A must be real"):
        stabilis.place(A * (1 + 1j), B, [-1, -2, -3])
    with pytest.raises(TypeError, match="dtype"):
        stabilis.place(np.array([["a"] * 3] * 3), B, [-1, -2, -3])
    with pytest.raises(ValueError, match="non-finite"):
        stabilis.place(np.array([[np.nan, 0, 0], [0, 1, 0], [0, 0, 1.0]]), B, [-1, -2, -3])
    with pytest.raises(ValueError, match="method"):
        stabilis.place(A, B, [-1, -2, -3], method="bogus")
    with pytest.raises(ValueError, match="conjugat"):
        rng = np.random.default_rng(1)
        stabilis.place(rng.standard_normal((3, 3)), rng.standard_normal((3, 1)), [-1, -2 + 1j, -2 + 1j])


def test_place_uncontrollable_mode_not_requested():
    A = np.diag([1.0, 2.0])
    B = np.array([[1.0], [0.0]])  # the mode at 2 is uncontrollable
    with pytest.raises(stabilis.UncontrollableModeError) as info:
        stabilis.place(A, B, [-1, -3])
    assert np.allclose(info.value.modes, [2.0])


@pytest.mark.parametrize("seed", range(5))
def test_lyap_has_python_control_meaning(seed):
    rng = np.random.default_rng(100 + seed)
    n = 7
    M = rng.standard_normal((n, n))
    A = M - (np.abs(np.linalg.eigvals(M)).max() + 1) * np.eye(n)  # Hurwitz
    G = rng.standard_normal((n, n))
    Q = G @ G.T
    X = stabilis.lyap(A, Q)
    residual = np.linalg.norm(A @ X + X @ A.T + Q) / (2 * np.linalg.norm(A) * np.linalg.norm(X) + np.linalg.norm(Q))
    assert residual < 1e-14
    assert np.allclose(X, X.T, rtol=0, atol=1e-14 * np.linalg.norm(X))
    assert np.linalg.eigvalsh(X).min() > 0


def test_lyap_refuses_unstable_a_and_asymmetric_q():
    with pytest.raises(stabilis.NumericalError) as info:
        stabilis.lyap(np.diag([-1.0, 0.5]), np.eye(2))
    assert info.value.solution.status == "no_solution"
    assert info.value.solution.psi_max == pytest.approx(-1.0)
    with pytest.raises(ValueError, match="symmetric"):
        stabilis.lyap(-np.eye(2), np.array([[1.0, 0.5], [0.0, 1.0]]))


@pytest.mark.parametrize("seed", range(4))
def test_dlyap_has_python_control_meaning(seed):
    rng = np.random.default_rng(300 + seed)
    n = 9 + 20 * seed  # 9 ... 69: Eigen's Schur form below 32, LAPACK's above
    M = rng.standard_normal((n, n))
    A = 0.9 * M / np.abs(np.linalg.eigvals(M)).max()  # spectral radius 0.9
    G = rng.standard_normal((n, n))
    Q = G @ G.T
    X = stabilis.dlyap(A, Q)
    residual = np.linalg.norm(A @ X @ A.T - X + Q) / ((np.linalg.norm(A) ** 2 + 1) * np.linalg.norm(X) + np.linalg.norm(Q))
    assert residual < 1e-14
    assert np.array_equal(X, X.T)
    assert np.linalg.eigvalsh(X).min() > 0


def test_dlyap_against_scipy():
    scipy_linalg = pytest.importorskip("scipy.linalg", reason="scipy is not installed (the suite does not need it)")
    rng = np.random.default_rng(7)
    n = 40
    M = rng.standard_normal((n, n))
    A = 0.95 * M / np.abs(np.linalg.eigvals(M)).max()
    Q = np.eye(n) + 0.1 * (lambda G: G @ G.T)(rng.standard_normal((n, n)))
    X = stabilis.dlyap(A, Q)
    reference = scipy_linalg.solve_discrete_lyapunov(A, Q)
    assert np.linalg.norm(X - reference) / np.linalg.norm(reference) < 1e-10


def test_dlyap_refuses_a_not_schur_stable_and_asymmetric_q():
    with pytest.raises(stabilis.NumericalError) as info:
        stabilis.dlyap(np.diag([0.5, 1.2]), np.eye(2))
    assert info.value.solution.status == "no_solution"
    assert info.value.solution.spectral_radius == pytest.approx(1.2)
    with pytest.raises(ValueError, match="symmetric"):
        stabilis.dlyap(0.5 * np.eye(2), np.array([[1.0, 0.5], [0.0, 1.0]]))
    with pytest.raises(ValueError, match="Q must be 2x2"):
        stabilis.dlyap(0.5 * np.eye(2), np.eye(3))


def test_shifted_lyap_figures_and_no_solution_is_a_value():
    A_C = np.array([[-3.0, 1.0], [0.0, -1.0]])
    S = np.eye(2)
    s = stabilis.shifted_lyap(A_C, S, 0.5)
    assert s.ok and s.status == "ok"
    assert s.psi_max == pytest.approx(2.0)
    R = s.R
    assert np.linalg.norm(A_C.T @ R + R @ A_C + 0.5 * R + S) <= 1e-14 * np.linalg.norm(R)
    assert s.residual < 1e-15 and s.sep > 0 and s.forward_error < 1e-12
    default_s = stabilis.shifted_lyap(A_C, psi=0.5)  # S = I
    assert np.array_equal(default_s.R, R)
    beyond = stabilis.shifted_lyap(A_C, S, 2.5)  # psi above psi_max: no solution, no exception
    assert beyond.status == "no_solution" and not beyond.usable and beyond.R.size == 0
    with pytest.raises(ValueError, match="S must be 2x2"):
        stabilis.shifted_lyap(A_C, np.eye(3), 0.0)


def test_ctrb_and_controllability():
    A = np.array([[0, 1.0], [-2.0, -3.0]])
    B = np.array([[0.0], [1.0]])
    assert np.array_equal(stabilis.ctrb(A, B), np.hstack([B, A @ B]))
    c = stabilis.controllability(A, B)
    assert c and c.kalman.rank == 2 and c.staircase.controllable_dimension == 2
    assert c.pbh.margin > 0.1
    # an uncontrollable pair: the mode at -5 is decoupled from the input
    A2 = np.array([[0, 1.0, 0], [-2.0, -3.0, 0], [0, 0, -5.0]])
    B2 = np.array([[0.0], [1.0], [0.0]])
    c2 = stabilis.controllability(A2, B2)
    assert not c2 and c2.kalman.rank == 2
    assert np.allclose(c2.staircase.uncontrollable_eigenvalues, [-5.0])
    assert c2.pbh.margin == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(stabilis.InputError, match="ControllabilityMatrix"):
        stabilis.ctrb(A, np.ones((3, 1)))


def test_record_is_read_only_and_names_fields():
    c = stabilis.controllability(np.eye(2), np.eye(2))
    with pytest.raises(AttributeError, match="read-only"):
        c.controllable = False
    with pytest.raises(AttributeError, match="fields:"):
        c.no_such_field


def test_obsv_is_the_dual_of_ctrb():
    A = np.array([[0, 1.0], [-2.0, -3.0]])
    C = np.array([[1.0, 0.0]])
    assert np.array_equal(stabilis.obsv(A, C), np.vstack([C, C @ A]))
