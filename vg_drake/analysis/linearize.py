"""Numerical linearisation of any Drake System (a LeafSystem in Python or a Diagram) about a context.

Drake's ``Linearize`` needs AutoDiff, which the Python LeafSystems of this package do not support. This
module linearises by central differences instead, on the quantities Drake's does:

- continuous state: ``x_dot = f(x, u)`` from ``EvalTimeDerivatives``;
- discrete state (period h, any number of groups, which are stacked in order): ``x[k+1] = f(x[k], u[k])``,
  one period of a Simulator started from the context (so every update mechanism of the step counts,
  including a discrete MultibodyPlant's);
- outputs ``y = g(x, u)`` of the chosen vector output ports, stacked in order.

A = df/dx, B = df/du, C = dg/dx, D = dg/du, each column from two evaluations at ``+-delta_j`` with
``delta_j = step * max(1, |z_j|)``: the truncation error is O(delta^2) |f'''| and the rounding error
O(eps |f| / delta), so ``step = 1e-6`` gives about 1e-10 relative accuracy on smooth laws. Inputs that are
not chosen keep the values fixed (or connected) in the context. A system with both continuous and discrete
state is refused. :func:`drake_linearize` wraps Drake's own linearisation for systems that support
AutoDiff (C++ systems such as the MultibodyPlant), which the tests use as the independent reference.
"""

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import FirstOrderTaylorApproximation


@dataclass(frozen=True)
class LinearModel:
    """``x' = A x + B u, y = C x + D u`` (continuous, ``time_step == 0``) or ``x[k+1] = A x[k] + B u[k]``
    (discrete with period ``time_step``), about the operating point ``x0, u0, y0`` (deviations)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    time_step: float = 0.0
    x0: np.ndarray | None = None
    u0: np.ndarray | None = None
    y0: np.ndarray | None = None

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
        passivity. Uses the ordered real Schur form: with the boundary block last, the block is not excited
        if its rows of U^T B vanish; with it first, not seen if its columns of C U vanish. Raises
        ValueError if a boundary mode is both excited and seen (then the model is marginally stable)."""
        n = self.A.shape[0]
        if n == 0:
            return self
        if self.continuous:
            band = tolerance * max(1.0, float(np.linalg.norm(self.A, 2)))
            off = lambda re, im: abs(re) > band  # noqa: E731 (the sort key Schur wants)
        else:
            off = lambda re, im: abs(np.hypot(re, im) - 1.0) > tolerance  # noqa: E731
        on = lambda re, im: not off(re, im)  # noqa: E731
        scale = max(np.linalg.norm(self.B), np.linalg.norm(self.C), 1e-300)
        T, U, k = scipy.linalg.schur(self.A, output="real", sort=off)
        if k == n:
            return self
        B_t, C_t = U.T @ self.B, self.C @ U
        if np.linalg.norm(B_t[k:]) <= tolerance * scale:  # not excited: keep the first block
            return replace(self, A=T[:k, :k], B=B_t[:k], C=C_t[:, :k], x0=None)
        T, U, k = scipy.linalg.schur(self.A, output="real", sort=on)
        B_t, C_t = U.T @ self.B, self.C @ U
        if np.linalg.norm(C_t[:, :k]) <= tolerance * scale:  # not seen: keep the second block
            return replace(self, A=T[k:, k:], B=B_t[k:], C=C_t[:, k:], x0=None)
        raise ValueError("a mode on the stability boundary is both excited and seen: the model is marginal")

    def stability_margin(self) -> float:
        """max Re(pole) (continuous: < 0 is stable) or max |pole| - 1 (discrete: < 0 is stable)."""
        poles = self.poles()
        if poles.size == 0:
            return -np.inf
        return float(np.max(poles.real)) if self.continuous else float(np.max(np.abs(poles)) - 1.0)


def _vector_state(system, context, time_step: float | None):
    """Getter and setter of the whole (continuous or discrete) state as one vector, its map f, and the
    period."""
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
            lambda: system.EvalTimeDerivatives(context).CopyToVector(),
            0.0,
        )
    sizes = [context.get_discrete_state(i).size() for i in range(groups)]
    splits = np.cumsum(sizes)[:-1]

    def get():
        return np.concatenate([context.get_discrete_state(i).value() for i in range(groups)])

    def set_(x):
        for i, part in enumerate(np.split(x, splits)):
            context.SetDiscreteState(i, part)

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
        return np.concatenate([stepped.get_discrete_state(i).value() for i in range(groups)])

    return get, set_, step, time_step


def linearize(
    system,
    context,
    input_ports: list[str] = (),
    output_ports: list[str] = (),
    *,
    step: float = 1e-6,
    time_step: float | None = None,
) -> LinearModel:
    """The linearisation of ``system`` about ``context`` (see the module doc) with the named vector input
    and output ports stacked in the given order. ``time_step`` is the period of a discrete system (default:
    its unique periodic discrete update's). The state is restored afterwards, and the named inputs are left
    fixed at their operating-point values (a connected input is thereby fixed in ``context``)."""
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"step must be positive, got {step!r}")
    inputs = [system.GetInputPort(name) for name in input_ports]
    outputs = [system.GetOutputPort(name) for name in output_ports]
    for port in inputs:
        if not port.HasValue(context):
            raise ValueError(f"input {port.get_name()!r} must be fixed (or connected) at the operating point")
    get_x, set_x, f, time_step = _vector_state(system, context, time_step)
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

        def columns(z0, set_z):
            jac_f = np.zeros((len(f0), len(z0)))
            jac_g = np.zeros((len(y0), len(z0)))
            for j in range(len(z0)):
                delta = step * max(1.0, abs(z0[j]))
                values = []
                for sign in (1.0, -1.0):
                    z = z0.copy()
                    z[j] += sign * delta
                    set_z(z)
                    values.append((f().copy(), g().copy()))
                set_z(z0)
                jac_f[:, j] = (values[0][0] - values[1][0]) / (2 * delta)
                jac_g[:, j] = (values[0][1] - values[1][1]) / (2 * delta)
            return jac_f, jac_g

        A, C = columns(x0, set_x)
        B, D = columns(u0, set_u)
    finally:
        set_x(x0)
        set_u(u0)
    return LinearModel(A, B, C, D, time_step, x0, u0, y0)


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
