"""Passivity of linear models (:class:`LinearModel`) with as many inputs as outputs (a power port: force in,
velocity out, so that ``u . y`` is the power that flows in).

Both first drop the modes on the stability boundary that the port neither excites nor sees (the
redundant arm's self-motion; :meth:`LinearModel.without_hidden_boundary_modes`), so P is for the rest.
Two independent tests:

- :func:`frequency_test`: a stable model is passive iff the Hermitian part ``He G = (G + G^H) / 2`` is
  positive semidefinite at every frequency (positive realness). It is evaluated on a logarithmic grid up to
  the Nyquist frequency (discrete) or far above the fastest pole (continuous, plus the limit ``D + D^T`` at
  infinity); the smallest eigenvalue is refined around the grid's minimum by a bounded scalar search, and
  every band where it is below ``-tolerance`` (``tolerance = 1e-8 max |G|``, above the linearisation's
  error) is found, its edges refined by root finding. ``onset_rad_per_s`` is the lowest frequency where
  passivity is lost.
- :func:`kyp_certificate`: the KYP (positive-real) lemma as an LMI, solved with Drake's MathematicalProgram
  (Clarabel, else SCS): find ``P = P^T > 0`` with, continuous,
  ``[[A^T P + P A, P B - C^T], [B^T P - C, -(D + D^T)]] <= 0``, or, discrete,
  ``[[A^T P A - P, A^T P B - C^T], [B^T P A - C, B^T P B - (D + D^T)]] <= 0``. Then
  ``V(x) = x^T P x / 2`` is a storage function: ``V(x(t)) - V(x(0)) <= integral of u . y`` (continuous;
  ``V(x[k]) - V(x[0]) <= sum of u[i] . y[i]`` over the steps, discrete: the LMI's quadratic form is
  ``V(x+) - V(x) - u . y`` twice over). Without feedthrough (continuous, D = 0) the
  LMI holds iff ``P B = C^T`` and ``A^T P + P A <= 0``, which is how it is posed then (a linear equality
  instead of an LMI block with no strictly feasible point).

A solver's answer is never taken on its word (SCS can report success far from feasible). A returned
P is a certificate only if :func:`verify_certificate` holds: P finite and strictly positive definite
(condition number below ``1e12``), and the KYP matrix in the coordinates where the storage is ``|x|^2 / 2``
(``x~ = P^(1/2) x``) has no eigenvalue above ``1e-8`` times the largest norm of its blocks. That test does
not change with the state's coordinates or the ports' scale, and a positive eigenvalue there is a rate at
which the storage could grow without supply (continuous, in 1/s per unit of ``|A~|``), so a slightly
unstable or slightly active model cannot pass it. The LMI is posed as "minimize t with KYP(P) <= t I",
which always has a strictly feasible point (a storage matrix on the cone's boundary, as a lossless
direction has, defeats interior-point solvers on the plain LMI), on a balanced minimal realization first
and the diagonally balanced model second.

:func:`passivity_report` runs both. Its ``verdict`` is "passive" only when both say so, "not passive" when
both refute it, and "undecided" (with both figures in ``summary()``) when they disagree.
"""

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize
from pydrake.solvers import ClarabelSolver, MathematicalProgram, ScsSolver, SolverOptions

from vg_drake.analysis.linearize import LinearModel, MarginalModelError

CERTIFICATE_TOLERANCE = 1e-8
CONDITION_LIMIT = 1e12
VERDICTS = ("passive", "not passive", "undecided")


@dataclass(frozen=True)
class FrequencyResult:
    """The smallest eigenvalue of He G over frequency and where it occurs [rad/s] (inf: at infinity); the
    bands ``(low, high)`` [rad/s] where it is below ``-tolerance`` (``high`` inf: up to infinity; discrete:
    up to the Nyquist frequency); whether the model is stable (an unstable model is not passive); and
    ``max_gain``, max |G| over the grid, which the tolerance is relative to."""

    min_eigenvalue: float
    omega_rad_per_s: float
    stable: bool
    tolerance: float
    bands: tuple[tuple[float, float], ...] = ()
    max_gain: float = 1.0

    @property
    def relative_min_eigenvalue(self) -> float:
        """The smallest eigenvalue of He G divided by max |G| over the grid."""
        return self.min_eigenvalue / self.max_gain

    @property
    def passive(self) -> bool:
        return self.stable and self.min_eigenvalue >= -self.tolerance

    @property
    def onset_rad_per_s(self) -> float | None:
        """The lowest frequency where He G < 0 (None where it never is)."""
        return self.bands[0][0] if self.bands else None

    def bands_text(self) -> str:
        """The bands in Hz, e.g. "77.1-347 Hz, above 2000 Hz"."""
        parts = []
        for low, high in self.bands:
            lo, hi = low / (2 * math.pi), high / (2 * math.pi)
            parts.append(f"above {lo:.4g} Hz" if math.isinf(hi) else f"{lo:.4g}-{hi:.4g} Hz")
        return ", ".join(parts) if parts else "none"


@dataclass(frozen=True)
class KypResult:
    """The storage matrix P (storage ``x^T P x / 2`` in the state coordinates of the model with its hidden
    boundary modes removed) if a verified one was found, else None; ``residual`` is the largest eigenvalue
    of the normalized KYP matrix at the solver's last P (see :func:`verify_certificate`; nan: no P)."""

    P: np.ndarray | None
    solver: str
    status: str
    residual: float = math.nan

    @property
    def passive(self) -> bool:
        return self.P is not None


@dataclass(frozen=True)
class PassivityReport:
    """Both tests and their joint verdict (see the module doc)."""

    frequency: FrequencyResult
    kyp: KypResult

    @property
    def tests_agree(self) -> bool:
        return self.frequency.passive == self.kyp.passive

    @property
    def verdict(self) -> str:
        if not self.tests_agree:
            return "undecided"
        return "passive" if self.kyp.passive else "not passive"

    @property
    def passive(self) -> bool:
        return self.verdict == "passive"

    def summary(self) -> str:
        frequency = self.frequency
        where = frequency.omega_rad_per_s
        at = "at infinity" if math.isinf(where) else f"at {where / (2 * math.pi):.4g} Hz"
        minimum = f"min eig He G = {frequency.min_eigenvalue:.3g} {at}"
        certificate = (
            f"storage matrix verified ({self.kyp.solver})"
            if self.kyp.passive
            else f"no storage matrix ({self.kyp.solver}: {self.kyp.status})"
        )
        if self.verdict == "passive":
            return f"passive ({certificate}; {minimum})"
        unstable = "unstable; " if not frequency.stable else ""
        bands = f"He G < 0 in {frequency.bands_text()}" if frequency.bands else "He G >= 0"
        return f"{self.verdict}: {unstable}{bands}; {minimum}; {certificate}"


def _check_square(model: LinearModel) -> None:
    if model.B.shape[1] != model.C.shape[0]:
        raise ValueError(
            f"passivity needs as many inputs as outputs (a power port), got {model.B.shape[1]} inputs and "
            f"{model.C.shape[0]} outputs"
        )


def _without_hidden_modes(model: LinearModel) -> LinearModel:
    """The model without its hidden boundary modes; where a boundary mode is excited and seen, the model
    as it is (its stability margin then decides: a mode growing by less than the band is still unstable)."""
    try:
        return model.without_hidden_boundary_modes()
    except MarginalModelError:
        return model


def _min_hermitian_eigenvalue(model: LinearModel, omega: np.ndarray) -> np.ndarray:
    G = model.frequency_response(omega)
    H = 0.5 * (G + np.conj(np.transpose(G, (0, 2, 1))))
    return np.linalg.eigvalsh(H)[:, 0]


def _negative_bands(model, omega, values, tolerance, top) -> list[tuple[float, float]]:
    """The intervals of the grid where ``values < -tolerance``, each edge refined to where the smallest
    eigenvalue crosses ``-tolerance`` between its two grid neighbours."""

    def crossing(a: float, b: float) -> float:
        return scipy.optimize.brentq(
            lambda w: float(_min_hermitian_eigenvalue(model, np.array([w]))[0]) + tolerance,
            a,
            b,
            xtol=1e-12 * max(b, 1.0),
        )

    negative = values < -tolerance
    bands = []
    k, n = 0, len(omega)
    while k < n:
        if not negative[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and negative[j + 1]:
            j += 1
        low = 0.0 if k == 0 else crossing(omega[k - 1], omega[k])
        high = top if j == n - 1 else crossing(omega[j], omega[j + 1])
        bands.append((float(low), float(high)))
        k = j + 1
    return bands


def frequency_test(
    model: LinearModel, *, points: int = 4000, relative_tolerance: float = 1e-8
) -> FrequencyResult:
    """The positive-real test on a grid (see the module doc). ``tolerance`` is relative to max |G|."""
    _check_square(model)
    model = _without_hidden_modes(model)
    stable = model.stability_margin() < 0 if model.A.size else True
    if model.continuous:
        magnitudes = np.abs(model.poles()) if model.A.size else np.ones(1)
        fastest, slowest = max(float(magnitudes.max()), 1e-3), max(float(magnitudes.min()), 1e-12)
        low, high = min(slowest, 1.0) * 1e-3, max(fastest, 1.0) * 1e3
    else:
        nyquist = math.pi / model.time_step
        low, high = nyquist * 1e-7, nyquist
    omega = np.concatenate([[0.0], np.logspace(math.log10(low), math.log10(high), points)])
    values = _min_hermitian_eigenvalue(model, omega)
    scale = float(np.max(np.abs(model.frequency_response(omega[:: max(1, points // 200)])))) or 1.0
    tolerance = relative_tolerance * scale
    k = int(np.argmin(values))
    best_value, best_omega = float(values[k]), float(omega[k])
    # Refine between the grid neighbours of the minimum.
    lo, hi = omega[max(k - 1, 0)], omega[min(k + 1, len(omega) - 1)]
    if hi > lo:
        refined = scipy.optimize.minimize_scalar(
            lambda w: float(_min_hermitian_eigenvalue(model, np.array([w]))[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-9 * max(hi, 1.0)},
        )
        if refined.fun < best_value:
            best_value, best_omega = float(refined.fun), float(refined.x)
    at_infinity = math.nan
    if model.continuous:
        at_infinity = float(np.linalg.eigvalsh(0.5 * (model.D + model.D.T))[0]) if model.D.size else 0.0
        if at_infinity < best_value:
            best_value, best_omega = at_infinity, math.inf
    top = math.inf if model.continuous else float(omega[-1])
    bands = _negative_bands(model, omega, values, tolerance, top)
    if best_value < -tolerance and not any(a <= best_omega <= b for a, b in bands):
        # A band narrower than the grid's spacing: only the refined minimum fell inside it.
        inside = lambda w: float(_min_hermitian_eigenvalue(model, np.array([w]))[0]) + tolerance  # noqa: E731
        low_edge = scipy.optimize.brentq(inside, lo, best_omega) if inside(lo) > 0 else lo
        high_edge = scipy.optimize.brentq(inside, best_omega, hi) if inside(hi) > 0 else hi
        bands = sorted([*bands, (float(low_edge), float(high_edge))])
    return FrequencyResult(best_value, best_omega, bool(stable), tolerance, tuple(bands), scale)


def _port_scaled(model: LinearModel, A, B, C) -> LinearModel:
    """The realization (A, B, C, model.D) with its ports scaled by a common factor (which does not change
    passivity), so that the solvers' tolerances are relative."""
    port = max(np.linalg.norm(B), np.linalg.norm(C), np.linalg.norm(model.D), 1e-12)
    return LinearModel(A, B / math.sqrt(port), C / math.sqrt(port), model.D / port, model.time_step)


def _realizations(model: LinearModel) -> list[tuple[LinearModel, np.ndarray]]:
    """The realizations the LMI is tried on, each with the map ``x_r = T x`` from the model's state:
    a balanced minimal one (square-root balancing of the Gramians, keeping the Hankel singular values above
    ``1e-12`` of the largest: dropping the rest changes G by at most twice their sum; stable models only),
    then the model's own state diagonally balanced (T square)."""
    A, B, C = model.A, model.B, model.C
    _, (scaling, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    diagonal = (_port_scaled(model, A * scaling / scaling[:, None], B / scaling[:, None], C * scaling),)
    diagonal += (np.diag(1.0 / scaling),)
    if model.stability_margin() >= 0:
        return [diagonal]
    try:
        lyapunov = (
            scipy.linalg.solve_continuous_lyapunov
            if model.continuous
            else lambda a, q: scipy.linalg.solve_discrete_lyapunov(a, -q)
        )
        Lc, Lo = _psd_root(lyapunov(A, -B @ B.T)), _psd_root(lyapunov(A.T, -C.T @ C))
        U, sigma, Vt = np.linalg.svd(Lo.T @ Lc)
    except (np.linalg.LinAlgError, ValueError):
        return [diagonal]
    keep = sigma > 1e-12 * sigma[0] if sigma.size and np.all(np.isfinite(sigma)) else np.zeros(0, bool)
    if not keep.any():
        return [diagonal]
    root = np.sqrt(sigma[keep])
    T = (U[:, keep] / root).T @ Lo.T  # x_b = T x
    T_back = Lc @ Vt[keep].T / root  # x = T_back x_b
    return [(_port_scaled(model, T @ A @ T_back, T @ B, C @ T_back), T), diagonal]


def _psd_root(W: np.ndarray) -> np.ndarray:
    """L with L L^T = W for a symmetric positive semidefinite W (negative rounding clipped)."""
    eigenvalues, vectors = np.linalg.eigh(0.5 * (W + W.T))
    return vectors * np.sqrt(np.clip(eigenvalues, 0.0, None))


def _kyp_matrix(model: LinearModel, P: np.ndarray) -> np.ndarray:
    A, B, C, D = model.A, model.B, model.C, model.D
    if model.continuous:
        return np.block([[A.T @ P + P @ A, P @ B - C.T], [B.T @ P - C, -(D + D.T)]])
    return np.block([[A.T @ P @ A - P, A.T @ P @ B - C.T], [B.T @ P @ A - C, B.T @ P @ B - (D + D.T)]])


def certificate_residual(model: LinearModel, P: np.ndarray) -> float:
    """The largest eigenvalue of the KYP matrix at P in the coordinates where P is the identity, divided by
    the largest norm of that matrix's blocks there (scale- and coordinate-invariant; <= 0 exactly when P is
    a storage matrix); inf where P is not finite, not symmetric positive definite or worse conditioned than
    ``CONDITION_LIMIT``."""
    P = np.asarray(P, dtype=float)
    if not np.all(np.isfinite(P)):
        return math.inf
    P = 0.5 * (P + P.T)
    eigenvalues, vectors = np.linalg.eigh(P)
    if eigenvalues[0] <= 0 or eigenvalues[-1] > CONDITION_LIMIT * eigenvalues[0]:
        return math.inf
    root = vectors @ np.diag(np.sqrt(eigenvalues)) @ vectors.T
    root_inv = vectors @ np.diag(1.0 / np.sqrt(eigenvalues)) @ vectors.T
    normalized = LinearModel(
        root @ model.A @ root_inv, root @ model.B, model.C @ root_inv, model.D, model.time_step
    )
    n = model.A.shape[0]
    K = _kyp_matrix(normalized, np.eye(n))
    blocks = (K[:n, :n], K[:n, n:], K[n:, n:], normalized.A, normalized.B, normalized.C)
    size = max(max(np.linalg.norm(block, 2) for block in blocks if block.size), 1e-300)
    return float(np.linalg.eigvalsh(0.5 * (K + K.T))[-1] / size)


def verify_certificate(model: LinearModel, P: np.ndarray, tolerance: float = CERTIFICATE_TOLERANCE) -> bool:
    """Whether P is a storage matrix of ``model``: :func:`certificate_residual` at most ``tolerance``."""
    return certificate_residual(model, P) <= tolerance


def _kyp_program(scaled: LinearModel) -> tuple[MathematicalProgram, np.ndarray, np.ndarray]:
    """The KYP LMI of the module doc in the scaled model's coordinates, posed so that it always has a
    strictly feasible point: minimize t subject to KYP(P) <= t I (without feedthrough, continuous:
    P B = C^T and A^T P + P A <= t I), P >= 1e-9 I, trace P <= 1e6 n and t >= -1. The model is passive iff
    the optimum is t <= 0; a storage matrix on the boundary of the cone (a lossless direction, as the
    mass-spring's) is then found at t near 0, which the plain LMI, with no interior, makes interior-point
    solvers fail on."""
    A, B, C, D = scaled.A, scaled.B, scaled.C, scaled.D
    n = B.shape[0]
    prog = MathematicalProgram()
    P = prog.NewSymmetricContinuousVariables(n, "P")
    t = prog.NewContinuousVariables(1, "t")
    feedthrough = D + D.T
    # NumPy flags 'invalid value' on object arrays of symbolic expressions (its float checks do not apply).
    with np.errstate(invalid="ignore"):
        prog.AddPositiveSemidefiniteConstraint(P - 1e-9 * np.eye(n))
        # A bounded P keeps the problem away from the unbounded directions of a marginal model.
        prog.AddLinearConstraint(np.trace(P) <= 1e6 * n)
        prog.AddBoundingBoxConstraint(-1.0, np.inf, t)
        if scaled.continuous and np.abs(feedthrough).max() <= 1e-12:
            # No feedthrough: the LMI's lower-right block is zero, so it holds iff P B = C^T and
            # A^T P + P A <= 0.
            PB = P @ B
            for i in range(B.shape[0]):
                for j in range(B.shape[1]):
                    prog.AddLinearEqualityConstraint(PB[i, j] == C.T[i, j])
            prog.AddPositiveSemidefiniteConstraint(t[0] * np.eye(n) - (A.T @ P + P @ A))
        else:
            if scaled.continuous:
                top_left, top_right, bottom_right = A.T @ P + P @ A, P @ B - C.T, -feedthrough
            else:
                top_left, top_right = A.T @ P @ A - P, A.T @ P @ B - C.T
                bottom_right = B.T @ P @ B - feedthrough.astype(object)
            size = n + B.shape[1]
            prog.AddPositiveSemidefiniteConstraint(
                t[0] * np.eye(size) - np.block([[top_left, top_right], [top_right.T, bottom_right]])
            )
    prog.AddLinearCost(t[0])
    return prog, P, t


def kyp_certificate(model: LinearModel) -> KypResult:
    """The KYP LMI of the module doc; returns a verified P (storage ``x^T P x / 2``), or None if the LMI's
    optimum is above zero or no solver reached a P that passes :func:`verify_certificate` (``status`` says
    which). Each realization of :func:`_realizations` is tried in turn, with Clarabel, then SCS."""
    _check_square(model)
    model = _without_hidden_modes(model)
    if model.A.shape[0] == 0:
        ok = np.linalg.eigvalsh(model.D + model.D.T)[0] >= -1e-12
        return KypResult(
            np.zeros((0, 0)) if ok else None, "closed form", "static gain", 0.0 if ok else math.inf
        )
    options = SolverOptions()
    options.SetOption(ScsSolver().solver_id(), "max_iters", 20000)
    solvers = [s for s in (ClarabelSolver(), ScsSolver()) if s.available() and s.enabled()]
    if not solvers:
        raise RuntimeError("neither Clarabel nor SCS is available to solve the KYP LMI")
    last = None
    for scaled, T in _realizations(model):
        prog, P, t = _kyp_program(scaled)
        for solver in solvers:
            result = solver.Solve(prog, None, options)
            name, status = solver.solver_id().name(), str(result.get_solution_result())
            P_s, t_s = result.GetSolution(P), float(result.GetSolution(t)[0])
            # The verification, not the solver's status, decides: a solver that stalls near the optimum
            # (Clarabel's InsufficientProgress on a lossless direction) may still hold a P that verifies,
            # and one that reports success may not (SCS).
            residual = certificate_residual(scaled, P_s)
            if residual <= CERTIFICATE_TOLERANCE:
                return KypResult(T.T @ P_s @ T, name, status, residual)
            if not result.is_success():
                last = KypResult(None, name, status)
                continue
            verdict = "the LMI's optimum is t = " + f"{t_s:.3g}" + (" > 0" if t_s > 0 else "")
            last = KypResult(None, name, f"{verdict}; the LMI does not hold at its P", residual)
            if t_s > CERTIFICATE_TOLERANCE and name == solvers[0].solver_id().name():
                break  # a clear optimum above zero: not passive in this realization; try the next one
    return last


def passivity_report(model: LinearModel) -> PassivityReport:
    """Both tests and their joint verdict: "passive" only where the frequency test and a verified storage
    matrix agree (see the module doc)."""
    return PassivityReport(frequency_test(model), kyp_certificate(model))
