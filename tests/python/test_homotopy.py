"""Homotopy problems: the outer loop's design, the scenarios' λ(t), u, y as arrays (the same runs
as `stabilis simulate`), alpha tuning and the sampled controller's header."""
import numpy as np
import pytest

import stabilis
from conftest import cli_json, problem_path, run_cli


@pytest.fixture(scope="module")
def fold():
    return stabilis.Problem.load(problem_path("fold_scalar"))


def test_scenarios_match_cli(fold):
    sim = stabilis.simulate(fold)
    cli = cli_json("simulate", problem_path("fold_scalar"))
    assert set(sim.scenarios) == set(cli["scenarios"])
    for name, run in sim.scenarios.items():
        assert run.document.as_dict() == cli["scenarios"][name]
        k = run.t.size
        assert k > 1 and run.lambda_.shape == (k,)
        assert run.x.shape[0] == k and run.u.shape[0] == k and run.y.shape[0] == k
        assert np.all(np.diff(run.t) > 0)
        if run.arrived:
            assert run.lambda_.max() == pytest.approx(1.0, abs=1e-9)
            assert run.lambda_[0] < 1.0


def test_homotopy_design_verifies(fold):
    design = stabilis.design(fold)
    assert design.is_homotopy
    assert stabilis.verify(design, fold).verified
    with pytest.raises(ValueError, match="homotopy design has no"):
        design.K


def test_export_homotopy_header(fold):
    header = stabilis.export(fold, "cpp-header")
    code, cli, _ = run_cli("export", problem_path("fold_scalar"), "--format", "cpp-header")
    strip = lambda text: [l for l in text.splitlines() if "command" not in l]
    assert code == 0 and strip(header) == strip(cli)
    with pytest.raises(ValueError, match="cpp-header"):
        stabilis.export(fold, "json")


def test_tune_alpha(fold):
    doc = stabilis.tune_alpha(fold, points=5)
    cli = cli_json("tune", problem_path("fold_scalar"), "--param", "alpha", "--alpha-points", "5")
    assert doc.tuning.as_dict() == cli["tuning"]
