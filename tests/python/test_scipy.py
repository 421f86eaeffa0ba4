"""place and lyap against scipy on random cases, where scipy is present (the package itself does
not need it)."""
import numpy as np
import pytest

import stabilis

scipy_linalg = pytest.importorskip("scipy.linalg", reason="scipy is not installed: the comparisons need it")
scipy_signal = pytest.importorskip("scipy.signal", reason="scipy is not installed: the comparisons need it")


@pytest.mark.parametrize("seed", range(10))
def test_lyap_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    n = 12
    M = rng.standard_normal((n, n))
    A = M - (np.abs(np.linalg.eigvals(M)).max() + 0.5) * np.eye(n)
    G = rng.standard_normal((n, n))
    Q = G @ G.T
    ours = stabilis.lyap(A, Q)
    theirs = scipy_linalg.solve_continuous_lyapunov(A, -Q)
    assert np.linalg.norm(ours - theirs) <= 1e-11 * np.linalg.norm(theirs)


def test_place_matches_scipy_yt():
    """Same poles as scipy's YT; eigenvectors as well conditioned on the whole (both methods
    maximise |det X| from different starts and reach different local optima: over 60 such cases
    the ratio kappa_ours / kappa_scipy had median 1.0002, range [0.78, 1.29])."""
    ratios = []
    for seed in range(20):
        rng = np.random.default_rng(1000 + seed)
        n, m = 8, 3
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        poles = np.array([-1, -2, -3, -4, -1.5 + 1j, -1.5 - 1j, -6 + 2j, -6 - 2j])
        ours = stabilis.place(A, B, poles, method="YT")
        theirs = scipy_signal.place_poles(A, B, poles, method="YT")
        eig_ours = np.sort_complex(np.linalg.eigvals(A - B @ ours.K))
        eig_theirs = np.sort_complex(np.linalg.eigvals(A - B @ theirs.gain_matrix))
        assert np.allclose(eig_ours, eig_theirs, rtol=1e-7, atol=1e-8), seed
        ratios.append(ours.eigenvector_condition / np.linalg.cond(theirs.X))
    ratios = np.array(ratios)
    assert np.exp(np.log(ratios).mean()) <= 1.05, ratios
    assert ratios.max() <= 1.5, ratios
