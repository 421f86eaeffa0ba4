"""Stabilis: design state-feedback controllers for nonlinear plants and prove them stable.

The package binds the same library the ``stabilis`` command line runs, so a design made here
verifies, simulates and exports exactly like one made by ``stabilis design``.

Matrix level (python-control / scipy conventions)::

    K = stabilis.place(A, B, [-1, -2, -3 + 4j, -3 - 4j]).K      # u = -K x
    X = stabilis.lyap(A, Q)                                   # A X + X A^T + Q = 0
    sol = stabilis.shifted_lyap(A_C, S, psi)                  # A_C^T R + R A_C + psi R = -S

Pipeline (a plant spec in YAML)::

    problem = stabilis.Problem.load("problems/fuel_cell.yaml")
    design = stabilis.design(problem)
    verdict = stabilis.verify(design, problem)
    sim = stabilis.simulate(problem, design)

Errors: bad input raises :class:`InputError` (a ValueError) with ``file``, ``line``, ``col`` and
the CLI's message; wrong dtypes raise TypeError and wrong shapes ValueError. A negative verdict
(uncontrollable, not certified, refuted) is a value, never an exception.

Threads: every pipeline call releases the GIL, and pipeline calls run one at a time (the symbolic
engine is not thread-safe); place, lyap, shifted_lyap and controllability run concurrently.
"""

import os as _os
import sys as _sys

import numpy as _np

from ._stabilis import (  # noqa: F401  (re-exported)
    Design,
    InputError,
    LyapunovSolution,
    PlacementResult,
    Problem,
    UncontrollableModeError,
    __version__,
    ctrb,
    place,
    shifted_lyap,
)
from . import _stabilis

__all__ = [
    "InputError", "UncontrollableModeError", "NumericalError",
    "place", "lyap", "dlyap", "shifted_lyap", "ctrb", "obsv", "controllability",
    "Problem", "CheckReport", "Design", "Verification", "Simulation", "HomotopySimulation",
    "design", "verify", "simulate", "tune", "tune_alpha", "tune_sample_period", "export",
]


class NumericalError(_np.linalg.LinAlgError):
    """The equation has no (accurate) solution; ``solution`` holds the solver's full answer."""

    def __init__(self, message, solution=None):
        super().__init__(message)
        self.solution = solution


class Record:
    """Read-only attribute view of a result (nested dicts become Records); ``as_dict()`` gives
    the plain data."""

    def __init__(self, data):
        object.__setattr__(self, "_data", dict(data))

    def __getattr__(self, name):
        if name.startswith("__") or name == "_data":  # copy/pickle probe before __init__ ran
            raise AttributeError(name)
        try:
            value = self._data[name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r} "
                                 f"(fields: {', '.join(sorted(self._data))})") from None
        return Record(value) if isinstance(value, dict) else value

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, key):
        return self._data[key]

    def __contains__(self, key):
        return key in self._data

    def __dir__(self):
        return sorted(set(self._data) | set(type(self).__dict__))

    def keys(self):
        return self._data.keys()

    def as_dict(self):
        return dict(self._data)

    def __repr__(self):
        fields = ", ".join(f"{k}={_short(v)}" for k, v in self._data.items())
        return f"{type(self).__name__}({fields})"


def _short(value):
    if isinstance(value, _np.ndarray):
        return f"array{value.shape}"
    if isinstance(value, (dict, list)) and len(value) > 3:
        return f"{type(value).__name__}[{len(value)}]"
    return repr(value)


# --- matrix level ---------------------------------------------------------------------------

def lyap(A, Q):
    """X with A X + X A^T + Q = 0 (python-control's ``lyap(A, Q)``; scipy's
    ``solve_continuous_lyapunov(A, -Q)``).

    Solved as Stabilis's equation with A_C = A^T and psi = 0 (see :func:`shifted_lyap` for the
    accuracy figures). Differs from python-control: A must be Hurwitz (every Re eig < 0, the
    case where X is the Gramian-like positive definite solution for Q > 0); otherwise
    :class:`NumericalError` is raised, as it is when the solution is not accurate to 1e-8.
    Q must be symmetric to rounding.
    """
    solution = _stabilis._lyap(A, Q)
    if not solution.usable:
        raise NumericalError(f"lyap: {solution.status}: {solution.message}", solution)
    return solution.R


def dlyap(A, Q):
    """X with A X A^T - X + Q = 0 (python-control's ``dlyap(A, Q)``; scipy's
    ``solve_discrete_lyapunov(A, Q)``).

    Solved by the shifted Stein solver of the sampled certificate (Bartels-Stewart on the real
    Schur form, recursive blocked triangular solve, refinement when needed) with Phi = A^T and no
    shift. Differs from python-control: A must be Schur stable (spectral radius < 1, the case of
    a positive definite X for Q > 0); otherwise :class:`NumericalError` is raised (with the
    spectral radius in ``solution``), as it is when the residual check fails. Q must be symmetric
    to rounding.
    """
    solution = Record(_stabilis._dlyap(A, Q))
    if solution.status != "ok":
        raise NumericalError(f"dlyap: {solution.status}: {solution.message}", solution)
    return solution.X


def obsv(A, C):
    """The observability matrix [C; CA; ...; CA^(n-1)] (python-control's obsv), by duality:
    ctrb(A^T, C^T)^T."""
    A = _np.asarray(A)
    C = _np.atleast_2d(_np.asarray(C))
    return ctrb(A.T, C.T).T


class Controllability(Record):
    """Controllability of (A, B) three ways: Kalman rank (``kalman``), orthogonal staircase
    (``staircase``: controllable dimension, block sizes, controllability indices, uncontrollable
    eigenvalues) and the PBH margin (``pbh``), with the distance to uncontrollability."""

    def __bool__(self):
        return bool(self.controllable)


def controllability(A, B):
    """The Kalman, staircase and PBH report of (A, B) (see :class:`Controllability`)."""
    return Controllability(_stabilis._controllability(A, B))


# --- pipeline ---------------------------------------------------------------------------------

class CheckReport(Record):
    """``stabilis check``: operating point ``x``, ``u`` (and ``residual``), the exact
    linearization ``A``, ``B`` evaluated in double, the eigenvalues of A and ``controllability``;
    the point's findings: ``point_kind`` ("explicit" or "trim"), ``declared_equilibrium`` (the
    spec's ``operating_point.equilibrium``), ``equilibrium_status`` ("equilibrium",
    "declared_non_equilibrium", "undeclared_non_equilibrium", "declared_but_equilibrium"),
    ``warnings`` (the WARNING and note lines ``check`` prints about the point) and ``trim`` (None
    for an explicit point; else its summary: converged, method, free_directions, stable,
    spectral_abscissa, multistart_starts and other_steady_states, each with numpy ``x``, ``u``
    and its stability); ``document`` is ``check --json``'s document and ``str()`` the text
    ``check`` prints."""

    def __getattr__(self, name):
        if name == "controllability":
            return Controllability(self._data["controllability"])
        return super().__getattr__(name)

    def __str__(self):
        return self._data["text"]


def _check(self):
    """Operating point (explicit or trim), exact linearization and controllability
    (``stabilis check``). Returns a :class:`CheckReport`; ``.ok`` is False for an uncontrollable
    plant, a failed trim, or a point that is not an equilibrium although the spec does not say
    ``operating_point.equilibrium: false``."""
    return CheckReport(self._check())


Problem.check = _check


def _as_problem(problem):
    if isinstance(problem, Problem):
        return problem
    if isinstance(problem, (str, _os.PathLike)):
        return Problem.load(_os.fspath(problem))
    raise TypeError(f"expected a stabilis.Problem or a spec path, got {type(problem).__name__}")


def design(problem, psi=None, allow_approximate=False, certificate=True):
    """Gains from the spec's controller section and the certificate (``stabilis design``).

    ``psi`` overrides the spec's ``certificate.psi``. The certificate is ``certified`` only when
    the independent verifier proves the very design.json returned (``Design.text``). For a
    homotopy problem, the outer loop's design and certificate.
    """
    problem = _as_problem(problem)
    return _stabilis._design(problem, 0.0 if psi is None else float(psi), bool(allow_approximate), bool(certificate))


def _design_certificate(self):
    """The certificate section as a Record (None without one)."""
    section = self._certificate_section
    return None if section is None else Record(section)


Design.certificate = property(_design_certificate)


def _design_save(self, path):
    """Writes design.json (the same bytes ``stabilis design -o`` writes)."""
    with open(path, "w", encoding="utf-8") as out:
        out.write(self.text)


Design.save = _design_save
Design.__repr__ = lambda self: (f"<stabilis.Design {self.name}: accepted={self.accepted}, "
                                f"certified={self.certified}>") if not self.is_homotopy else \
    f"<stabilis.Design {self.name} (homotopy)>"


class Verification(Record):
    """``stabilis verify``: ``verdict`` ('VERIFIED', 'REFUTED', 'NOT PROVEN', 'NOT CERTIFIED'),
    ``verified``, ``method``, ``checks`` (each {name, outcome, stage, fields, detail}) and, when
    verified, the proven bounds."""

    @property
    def verified(self):
        return self._data.get("verdict") == "VERIFIED"

    def __bool__(self):
        return self.verified

    def __str__(self):
        lines = [f"{self._data.get('verdict')} ({self._data.get('method')})"]
        for check in self._data.get("checks", []):
            lines.append(f"  {check.get('outcome', ''):<10} {check.get('name', '')}: {check.get('detail', '')}")
        return "\n".join(lines)


def verify(design, problem=None, method="auto"):
    """Re-checks a design against its spec with the independent verifier, which takes nothing
    from the design but the claim and K (``stabilis verify``). ``problem`` defaults to the spec
    the design names. ``method``: 'auto', 'exact' or 'rigorous'. Returns a
    :class:`Verification`; a refuted design is a value, not an exception."""
    if isinstance(design, (str, _os.PathLike)):
        design = Design.load(_os.fspath(design))
    if problem is None:
        spec = design.document["spec"]["file"]
        beside = _os.path.join(_os.path.dirname(design.name), _os.path.basename(spec))
        if not _os.path.exists(spec) and _os.path.exists(beside):
            spec = beside  # as `stabilis verify`: the spec file of that name beside the design
        problem = Problem.load(spec)
    return Verification(_stabilis._verify(design, _as_problem(problem), method))


class Simulation(Record):
    """``stabilis simulate``: ``proposed`` and ``baseline`` (None without one), each with arrays
    ``t`` (samples), ``x`` (samples × n), ``u`` (samples × m), the ``rmse`` of the recorded run and
    its ``metrics`` (settling time, overshoot, max |u|, the certificate's claim along the run),
    ``noise_free`` (the same without disturbances) and ``rmse_per_run`` of the Monte Carlo;
    ``document`` is simulation.json (metrics, Monte Carlo statistics, certificate checks)."""

    def __getattr__(self, name):
        if name in ("proposed", "baseline"):
            value = self._data[name]
            return None if value is None else _Run(value)
        return super().__getattr__(name)


class _Run(Record):
    def __getattr__(self, name):
        if name == "noise_free":
            return _Run(self._data[name])
        return super().__getattr__(name)


class HomotopySimulation(Record):
    """The scenarios of a homotopy spec: ``scenarios[name]`` with arrays ``t``, ``lambda_``
    (the homotopy parameter λ(t)), ``x``, ``u``, ``y``, and ``arrived``/``ok``; ``document`` is
    simulation.json."""

    def __getattr__(self, name):
        if name == "scenarios":
            return {k: Record(v) for k, v in self._data["scenarios"].items()}
        return super().__getattr__(name)


def _terminal_progress():
    """A progress bar on stderr when it is a terminal or a notebook; None otherwise."""
    stream = _sys.stderr
    in_notebook = "ipykernel" in _sys.modules
    if not in_notebook and not (hasattr(stream, "isatty") and stream.isatty()):
        return None

    def show(label, done, total):
        width = 30
        filled = int(width * done / max(total, 1))
        stream.write(f"\r{label}: [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done >= total:
            stream.write("\n")
        stream.flush()

    return show


def simulate(problem, design=None, seeds=None, progress=None, x0=None, t_final=None):
    """Simulates the closed loop (``stabilis simulate``).

    State feedback: the designed controller (the embedded runtime's own code; ``design``
    defaults to designing from the spec now) and the spec's sliding-mode baseline, a recorded
    run at the spec's seed, a noise-free run and a Monte Carlo over ``seeds`` runs (default: the
    spec's ``monte_carlo``; a spec with no disturbance runs once, since every seed would give the
    same run). Returns a :class:`Simulation`.

    Homotopy problem: every scenario of the spec; returns a :class:`HomotopySimulation`.

    ``progress``: a callable ``(label, done, total)``, False for none, or None for a bar on a
    terminal or in a notebook.

    ``x0`` (one value per state, or one for every state) and ``t_final`` (> 0) replace the spec's
    ``simulation.x0`` and ``.t_final`` for this run (``stabilis simulate --x0 --t-final``); the
    design stays the spec's, and ``document["setup"]["overridden"]`` holds the values replaced.
    """
    problem = _as_problem(problem)
    if problem.is_homotopy:
        if design is not None or seeds is not None or x0 is not None or t_final is not None:
            raise ValueError("simulate(): a homotopy problem's runs, starts, noise and seeds are its spec's scenarios")
        return HomotopySimulation(_stabilis._simulate_homotopy(problem))
    if isinstance(design, (str, _os.PathLike)):
        design = Design.load(_os.fspath(design))
    if seeds is not None and (int(seeds) != seeds or seeds < 1):
        raise ValueError(f"seeds must be a positive integer, got {seeds!r}")
    if x0 is not None:
        x0 = _np.asarray(x0, dtype=float).ravel()
        n = len(problem.states)
        if x0.size == 1:
            x0 = _np.full(n, x0[0])
        if x0.size != n or not _np.all(_np.isfinite(x0)):
            raise ValueError(f"x0 must be {n} finite values (one per state) or one, got {x0.size}")
        x0 = [float(v) for v in x0]
    if t_final is not None and not (_np.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be a finite number > 0, got {t_final!r}")
    callback = _terminal_progress() if progress is None else (progress or None)
    return Simulation(_stabilis._simulate(problem, design, 0 if seeds is None else int(seeds), callback,
                                          x0, None if t_final is None else float(t_final)))


def tune(problem, param="psi", objective="min_eps"):
    """Optimises one design parameter and certifies the result (``stabilis tune``).

    ``param='psi'``: psi in (0, psi_max) minimising the certified epsilon (``objective=
    'min_eps'``) or maximising the certified region (``'max_region'``); ``param='region'``: psi
    and the certificate's shape together for the largest certified ball (the shape search of
    ``certificate.S: optimize`` at each psi; ``objective`` is not used); ``param='eigenvalues'``:
    the structured gains picked by NLopt. Returns a :class:`Design` whose document has a
    ``tuning`` section (with the objective's curve against psi)."""
    return _stabilis._tune(_as_problem(problem), param, objective)


def tune_alpha(problem, alpha_min=None, alpha_max=None, points=13):
    """The homotopy speed alpha minimising the time lambda needs to reach 1 subject to
    max |u_i| <= u_max_i (``stabilis tune --param alpha``); returns alpha_tuning.json as a
    Record (``tuning.curve``, ``tuning.alpha_best``)."""
    return Record(_stabilis._tune_alpha(_as_problem(problem), alpha_min or 0.0, alpha_max or 0.0, int(points)))


def tune_sample_period(problem, points=16):
    """The sampled (zero-order-hold) certificate against the sample period (``stabilis tune
    --param sample_period``): the largest certified Ts by bisection and the curve of region radius,
    ultimate radius at the samples and box between samples at ``points`` periods up to it; returns
    sample_period_tuning.json as a Record (``largest_sample_period``, ``curve``). The figures at each
    Ts are the designer's; ``verify`` proves a design at the spec's Ts."""
    return Record(_stabilis._tune_sample_period(_as_problem(problem), int(points)))


def export(design, format="c-header", sample_period=None):
    """The text ``stabilis export`` writes: for a :class:`Design`, ``format`` 'c-header',
    'cpp-header' or 'json' for the embedded runtime; for a homotopy :class:`Problem`, the
    sampled controller's C++ header (``sample_period`` defaults to the spec's)."""
    if isinstance(design, Problem):
        if format != "cpp-header":
            raise ValueError("a homotopy problem exports only as format='cpp-header'")
        return _stabilis._export_homotopy(design, sample_period or 0.0)
    if sample_period is not None:
        raise ValueError("sample_period applies to a homotopy problem's export only")
    return _stabilis._export(design, format)
