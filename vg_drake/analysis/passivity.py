"""Passivity of linear models (:class:`LinearModel`) with as many inputs as outputs (a power port: force in,
velocity out, so that ``u . y`` is the power that flows in).

Both first drop the modes on the stability boundary that the port neither excites nor sees (the
redundant arm's self-motion; :meth:`LinearModel.without_hidden_boundary_modes`), so P is for the rest.
Two independent tests:

- :func:`frequency_test`: a stable model is passive iff the Hermitian part ``He G = (G + G^H) / 2`` is
  positive semidefinite at every frequency (positive realness). It is evaluated on a logarithmic grid up to
  the Nyquist frequency (discrete) or far above the fastest pole (continuous, plus the limit ``D + D^T`` at
  infinity), and the smallest eigenvalue is refined around the grid's minimum by a bounded scalar search.
  The result names the frequency where passivity fails, if it does.
- :func:`kyp_certificate`: the KYP (positive-real) lemma as an LMI, solved with Drake's MathematicalProgram
  (Clarabel, else SCS): find ``P = P^T >= eps I`` with, continuous,
  ``[[A^T P + P A, P B - C^T], [B^T P - C, -(D + D^T)]] <= 0``, or, discrete,
  ``[[A^T P A - P, A^T P B - C^T], [B^T P A - C, B^T P B - (D + D^T)]] <= 0``. Then
  ``V(x) = x^T P x / 2`` is a storage function: ``V(x(t)) - V(x(0)) <= integral of u . y`` (continuous;
  ``V(x[k]) - V(x[0]) <= sum of u[i] . y[i]`` over the steps, discrete: the LMI's quadratic form is
  ``V(x+) - V(x) - u . y`` twice over). Without feedthrough (continuous, D = 0) the
  LMI holds iff ``P B = C^T`` and ``A^T P + P A <= 0``, which is how it is posed then (a linear equality
  instead of an LMI block with no strictly feasible point). A solver's numerical failure is no verdict:
  SCS is tried after Clarabel; and a returned P counts only once the LMI is checked to hold at it.
  :func:`passivity_report` runs both tests and, when there is no
  certificate, gives the frequency test's failing frequency as the counter-example.

The LMI is solved with the model scaled (state by the balancing of A, ports by a common factor) so that
the solver's tolerances are relative; eps is 1e-9. Near the boundary (the smallest eigenvalue of He G
within the solvers' tolerance, about 1e-7 relative, of zero) the two tests can differ; the tests of this
package compare them only on models decided by a clear margin.
"""

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize
from pydrake.solvers import ClarabelSolver, MathematicalProgram, ScsSolver, SolutionResult, SolverOptions

from vg_drake.analysis.linearize import LinearModel


@dataclass(frozen=True)
class FrequencyResult:
    """The smallest eigenvalue of He G over frequency, where it occurs [rad/s] (inf: at infinity), and
    whether the model is stable (a passivity verdict for an unstable model is "not passive")."""

    min_eigenvalue: float
    omega_rad_per_s: float
    stable: bool
    tolerance: float

    @property
    def passive(self) -> bool:
        return self.stable and self.min_eigenvalue >= -self.tolerance


@dataclass(frozen=True)
class KypResult:
    """The storage matrix P (storage ``x^T P x / 2`` in the state coordinates of the model with its hidden
    boundary modes removed) if the LMI is feasible, else None."""

    P: np.ndarray | None
    solver: str
    status: str

    @property
    def passive(self) -> bool:
        return self.P is not None


@dataclass(frozen=True)
class PassivityReport:
    passive: bool
    frequency: FrequencyResult
    kyp: KypResult

    @property
    def tests_agree(self) -> bool:
        return self.frequency.passive == self.kyp.passive

    def summary(self) -> str:
        if self.passive:
            found = f"storage matrix found by {self.kyp.solver}"
            return f"passive ({found}; min eig He G = {self.frequency.min_eigenvalue:.3g})"
        where = self.frequency.omega_rad_per_s
        at = "at infinity" if math.isinf(where) else f"at {where:.4g} rad/s ({where / (2 * math.pi):.4g} Hz)"
        unstable = "unstable, and " if not self.frequency.stable else ""
        return f"not passive: {unstable}min eig He G = {self.frequency.min_eigenvalue:.3g} {at}"


def _check_square(model: LinearModel) -> None:
    if model.B.shape[1] != model.C.shape[0]:
        raise ValueError(
            f"passivity needs as many inputs as outputs (a power port), got {model.B.shape[1]} inputs and "
            f"{model.C.shape[0]} outputs"
        )


def _min_hermitian_eigenvalue(model: LinearModel, omega: np.ndarray) -> np.ndarray:
    G = model.frequency_response(omega)
    H = 0.5 * (G + np.conj(np.transpose(G, (0, 2, 1))))
    return np.linalg.eigvalsh(H)[:, 0]


def frequency_test(
    model: LinearModel, *, points: int = 4000, relative_tolerance: float = 1e-9
) -> FrequencyResult:
    """The positive-real test on a grid (see the module doc). ``tolerance`` is relative to max |G|."""
    _check_square(model)
    model = model.without_hidden_boundary_modes()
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
    if model.continuous:
        at_infinity = float(np.linalg.eigvalsh(0.5 * (model.D + model.D.T))[0]) if model.D.size else 0.0
        if at_infinity < best_value:
            best_value, best_omega = at_infinity, math.inf
    scale = float(np.max(np.abs(model.frequency_response(omega[:: max(1, points // 200)])))) or 1.0
    return FrequencyResult(best_value, best_omega, bool(stable), relative_tolerance * scale)


def _scaled(model: LinearModel) -> tuple[LinearModel, np.ndarray]:
    """The model in balanced state coordinates x = T x_s, with ports scaled by a common factor (which does
    not change passivity); returns the scaled model and T."""
    n = model.A.shape[0]
    if n == 0:
        return model, np.zeros((0, 0))
    _, (scaling, _) = scipy.linalg.matrix_balance(model.A, permute=False, separate=True)
    T = np.diag(scaling)
    T_inv = np.diag(1.0 / scaling)
    A, B, C = T_inv @ model.A @ T, T_inv @ model.B, model.C @ T
    port = max(np.linalg.norm(B), np.linalg.norm(C), np.linalg.norm(model.D), 1e-12)
    return LinearModel(A, B / math.sqrt(port), C / math.sqrt(port), model.D / port, model.time_step), T


def _kyp_matrix(model: LinearModel, P: np.ndarray) -> np.ndarray:
    A, B, C, D = model.A, model.B, model.C, model.D
    if model.continuous:
        return np.block([[A.T @ P + P @ A, P @ B - C.T], [B.T @ P - C, -(D + D.T)]])
    return np.block([[A.T @ P @ A - P, A.T @ P @ B - C.T], [B.T @ P @ A - C, B.T @ P @ B - (D + D.T)]])


def _verified(model: LinearModel, P: np.ndarray, tolerance: float = 1e-6) -> bool:
    """Whether a solver's P is a certificate: finite, positive definite, and the KYP matrix negative
    semidefinite to ``tolerance`` relative to the size of its terms (a solver may report success on an
    inaccurate point)."""
    if not np.all(np.isfinite(P)):
        return False
    P = 0.5 * (P + P.T)
    if np.linalg.eigvalsh(P)[0] <= 0:
        return False
    size = max(np.linalg.norm(P) * max(np.linalg.norm(model.A), 1.0) ** 2, np.linalg.norm(model.C), 1e-12)
    return np.linalg.eigvalsh(_kyp_matrix(model, P))[-1] <= tolerance * size


def kyp_certificate(model: LinearModel, *, margin: float = 1e-9) -> KypResult:
    """The KYP LMI of the module doc; returns P (storage ``x^T P x / 2``), or None if infeasible or if no
    solver reached a verified solution (its ``status`` says which)."""
    _check_square(model)
    model = model.without_hidden_boundary_modes()
    scaled, T = _scaled(model)
    A, B, C, D = scaled.A, scaled.B, scaled.C, scaled.D
    n = B.shape[0]
    if n == 0:
        ok = np.linalg.eigvalsh(D + D.T)[0] >= -1e-12
        return KypResult(np.zeros((0, 0)) if ok else None, "closed form", "static gain")
    prog = MathematicalProgram()
    P = prog.NewSymmetricContinuousVariables(n, "P")
    feedthrough = D + D.T
    # NumPy flags 'invalid value' on object arrays of symbolic expressions (its float checks do not apply).
    with np.errstate(invalid="ignore"):
        prog.AddPositiveSemidefiniteConstraint(P - margin * np.eye(n))
        # A bounded P keeps the problem away from the unbounded directions of a marginal model.
        prog.AddLinearConstraint(np.trace(P) <= 1e6 * n)
        if scaled.continuous and np.abs(feedthrough).max() <= 1e-12:
            # No feedthrough: the LMI's lower-right block is zero, so it holds iff P B = C^T and
            # A^T P + P A <= 0. Posed so, the equality is linear (an SDP with an equality inside an LMI block
            # has no strictly feasible point, which interior-point solvers handle badly).
            PB = P @ B
            for i in range(B.shape[0]):
                for j in range(B.shape[1]):
                    prog.AddLinearEqualityConstraint(PB[i, j] == C.T[i, j])
            prog.AddPositiveSemidefiniteConstraint(-(A.T @ P + P @ A))
        else:
            if scaled.continuous:
                top_left, top_right, bottom_right = A.T @ P + P @ A, P @ B - C.T, -feedthrough
            else:
                top_left, top_right = A.T @ P @ A - P, A.T @ P @ B - C.T
                bottom_right = B.T @ P @ B - feedthrough.astype(object)
            prog.AddPositiveSemidefiniteConstraint(
                -np.block([[top_left, top_right], [top_right.T, bottom_right]])
            )
    last = None
    options = SolverOptions()
    options.SetOption(ScsSolver().solver_id(), "max_iters", 5000)
    for solver in (ClarabelSolver(), ScsSolver()):
        if not solver.available() or not solver.enabled():
            continue
        result = solver.Solve(prog, None, options)
        last = KypResult(None, solver.solver_id().name(), str(result.get_solution_result()))
        if result.is_success():
            P_s = result.GetSolution(P)
            if _verified(scaled, P_s):
                T_inv = np.linalg.inv(T)
                return KypResult(T_inv.T @ P_s @ T_inv, last.solver, last.status)
            last = KypResult(None, last.solver, f"{last.status}, but the LMI does not hold at its P")
            continue
        if result.get_solution_result() == SolutionResult.kInfeasibleConstraints:
            return last
        # A numerical failure is no verdict: try the next solver.
    if last is not None:
        return last
    raise RuntimeError("neither Clarabel nor SCS is available to solve the KYP LMI")


def passivity_report(model: LinearModel) -> PassivityReport:
    """Both tests. The verdict is the certificate's (a storage matrix proves passivity); the frequency test
    gives the counter-example's frequency, and ``tests_agree`` says whether the two verdicts match."""
    frequency = frequency_test(model)
    kyp = kyp_certificate(model)
    return PassivityReport(kyp.passive, frequency, kyp)
