"""Numerical linearisation of any Drake System (a LeafSystem in Python or a Diagram) about a context.

Drake's ``Linearize`` needs AutoDiff, which the Python LeafSystems of this package do not support. This
module linearises by central differences instead, on the quantities Drake's does:

- continuous state: ``x_dot = f(x, u)`` from ``EvalTimeDerivatives``;
- discrete state (period h, any number of groups, which are stacked in order): ``x[k+1] = f(x[k], u[k])``,
  one period of a Simulator started from the context (so every update mechanism of the step counts,
  including a discrete MultibodyPlant's);
- outputs ``y = g(x, u)`` of the chosen vector output ports, stacked in order.

A = df/dx, B = df/du, C = dg/dx, D = dg/du, each column from the five-point central difference
``(8 (f(z + d) - f(z - d)) - (f(z + 2d) - f(z - 2d))) / (12 d)`` with ``d = step * max(1, |z_j|)``: the
truncation error is O(d^4) |f^(5)| and the rounding error O(eps |f| / d). The default step is 1e-4 for
continuous state (about 1e-12 relative accuracy on smooth laws) and 3e-3 for discrete state: a discrete
update stores ``x + h v``, rounded to eps |x|, so the part of A that moves (``h`` times the law's gain, about
1e-4 for a 1 kHz virtual robot, ``h^2`` times it at the acceleration level) carries a relative error of
eps |x| / (d h k). With a two-point difference at 1e-6 this reached 1e-8 in the DC gain of the sampled
virtual robot, and still 6e-11 at 1e-3 with five points at the acceleration level: enough to fake a loss of
passivity near DC (``tests/test_analysis.py`` checks that none is left).
A law that is not smooth within ``2 d`` of the point (a dead-zone's edge, a clipped limit) is linearised
across its kink.
Inputs that are
not chosen keep the values fixed (or connected) in the context. A system with both continuous and discrete
state is refused. :func:`drake_linearize` wraps Drake's own linearisation for systems that support
AutoDiff (C++ systems such as the MultibodyPlant), which the tests use as the independent reference.

A linear model of deviations means something only about an equilibrium. Every :class:`LinearModel` from
:func:`linearize` carries the ``residual`` at its point (the time derivative, or the change over one period
``x[k+1] - x[k]``: zero at rest); ``rest_tolerance`` refuses a point that is not at rest
(:class:`NotAtRestError`), and :func:`rest_point` moves a context's state onto an equilibrium nearby
(Levenberg-Marquardt on the residual, to a tight tolerance) before linearising.

When Drake's own ``Linearize`` applies: it needs a System that supports AutoDiff (``ToAutoDiffXd``: Drake's
C++ systems, or a Python LeafSystem written as a scalar-converting template, which this package's are not),
a context at an equilibrium (it checks the derivative or update against ``equilibrium_check_tolerance``,
default 1e-6, and throws otherwise), and, for discrete systems, a single periodic discrete update. Where
those hold, Drake's model and this one agree (tested on the MultibodyPlant); for this package's Python
systems use :func:`linearize`, and :meth:`LinearModel.to_drake` to put the result into a Diagram.
"""

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
import scipy.optimize
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import FirstOrderTaylorApproximation, LinearSystem


class MarginalModelError(ValueError):
    """A mode within the stability boundary's band is both excited and seen by the port."""


class NotAtRestError(ValueError):
    """The operating point of a linearisation is not an equilibrium: ``residual`` is the largest
    component of the time derivative (or of the change over one period) there."""

    def __init__(self, message: str, residual: float):
        super().__init__(message)
        self.residual = residual


@dataclass(frozen=True)
class LinearModel:
    """``x' = A x + B u, y = C x + D u`` (continuous, ``time_step == 0``) or ``x[k+1] = A x[k] + B u[k]``
    (discrete with period ``time_step``), about the operating point ``x0, u0, y0`` (deviations).
    ``residual`` is the time derivative (continuous) or ``x[k+1] - x[k]`` (discrete) at that point: zero at
    an equilibrium (None where unknown)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    time_step: float = 0.0
    x0: np.ndarray | None = None
    u0: np.ndarray | None = None
    y0: np.ndarray | None = None
    residual: np.ndarray | None = None

    def __post_init__(self):
        n, m, p = self.A.shape[0], self.B.shape[1], self.C.shape[0]
        shapes = {"A": (n, n), "B": (n, m), "C": (p, n), "D": (p, m)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name} must be {shape}, got {getattr(self, name).shape}")
        if not (np.isfinite(self.time_step) and self.time_step >= 0):
            raise ValueError(f"time_step must be >= 0, got {self.time_step!r}")

    @property
    def continuous(self) -> bool:
        return self.time_step == 0.0

    @property
    def rest_residual(self) -> float | None:
        """The largest component of ``residual`` (None where unknown)."""
        if self.residual is None:
            return None
        return float(np.max(np.abs(self.residual))) if self.residual.size else 0.0

    def port(self, indices) -> "LinearModel":
        """The model restricted to the port components ``indices``, the same for input and output so that
        ``u . y`` stays a power: ``port(range(3, 6))`` is the translational port of a wrench -> spatial
        velocity model in Drake's ``[tau; f]`` / ``[w; v]`` order."""
        idx = np.asarray(list(indices), dtype=int)
        if idx.size == 0 or idx.min() < 0 or idx.max() >= min(self.B.shape[1], self.C.shape[0]):
            raise ValueError(f"indices must select ports of this model, got {list(indices)!r}")
        return replace(
            self,
            B=self.B[:, idx],
            C=self.C[idx],
            D=self.D[np.ix_(idx, idx)],
            u0=None if self.u0 is None else self.u0[idx],
            y0=None if self.y0 is None else self.y0[idx],
        )

    def to_drake(self) -> LinearSystem:
        """Drake's ``LinearSystem`` with these matrices (discrete with period ``time_step`` when it is
        positive), in deviation coordinates: it can be added to a Diagram and simulated."""
        return LinearSystem(self.A, self.B, self.C, self.D, self.time_step)

    def frequency_response(self, omega_rad_per_s: np.ndarray) -> np.ndarray:
        """G at each angular frequency (k x p x m): ``C (s I - A)^-1 B + D`` with ``s = j w`` (continuous)
        or ``s = exp(j w h)`` (discrete, the z-transform on the unit circle)."""
        omega = np.atleast_1d(np.asarray(omega_rad_per_s, dtype=float))
        s = 1j * omega if self.continuous else np.exp(1j * omega * self.time_step)
        n = self.A.shape[0]
        identity = np.eye(n)
        return np.array([self.C @ np.linalg.solve(si * identity - self.A, self.B) + self.D for si in s])

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def without_hidden_boundary_modes(self, tolerance: float = 1e-5) -> "LinearModel":
        """This model without the modes on the stability boundary (Re s = 0 within ``tolerance`` times
        max(1, |A|), the finite differences' error, or |z| = 1 within ``tolerance``, discrete) that the
        input does not excite or the output does not see: the self-motion of a
        redundant arm, which the task-space port neither drives nor measures, is such a mode. The transfer
        function is unchanged (those modes cancel from it); what is left can be tested for stability and
        passivity. Works on A balanced by a diagonal similarity (so that badly scaled state coordinates do
        not widen the band) and its ordered real Schur form: with the boundary block last, the block is not
        excited if its rows of U^T B vanish (relative to |B|); with it first, not seen if its columns of C U
        vanish (relative to |C|). Raises ValueError if a boundary mode is both excited and seen (then the
        model is marginally stable)."""
        n = self.A.shape[0]
        if n == 0:
            return self
        A, (scaling, _) = scipy.linalg.matrix_balance(self.A, permute=False, separate=True)
        B, C = self.B / scaling[:, None], self.C * scaling
        if self.continuous:
            band = tolerance * max(1.0, float(np.linalg.norm(A, 2)))
            off = lambda re, im: abs(re) > band  # noqa: E731 (the sort key Schur wants)
        else:
            off = lambda re, im: abs(np.hypot(re, im) - 1.0) > tolerance  # noqa: E731
        on = lambda re, im: not off(re, im)  # noqa: E731
        T, U, k = scipy.linalg.schur(A, output="real", sort=off)
        if k == n:
            return self
        B_t, C_t = U.T @ B, C @ U
        if np.linalg.norm(B_t[k:]) <= tolerance * max(np.linalg.norm(B), 1e-300):  # not excited
            return replace(self, A=T[:k, :k], B=B_t[:k], C=C_t[:, :k], x0=None)
        T, U, k = scipy.linalg.schur(A, output="real", sort=on)
        B_t, C_t = U.T @ B, C @ U
        if np.linalg.norm(C_t[:, :k]) <= tolerance * max(np.linalg.norm(C), 1e-300):  # not seen
            return replace(self, A=T[k:, k:], B=B_t[k:], C=C_t[:, k:], x0=None)
        raise MarginalModelError(
            "a mode on the stability boundary is both excited and seen: the model is marginal"
        )

    def stability_margin(self) -> float:
        """max Re(pole) (continuous: < 0 is stable) or max |pole| - 1 (discrete: < 0 is stable)."""
        poles = self.poles()
        if poles.size == 0:
            return -np.inf
        return float(np.max(poles.real)) if self.continuous else float(np.max(np.abs(poles)) - 1.0)


def _state_access(system, context):
    """Getter and setter of the whole (continuous or discrete) state of ``context`` as one vector."""
    continuous = context.num_continuous_states()
    groups = context.num_discrete_state_groups()
    if continuous and groups:
        raise ValueError(
            f"{system.get_name()!r} has continuous and discrete state; linearise a part that has one kind"
        )
    if continuous or not groups:
        return (
            lambda: context.get_continuous_state_vector().CopyToVector(),
            lambda x: context.SetContinuousState(x),
        )
    splits = np.cumsum([context.get_discrete_state(i).size() for i in range(groups)])[:-1]

    def get():
        return np.concatenate([context.get_discrete_state(i).value() for i in range(groups)])

    def set_(x):
        for i, part in enumerate(np.split(x, splits)):
            context.SetDiscreteState(i, part)

    return get, set_


def _vector_state(system, context, time_step: float | None):
    """Getter and setter of the whole state as one vector (:func:`_state_access`), its map f (the time
    derivative, or the state one period later), and the period (0: continuous)."""
    get, set_ = _state_access(system, context)
    groups = context.num_discrete_state_groups()
    if not groups:
        return get, set_, lambda: system.EvalTimeDerivatives(context).CopyToVector(), 0.0
    if time_step is None:
        attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
        if attribute is None:
            raise ValueError(
                f"{system.get_name()!r} has discrete state but no unique periodic update: give time_step"
            )
        time_step = float(attribute.period_sec())

    def step():
        # One period as the Simulator takes it: every event of the step, not only the periodic discrete
        # updates (a discrete MultibodyPlant steps through its own update mechanism, which
        # EvalUniquePeriodicDiscreteUpdate does not include).
        stepped = context.Clone()
        simulator = Simulator(system, stepped)
        simulator.Initialize()
        simulator.AdvanceTo(context.get_time() + time_step)
        return _state_access(system, stepped)[0]()

    return get, set_, step, time_step


def linearize(
    system,
    context,
    input_ports: list[str] = (),
    output_ports: list[str] = (),
    *,
    step: float | None = None,
    time_step: float | None = None,
    rest_tolerance: float | None = None,
) -> LinearModel:
    """The linearisation of ``system`` about ``context`` (see the module doc) with the named vector input
    and output ports stacked in the given order. ``time_step`` is the period of a discrete system (default:
    its unique periodic discrete update's). The state is restored afterwards, and the named inputs are left
    fixed at their operating-point values (a connected input is thereby fixed in ``context``). With
    ``rest_tolerance``, a point whose residual (see :class:`LinearModel`) exceeds it raises
    :class:`NotAtRestError`."""
    if step is not None and not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be positive, got {step!r}")
    if rest_tolerance is not None and not (np.isfinite(rest_tolerance) and rest_tolerance > 0):
        raise ValueError(f"rest_tolerance must be positive, got {rest_tolerance!r}")
    inputs = [system.GetInputPort(name) for name in input_ports]
    outputs = [system.GetOutputPort(name) for name in output_ports]
    for port in inputs:
        if not port.HasValue(context):
            raise ValueError(f"input {port.get_name()!r} must be fixed (or connected) at the operating point")
    get_x, set_x, f, time_step = _vector_state(system, context, time_step)
    if step is None:
        step = 1e-4 if time_step == 0.0 else 1e-3
    u_sizes = [port.size() for port in inputs]
    u_splits = np.cumsum(u_sizes)[:-1] if inputs else []

    def get_u():
        return np.concatenate([port.Eval(context) for port in inputs]) if inputs else np.zeros(0)

    def set_u(u):
        for port, part in zip(inputs, np.split(u, u_splits) if inputs else [], strict=True):
            port.FixValue(context, part)

    def g():
        return (
            np.concatenate([np.array(port.Eval(context), dtype=float) for port in outputs])
            if outputs
            else np.zeros(0)
        )

    x0, u0 = get_x().copy(), get_u().copy()
    try:
        set_u(u0)
        f0, y0 = f().copy(), g().copy()
        residual = f0 if time_step == 0.0 else f0 - x0
        largest = float(np.max(np.abs(residual))) if residual.size else 0.0
        if rest_tolerance is not None and largest > rest_tolerance:
            raise NotAtRestError(
                f"{system.get_name()!r} is not at rest at the operating point: the largest component of its "
                f"{'time derivative' if time_step == 0.0 else 'change over one period'} is {largest:.3g}, "
                f"above rest_tolerance {rest_tolerance!r} (see rest_point)",
                largest,
            )

        A, C = _five_point_columns(f, g, x0, set_x, step, (len(f0), len(y0)))
        B, D = _five_point_columns(f, g, u0, set_u, step, (len(f0), len(y0)))
    finally:
        set_x(x0)
        set_u(u0)
    return LinearModel(A, B, C, D, time_step, x0, u0, y0, residual)


def _five_point_columns(f, g, z0: np.ndarray, set_z, step: float, sizes) -> tuple[np.ndarray, np.ndarray]:
    """The Jacobians of f and g (of ``sizes``) with respect to z at z0, by five-point central differences
    of relative step ``step`` per coordinate (``set_z`` moves the system's z; z0 is set back at the end)."""
    jac_f, jac_g = np.zeros((sizes[0], len(z0))), np.zeros((sizes[1], len(z0)))
    for j in range(len(z0)):
        delta = step * max(1.0, abs(z0[j]))
        values = {}
        for multiple in (2.0, 1.0, -1.0, -2.0):
            z = z0.copy()
            z[j] += multiple * delta
            set_z(z)
            values[multiple] = (f().copy(), g().copy())
        set_z(z0)
        for k, jac in ((0, jac_f), (1, jac_g)):
            near = values[1.0][k] - values[-1.0][k]
            far = values[2.0][k] - values[-2.0][k]
            jac[:, j] = (8.0 * near - far) / (12.0 * delta)
    return jac_f, jac_g


def rest_point(
    system,
    context,
    *,
    tolerance: float = 1e-10,
    time_step: float | None = None,
    settle_s: float = 60.0,
    max_evaluations: int = 4000,
) -> float:
    """Moves the state in ``context`` onto an equilibrium near it, with the inputs as they are fixed there.
    Levenberg-Marquardt on the residual (time derivative, or change over one period of ``time_step``, see
    :func:`linearize`) from the context's state; where that stalls (a non-smooth law: dead-zones, limits),
    the system is simulated for ``settle_s`` from the context's state, and the search starts again from
    where it came to rest. Returns the largest residual component reached; raises :class:`NotAtRestError` (the
    state left at the best point found) if it stays above ``tolerance``."""
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be positive, got {tolerance!r}")
    if not (np.isfinite(settle_s) and settle_s >= 0):
        raise ValueError(f"settle_s must be >= 0, got {settle_s!r}")
    get_x, set_x, f, time_step = _vector_state(system, context, time_step)

    def residual(x):
        set_x(x)
        value = f()
        return value if time_step == 0.0 else value - x

    def largest(x) -> float:
        return float(np.max(np.abs(residual(x)))) if x.size else 0.0

    def search(x0):
        if largest(x0) <= tolerance:
            return x0
        return scipy.optimize.least_squares(
            residual, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=max_evaluations
        ).x

    start = get_x().copy()
    x = search(start)
    best = largest(x)
    if best > tolerance and settle_s > 0:
        # Settle from the given state, not from where the search stalled: on a non-smooth law the search can
        # wander far off (to a joint limit, measured), and the system's own motion stays near where it began.
        settled = context.Clone()
        get_settled, set_settled = _state_access(system, settled)
        set_settled(start)
        simulator = Simulator(system, settled)
        simulator.Initialize()
        simulator.AdvanceTo(settled.get_time() + settle_s)
        x_settled = search(get_settled())
        settled_residual = largest(x_settled)
        if settled_residual < best:
            x, best = x_settled, settled_residual
    set_x(x)
    if best > tolerance:
        raise NotAtRestError(
            f"no rest point of {system.get_name()!r} found near its state: the residual stays at {best:.3g}, "
            f"above tolerance {tolerance!r}",
            best,
        )
    return best


def drake_linearize(system, context, input_port: str, output_port: str) -> LinearModel:
    """Drake's own first-order Taylor approximation (``FirstOrderTaylorApproximation``: AutoDiff, for systems
    that support it; no equilibrium needed) as a :class:`LinearModel`."""
    affine = FirstOrderTaylorApproximation(
        system,
        context,
        input_port_index=system.GetInputPort(input_port).get_index(),
        output_port_index=system.GetOutputPort(output_port).get_index(),
    )
    return LinearModel(affine.A(), affine.B(), affine.C(), affine.D(), affine.time_period())
