"""Problem, design, verify, simulate, tune and export: the same numbers as the CLI on the bundled
problems (round trips), and input errors with the CLI's positions and messages."""
import json
import os

import numpy as np
import pytest

import stabilis
from conftest import cli_json, problem_path, run_cli

STATE_FEEDBACK = ["fuel_cell", "fuel_cell_certified", "manipulator", "fuel_cell_embedded"]


@pytest.fixture(scope="module", params=STATE_FEEDBACK)
def bundled(request, tmp_path_factory):
    """(name, Problem, Python design, the CLI's design.json as a dict)."""
    name = request.param
    problem = stabilis.Problem.load(problem_path(name))
    design = stabilis.design(problem)
    out = tmp_path_factory.mktemp(name)
    run_cli("design", problem_path(name), "-o", str(out))
    with open(out / "design.json") as f:
        cli_document = json.load(f)
    return name, problem, design, cli_document, out / "design.json"


def without_generator(document):
    return {k: v for k, v in document.items() if k != "generator"}


def assert_same_document(ours, theirs, path="", rel=1e-12):
    """Equal, floats to `rel`: the designer's interval enclosures follow GiNaC's term order, which
    differs between processes (ASLR), and move e.g. a no_region design's min_eta_ratio in the last
    bits. Everything that is proven or exact is compared the same way and agrees bit for bit."""
    if isinstance(ours, dict):
        assert set(ours) == set(theirs), path
        for k in ours:
            assert_same_document(ours[k], theirs[k], f"{path}/{k}", rel)
    elif isinstance(ours, list):
        assert len(ours) == len(theirs), path
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_same_document(a, b, f"{path}[{i}]", rel)
    elif isinstance(ours, float) and isinstance(theirs, float):
        assert ours == pytest.approx(theirs, rel=rel, abs=0), path
    else:
        assert ours == theirs, path


def test_check_matches_cli():
    problem = stabilis.Problem.load(problem_path("fuel_cell"))
    report = problem.check()
    cli = cli_json("check", problem_path("fuel_cell"))
    assert report.ok
    assert np.array_equal(report.A, np.array(cli["A"], dtype=float))
    assert np.array_equal(report.B, np.array(cli["B"], dtype=float))
    assert np.array_equal(report.x, np.array(cli["operating_point"]["x"], dtype=float))
    assert report.controllability.controllable == cli["controllability"]["controllable"]
    assert str(report) == run_cli("check", problem_path("fuel_cell"))[1]
    assert problem.states == [s["name"] for s in cli["states"]] if isinstance(cli["states"][0], dict) else cli["states"]


def test_check_gives_the_operating_points_findings_as_keys():
    """Issue 17: the point's declaration, verdict, warnings and the trim's summary have keys of
    their own (before, only inside ``document``)."""
    square = stabilis.Problem.from_yaml(
        "stabilis: 1\nname: square\nstates:\n  - {name: x, bounds: [-10, 10]}\ninputs: [u]\n"
        "dynamics: {x: x^2 - 4 + u}\noperating_point:\n  trim:\n    inputs: [0]\n    guess: {x: 3}\n")
    report = square.check()
    point = report.document["operating_point"]
    assert report.point_kind == "trim"
    assert report.declared_equilibrium is True
    assert report.equilibrium_status == "equilibrium" == point["equilibrium_status"]
    assert report.warnings == point["warnings"]
    trim = report.trim
    assert trim["converged"] and not trim["stable"]
    assert trim["spectral_abscissa"] == pytest.approx(4.0)
    assert trim["multistart_starts"] == 32
    [other] = trim["other_steady_states"]
    assert isinstance(other["x"], np.ndarray) and other["x"] == pytest.approx([-2.0])
    assert other["stable"]

    family = stabilis.Problem.from_yaml("stabilis: 1\nname: lag\nstates: [x]\ninputs: [u]\n"
                                        "dynamics: {x: -x + u}\noperating_point:\n  trim: {guess: {x: 1}}\n")
    report = family.check()
    assert report.trim["free_directions"] == 1
    assert any("not unique" in w for w in report.warnings), report.warnings

    moving = stabilis.Problem.from_yaml("stabilis: 1\nname: drift\nstates: [x]\ninputs: [u]\n"
                                        "dynamics: {x: 1 + u}\noperating_point: {states: [0], inputs: [0]}\n")
    report = moving.check()
    assert report.point_kind == "explicit" and report.trim is None
    assert report.equilibrium_status == "undeclared_non_equilibrium"
    assert not report.ok and report.warnings


def test_design_is_the_cli_document(bundled):
    name, problem, design, cli_document, _ = bundled
    assert_same_document(without_generator(design.document), without_generator(cli_document))
    assert np.array_equal(design.K, np.array(cli_document["controller"]["K"], dtype=float))
    assert design.accepted == cli_document["controller"]["accepted"]
    if "certificate" in cli_document:
        assert design.certified == cli_document["certificate"]["certified"]
        assert design.certificate.status == cli_document["certificate"]["status"]
    if "sampled_certificate" in cli_document:  # a sampled controller (issue 22)
        assert design.sampled_certificate["certified"] == cli_document["sampled_certificate"]["certified"]
        assert design.sampled_certificate["certified"]
    else:
        assert design.sampled_certificate is None
    assert design.x_star.shape == (len(problem.states),)
    assert np.allclose(design.A_C, design.A - design.B @ design.K, rtol=0, atol=1e-12 * np.abs(design.A).max() + 1e-300)


def test_verify_agrees_with_cli(bundled):
    name, problem, design, _, cli_path = bundled
    verdict = stabilis.verify(design, problem)
    cli = cli_json("verify", str(cli_path), "--spec", problem_path(name))
    assert verdict.verdict == cli["verdict"]
    assert [c["name"] for c in verdict.checks] == [c["name"] for c in cli["checks"]]
    assert bool(verdict) == (cli["verdict"] == "VERIFIED")


def test_certified_design_verifies_and_tampering_is_refuted(tmp_path):
    problem = stabilis.Problem.load(problem_path("fuel_cell_certified"))
    design = stabilis.design(problem)
    assert design.certified and stabilis.verify(design, problem).verified
    doc = design.document
    doc["certificate"]["delta_bar"] = doc["certificate"]["delta_bar"] / 10  # claim a smaller nonlinearity
    edited = stabilis.Design.from_json(json.dumps(doc), "edited.json")
    verdict = stabilis.verify(edited, problem)
    assert not verdict.verified and verdict.verdict in ("REFUTED", "NOT PROVEN")


def test_design_load_save_round_trip(bundled, tmp_path):
    name, problem, design, _, cli_path = bundled
    loaded = stabilis.Design.load(str(cli_path))
    with open(cli_path) as f:
        assert loaded.text == f.read()
    design.save(tmp_path / "d.json")
    assert stabilis.Design.load(str(tmp_path / "d.json")).text == design.text


def test_simulate_matches_cli(tmp_path):
    name = "fuel_cell"
    problem = stabilis.Problem.load(problem_path(name))
    design = stabilis.design(problem)
    design.save(tmp_path / "design.json")
    seen = []
    sim = stabilis.simulate(problem, design, seeds=6, progress=lambda label, done, total: seen.append((label, done, total)))
    cli = cli_json("simulate", problem_path(name), "--design", str(tmp_path / "design.json"), "--seeds", "6")
    p = sim.proposed
    n, m = len(problem.states), len(problem.inputs)
    assert p.x.shape == (p.t.size, n) and p.u.shape == (p.t.size, m)
    assert p.t[0] == 0.0
    assert p.rmse == cli["proposed"]["nominal"]["rmse"]
    assert sim.document["proposed"]["monte_carlo"] == cli["proposed"]["monte_carlo"]
    assert sim.baseline is not None and sim.baseline.rmse == cli["baseline"]["nominal"]["rmse"]
    assert len(p.rmse_per_run) == 6
    # RMSE by Rubio 2018 eq. (58) from the recorded trajectory (trapezoid rule: ~grid accuracy)
    e2 = ((p.x - design.x_star) ** 2).sum(axis=1)
    rmse = np.sqrt(np.trapz(e2, p.t) / p.t[-1])
    assert rmse == pytest.approx(p.rmse, rel=2e-2)
    assert seen and seen[-1][1] == seen[-1][2] == 6
    assert {label for label, _, _ in seen} >= {"proposed (Monte Carlo)"}


def test_simulate_refuses_a_design_of_another_spec(tmp_path):
    fc = stabilis.Problem.load(problem_path("fuel_cell"))
    other = stabilis.Problem.from_yaml(fc.text.replace("u3: {x3: 10}", "u3: {x3: 11}"), "edited.yaml")
    design = stabilis.design(fc)
    with pytest.raises(stabilis.InputError, match="another version of the spec"):
        stabilis.simulate(other, design, seeds=1, progress=False)
    # A comment or another start is not another design (the design hash leaves them out).
    commented = stabilis.Problem.from_yaml(fc.text.replace("  x0: 5\n", "  x0: 4\n") + "\n# edited\n", "edited.yaml")
    assert stabilis.simulate(commented, design, seeds=1, progress=False).document["setup"]["x0"] == [4, 4, 4]


def test_simulate_overrides_the_start_and_the_duration():
    fc = stabilis.Problem.load(problem_path("fuel_cell"))
    sim = stabilis.simulate(fc, seeds=1, progress=False, x0=[1.0, 2.0, 3.0], t_final=0.5)
    setup = sim.document["setup"]
    assert setup["x0"] == [1, 2, 3] and setup["t_final"] == 0.5
    assert setup["overridden"] == {"x0": [5, 5, 5], "t_final": 1}
    assert stabilis.simulate(fc, seeds=1, progress=False, x0=2).document["setup"]["x0"] == [2, 2, 2]
    with pytest.raises(ValueError, match="x0 must be 3"):
        stabilis.simulate(fc, seeds=1, progress=False, x0=[1, 2])
    with pytest.raises(ValueError, match="t_final must be"):
        stabilis.simulate(fc, seeds=1, progress=False, t_final=0)


def test_progress_callback_exception_is_raised_after_the_run():
    problem = stabilis.Problem.load(problem_path("fuel_cell"))

    def broken(label, done, total):
        raise KeyError("boom")

    with pytest.raises(RuntimeError, match="progress callback raised"):
        stabilis.simulate(problem, seeds=3, progress=broken)


def test_tune_psi_matches_cli(tmp_path):
    name = "fuel_cell_certified"
    tuned = stabilis.tune(problem_path(name), "psi")
    run_cli("tune", problem_path(name), "--param", "psi", "-o", str(tmp_path))
    with open(tmp_path / "design.json") as f:
        cli = json.load(f)
    assert tuned.document["tuning"] == cli["tuning"]
    assert tuned.document["certificate"] == cli["certificate"]


def test_tune_region_matches_cli(tmp_path):
    name = "cart_pole"
    tuned = stabilis.tune(problem_path(name), "region")
    run_cli("tune", problem_path(name), "--param", "region", "-o", str(tmp_path))
    with open(tmp_path / "design.json") as f:
        cli = json.load(f)
    assert tuned.document["tuning"] == cli["tuning"]
    assert tuned.document["tuning"]["param"] == "region"
    assert tuned.document["certificate"] == cli["certificate"]
    assert cli["certificate"]["certified"]


def test_tune_sample_period_matches_cli(tmp_path):
    name = "fuel_cell_embedded"
    tuned = stabilis.tune_sample_period(problem_path(name), points=4)
    run_cli("tune", problem_path(name), "--param", "sample_period", "--points", "4", "-o", str(tmp_path))
    with open(tmp_path / "sample_period_tuning.json") as f:
        cli = json.load(f)
    assert tuned.largest_sample_period == cli["largest_sample_period"] > 0
    assert [p["status"] for p in cli["curve"]] == ["certified"] * 4
    assert_same_document(without_generator(tuned.as_dict()),
                         without_generator(cli))
    with pytest.raises(ValueError):
        stabilis.tune_sample_period(problem_path(name), points=2)


def test_export_matches_cli_but_the_banner(bundled, tmp_path):
    name, problem, design, _, cli_path = bundled
    for fmt in ("c-header", "cpp-header", "json"):
        ours = stabilis.export(stabilis.Design.load(str(cli_path)), fmt)
        code, theirs, _ = run_cli("export", str(cli_path), "--format", fmt)
        assert code == 0
        strip = lambda text: [l for l in text.splitlines() if "command" not in l]
        assert strip(ours) == strip(theirs)
    with pytest.raises(ValueError, match="format"):
        stabilis.export(design, "fortran")


def test_input_error_has_the_cli_position_and_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    with open(problem_path("fuel_cell")) as f:
        text = f.read()
    bad.write_text(text.replace("states:", "states: [oops\n", 1))
    with pytest.raises(stabilis.InputError) as info:
        stabilis.Problem.load(str(bad))
    e = info.value
    code, _, err = run_cli("check", str(bad))
    assert code == 2
    assert err.strip().endswith(str(e))
    assert e.file == str(bad) and e.line > 0 and e.col > 0
    assert str(e).startswith(f"{bad}:{e.line}:{e.col}: error: ")
    assert e.message and e.message in str(e)
    assert isinstance(e, ValueError)


def test_input_error_from_text_names_the_given_name():
    with pytest.raises(stabilis.InputError) as info:
        stabilis.Problem.from_yaml("name: x\nstates: [\n", "mine.yaml")
    assert info.value.file == "mine.yaml" and info.value.line == 3


def test_later_sections_are_checked_at_load():
    with open(problem_path("fuel_cell")) as f:
        text = f.read()
    assert "controller:" in text
    broken = text.replace("controller:", "controller:\n  no_such_key: 1", 1)
    with pytest.raises(stabilis.InputError, match="no_such_key"):
        stabilis.Problem.from_yaml(broken, "typo.yaml")


def test_negative_verdict_is_a_value():
    # the fuel cell's default design claims no region: NOT CERTIFIED, no exception
    problem = stabilis.Problem.load(problem_path("fuel_cell"))
    design = stabilis.design(problem)
    verdict = stabilis.verify(design, problem)
    assert not verdict.verified and verdict.verdict.startswith("NOT")


def test_homotopy_problem_refuses_state_feedback_calls():
    problem = stabilis.Problem.load(problem_path("fold_scalar"))
    assert problem.is_homotopy
    with pytest.raises(stabilis.InputError, match="homotopy"):
        stabilis.tune(problem, "psi")


def test_records_copy_and_verify_finds_the_spec_beside_the_design(tmp_path):
    import copy
    import shutil
    c = copy.deepcopy(stabilis.controllability(np.eye(2), np.eye(2)))
    assert c.controllable
    # a design whose spec.file no longer exists, with the spec beside it: verify finds it there
    name = "fuel_cell_certified"
    problem = stabilis.Problem.load(problem_path(name))
    design = stabilis.design(problem)
    doc = design.document
    doc["spec"]["file"] = "/nowhere/" + name + ".yaml"
    shutil.copy(problem_path(name), tmp_path / (name + ".yaml"))
    (tmp_path / "design.json").write_text(json.dumps(doc))
    verdict = stabilis.verify(str(tmp_path / "design.json"))
    assert verdict.verified, str(verdict)  # the path is where to look, not part of the claim
