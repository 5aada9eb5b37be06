"""An independent reference for the train on the discrete track: a planar car on the FE line.

For a line whose two sides are alike and smooth rails, the 31-DOF car of the model moves in
its vertical plane only (without geometric stiffness): car body and bogies in bounce and pitch,
wheelsets in bounce. This module writes those ten equations by hand, puts each wheel on both
rails through a Hertz spring and Hermite cubic rail shapes written here (with, in series, the
deflection of the rail element itself under the wheel, clamped at its nodes:
``a^3 b^3 / (3 EI l^3)`` at distances ``a``, ``b`` from them), and integrates vehicle
and line by Newmark (``gamma = 1/2``; the line's DOFs at ``beta = 1/4``, the car's at its own
``vehicle_beta``, each DOF by its textbook predictor and corrector) with the whole matrix
assembled and factored by SciPy at every step. It shares no code with
:mod:`ttbis_core.coupled` or the model's assembly; it takes the line's matrices and DOF maps
from :mod:`ttbis_core.line` (tested against closed forms on its own).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from scipy import sparse
from scipy.sparse import linalg as splinalg

if TYPE_CHECKING:
    from .line import Line
    from .params import Car

GRAVITY = 9.81


def hermite(line: Line, side: str, x: float) -> tuple[np.ndarray, np.ndarray]:
    """The rail deflection at ``x`` from the two nodes around it: Hermite cubics.

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line (its ``x_nodes`` and ``rail_dofs``; deflection and slope per node).
    side : str
        ``"right"`` or ``"left"``.
    x : float
        Position (m), inside the line.

    Returns
    -------
    dofs, N : numpy.ndarray
        ``w(x) = N . u[dofs]`` (held DOFs, negative numbers, have ``N = 0``).
    """
    xs = line.x_nodes
    e = min(max(int(np.searchsorted(xs, x, side="right")) - 1, 0), xs.size - 2)
    h = xs[e + 1] - xs[e]
    s = (x - xs[e]) / h
    N = np.array(
        [1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)]
    )
    d = line.rail_dofs[side]
    dofs = np.array([d[e, 0], d[e, 1], d[e + 1, 0], d[e + 1, 1]])
    return np.where(dofs < 0, 0, dofs), np.where(dofs < 0, 0.0, N)


def element_flexibility(line: Line, x: float) -> float:
    """Deflection per unit force at ``x`` of the rail element around it, clamped at its nodes.

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line (Euler-Bernoulli rails: ``spec.rail_EI``).
    x : float
        Position (m), inside the line.

    Returns
    -------
    float
        ``a^3 b^3 / (3 EI l^3)`` (m/N).
    """
    xs = line.x_nodes
    e = min(max(int(np.searchsorted(xs, x, side="right")) - 1, 0), xs.size - 2)
    a, b = x - xs[e], xs[e + 1] - x
    return a**3 * b**3 / (3.0 * line.spec.rail_EI * (a + b) ** 3)


def planar_car(car: Car) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping of the car in its vertical plane, and its wheel positions.

    DOFs: car body bounce and pitch, front and rear bogie bounce and pitch, four wheelsets'
    bounce (z down, pitch nose up). Each suspension stage has both sides' springs.

    Parameters
    ----------
    car : Car
        The car.

    Returns
    -------
    M, K, C : numpy.ndarray
        10 x 10.
    weight : numpy.ndarray
        Gravity loads (N).
    wheels : numpy.ndarray
        ``(x from the car centre, wheelset DOF)`` of the four wheelsets, front first.
    """
    lb, lw = car.bogie_semi_spacing, car.axle_semi_spacing
    M = np.diag(
        [car.body.mass, car.body.Iy, car.bogie.mass, car.bogie.Iy, car.bogie.mass, car.bogie.Iy]
        + [car.wheelset.mass] * 4
    )
    K, C = np.zeros((10, 10)), np.zeros((10, 10))

    def spring(a, k, c):  # a: compression per DOF
        K[:] += k * np.outer(a, a)
        C[:] += c * np.outer(a, a)

    wheels = []
    for j, xb in enumerate((lb, -lb)):
        a = np.zeros(10)
        a[0], a[1], a[2 + 2 * j] = 1.0, -xb, -1.0  # body point over bogie j, less the bogie
        spring(a, 2 * car.secondary.kz, 2 * car.secondary.cz)
        for i, xw in enumerate((lw, -lw)):
            w = 6 + 2 * j + i
            a = np.zeros(10)
            a[2 + 2 * j], a[3 + 2 * j], a[w] = 1.0, -xw, -1.0
            spring(a, 2 * car.primary.kz, 2 * car.primary.cz)
            wheels.append((xb + xw, w))
    weight = GRAVITY * np.diag(M).copy()
    weight[[1, 3, 5]] = 0.0
    return M, K, C, weight, np.array(wheels)


def wheel_force(approach: float, flexibility: float, k_contact: float, hertz_G: float | None):
    """A wheel's force and its derivative for an approach of wheel and rail nodes (m).

    The contact spring in series with the rail element's own flexibility ``beta``: linear,
    ``P = approach / (1 / k + beta)``; Hertz, ``G P^(2/3) + beta P = approach`` for a
    positive approach, ``P = 0`` otherwise (the wheel in the air).

    Parameters
    ----------
    approach : float
        Wheel displacement less the rail's nodal interpolation less the rail height (m).
    flexibility : float
        ``beta`` of :func:`element_flexibility` (m/N).
    k_contact : float
        Linear contact stiffness (N/m), used when ``hertz_G`` is None.
    hertz_G : float or None
        Hertz constant ``G`` of ``delta = G P^(2/3)`` (m/N^(2/3)).

    Returns
    -------
    force, slope : float
        ``P`` (N) and ``dP / d approach`` (N/m).
    """
    if hertz_G is None:
        k = 1.0 / (1.0 / k_contact + flexibility)
        return k * approach, k
    if approach <= 0.0:
        return 0.0, 0.0
    u = np.sqrt(approach / hertz_G)  # u = P^(1/3), Newton on G u^2 + beta u^3 = approach
    for _ in range(50):
        step = (hertz_G * u**2 + flexibility * u**3 - approach) / (
            2 * hertz_G * u + 3 * flexibility * u**2
        )
        u -= step
        if abs(step) < 1e-15 * u:
            break
    return u**3, 1.0 / (2.0 / 3.0 * hertz_G / u + flexibility)


def passage(
    line: Line,
    car: Car,
    k_contact: float,
    speed: float,
    x_first: float,
    dt: float,
    steps: int,
    hertz_G: float | None = None,
    rail_height: Callable[[float], float] | None = None,
    vehicle_beta: float = 0.25,
) -> dict[str, np.ndarray]:
    """The car's passage over the line from the moving static state, by a dense-free Newmark.

    Each step solves the whole system by Newton (one iteration for the linear contact).

    Parameters
    ----------
    line : ttbis_core.line.Line
        The line, both sides alike.
    car : Car
        The car.
    k_contact : float
        Wheel-rail stiffness per wheel (N/m).
    speed : float
        Speed (m/s).
    x_first : float
        First axle's position at ``t = 0`` (m).
    dt : float
        Time step (s).
    steps : int
        Steps taken.
    hertz_G : float, optional
        The Hertz constant (m/N^(2/3)): the non-linear law with lift-off instead of
        ``k_contact``.
    rail_height : callable, optional
        The rails' vertical irregularity at ``x`` (m, positive down), both rails alike.
    vehicle_beta : float
        Newmark's ``beta`` of the car's DOFs (1/4: the average acceleration, as the line's;
        1/12: Fox and Goodwin's).

    Returns
    -------
    dict
        ``time``, ``car.bounce`` (from the car's static equilibrium on rigid rails),
        ``bridge.mid`` (right girder at mid-span), ``contact.1`` (front right wheel, N).
    """
    nl = line.n
    Mv, Kv, Cv, wv, wheels = planar_car(car)
    n = nl + 10
    M = sparse.block_diag([line.M, sparse.csr_matrix(Mv)]).tocsc()
    C = sparse.block_diag([line.C, sparse.csr_matrix(Cv)]).tocsc()
    K0 = sparse.block_diag([line.K, sparse.csr_matrix(Kv)]).tocsc()
    f = np.concatenate([np.zeros(nl), wv])
    lead = wheels[0, 0]
    gdofs, gw = line.probe("bridge.right.mid")
    height = rail_height or (lambda x: 0.0)

    def contacts(t):
        """Contact vectors (columns), each wheel's flexibility and rail height at ``t``."""
        rows, cols, vals, beta, r = [], [], [], np.zeros(8), np.zeros(8)
        for c, (xw, dof) in enumerate(wheels):
            x = x_first + (xw - lead) + speed * t
            for s, side in enumerate(("right", "left")):
                col = 2 * c + s
                rows.append(nl + int(dof))
                cols.append(col)
                vals.append(1.0)
                r[col] = height(x)
                if line.x_nodes[0] < x < line.x_nodes[-1]:
                    dofs, N = hermite(line, side, x)
                    rows += list(dofs)
                    cols += [col] * 4
                    vals += list(-N)
                    beta[col] = element_flexibility(line, x)
        return sparse.csc_matrix((vals, (rows, cols)), shape=(n, 8)), beta, r

    def forces(A, beta, r, y):
        laws = [
            wheel_force(d, b, k_contact, hertz_G) for d, b in zip(A.T @ y - r, beta, strict=True)
        ]
        return np.array([p for p, _ in laws]), np.array([k for _, k in laws])

    def newton(S, rhs, A, beta, r, y):
        """Solve ``S y + A P(y) = rhs`` from ``y``."""
        for _ in range(50):
            P, k = forces(A, beta, r, y)
            residual = S @ y + A @ P - rhs
            step = splinalg.splu((S + A @ sparse.diags(k) @ A.T).tocsc()).solve(residual)
            y = y - step
            if np.max(np.abs(step)) <= 1e-13 * max(np.max(np.abs(y)), 1e-30):
                break
        return y

    # the car on rigid rails (its reference state) and the coupled static state
    on_rigid = sparse.csc_matrix((np.ones(8), (6 + np.arange(8) // 2, np.arange(8))), (10, 8))
    rigid = np.linalg.solve(Kv + k_contact * 2 * np.diag([0] * 6 + [1] * 4), wv)
    rigid = newton(sparse.csc_matrix(Kv), wv, on_rigid, np.zeros(8), np.zeros(8), rigid)

    def static(t):
        A, beta, r = contacts(t)
        y = splinalg.spsolve((K0 + k_contact * A @ A.T).tocsc(), f)
        return newton(K0, f, A, beta, r, y)

    # the train starts at speed: the static state moves on with the wheels (its velocity
    # by a central difference of the static states over 1e-5 of an element each way), and
    # the accelerations balance the equations of motion at t = 0
    y = static(0.0)
    tau = 1e-5 * np.min(np.diff(line.x_nodes)) / speed
    v = (static(tau) - static(-tau)) / (2 * tau)
    A, beta, r = contacts(0.0)
    residual = f - K0 @ y - A @ forces(A, beta, r, y)[0] - C @ v
    a = splinalg.splu(M).solve(residual)
    # per DOF: y1 = y~ + B dt^2 a1, v1 = v~ + dt/2 a1, y~ = y + dt v + (1/2 - B) dt^2 a,
    # v~ = v + dt/2 a; so a1 = (y1 - y~) / (B dt^2), v1 = v~ + (y1 - y~) / (2 B dt), and the
    # equations of motion at the step's end are S y1 = f + M (y~ / (B dt^2)) + C (y~ / (2 B dt)
    # - v~) with S = K + C / (2 B dt) + M / (B dt^2), B the diagonal of the DOFs' betas
    B = np.concatenate([np.full(nl, 0.25), np.full(n - nl, vehicle_beta)])
    to_acc = sparse.diags(1.0 / (B * dt**2))
    to_vel = sparse.diags(1.0 / (2.0 * B * dt))
    S = (M @ to_acc + C @ to_vel + K0).tocsc()
    out = {"time": [], "car.bounce": [], "bridge.mid": [], "contact.1": []}
    for step in range(steps + 1):
        t = step * dt
        if step:
            A, beta, r = contacts(t)
            y_pred = y + dt * v + (0.5 - B) * dt**2 * a
            v_pred = v + 0.5 * dt * a
            b = f + M @ (to_acc @ y_pred) + C @ (to_vel @ y_pred - v_pred)
            y_new = newton(S, b, A, beta, r, y)
            a_new = to_acc @ (y_new - y_pred)
            v = v_pred + 0.5 * dt * a_new
            y, a = y_new, a_new
        out["time"].append(t)
        out["car.bounce"].append(y[nl] - rigid[0])
        out["bridge.mid"].append(gw @ y[gdofs])
        out["contact.1"].append(forces(A, beta, r, y)[0][0])
    return {key: np.array(value) for key, value in out.items()}
