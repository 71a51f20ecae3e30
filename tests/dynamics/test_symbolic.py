"""An independent symbolic derivation of the planar chain, checked against both routes.

The equations are derived here from scratch with ``sympy.physics.mechanics`` (Lagrange's
method), sharing no formula with ``chainsat.dynamics.exact`` or ``chainsat.dynamics.paper``:

* inertial frame N; orbiting frame A turning at the constant rate Omega about n3; the composite
  mass centre C at R a1 on the circular orbit, mu = Omega^2 R^3;
* bodies B_0..B_N, B_0 turned by phi_0 from A and B_n by phi_n from B_(n-1) about the hinge
  axis (the paper's relative angles, Eq. 47); in-plane body-fixed l_i, c_n with both
  components (off the local vertical) and a full in-plane inertia (I12 != 0);
* B_0's mass centre placed by the paper's Eq. (14), e_0 = -(1/m) sum m_n c_0n, so the composite
  mass centre stays on the orbit (checked: sum m_p e_p = 0, and R drops out of every equation);
* gravity from the point-mass potential -mu/|R a1 + r| expanded to second order in r and
  integrated over each body (first moment zero, second moment (tr I / 2) U - I);
* kinetic energy of each RigidBody in N; loads as torques on the bodies (a hinge torque acts
  on B_n and its reaction on B_(n-1)).

Numeric random parameters (exact rationals, so cancellations are exact) are substituted before
Lagrange's equations are formed. Two scalar symbols are kept: ``off`` scales the t2 components
of every l and c, ``prod`` scales every product of inertia, so one derivation per chain length
serves the off-vertical/full-inertia chain (off = prod = 1), the principal-axis chain the paper
treats (prod = 0) and the chain aligned with the local vertical (off = prod = 0).
The fully symbolic two-body case gives Eq. (58)'s M and K in closed form (errata of Eq. 59).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy.physics import mechanics as me

import chainsat
from chainsat.dynamics import exact, paper
from chainsat.model import Body, Hinge, Orbit, Spacecraft

pytestmark = pytest.mark.slow

RTOL = 1e-9
SIZES = (1, 2, 3)


# --------------------------------------------------------------------------------------------
# The derivation
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ChainParams:
    """Parameters of one chain as sympy numbers or symbols.

    ``inertia[k] = (I11, I22, I33, I12)`` central, body frame; ``l[k]``, ``c[k]`` in-plane
    (t1, t2) body-frame components; ``l[N]`` and ``c[0]`` are not used.
    """

    m: tuple
    inertia: tuple
    l: tuple
    c: tuple
    omega: sp.Expr

    @property
    def n(self) -> int:
        return len(self.m)


@dataclass(frozen=True)
class SymbolicChain:
    """Lagrange's equations ``M phi'' = F`` in plain symbols p (phi), w (dphi/dt), loads u."""

    p: tuple
    w: tuple
    loads: tuple
    M: sp.Matrix
    F: sp.Matrix  # without loads
    F_deg: tuple  # F split by degree 0, 1, 2 in the rates w
    Q: sp.Matrix  # dF/du, generalized forces per unit load
    h: sp.Expr  # Jacobi integral sum w dL/dw - L, constants removed
    radius: sp.Symbol
    sum_me: sp.Matrix  # sum_p m_p e_p in A
    h_full: sp.Expr  # sum w dL/dw - L with its constants
    T_deg: tuple  # kinetic energy in N split by degree 0, 1, 2 in the rates w
    V: sp.Expr  # gravity potential, second order


def _plane(frame: me.ReferenceFrame, v: Sequence) -> me.Vector:
    return v[0] * frame.x + v[1] * frame.y


def derive(par: ChainParams) -> SymbolicChain:
    """Lagrange's equations of the chain from first principles (see module docstring)."""
    n = par.n
    t = me.dynamicsymbols._t
    q = me.dynamicsymbols(f"q0:{n}")
    qd = [qk.diff(t) for qk in q]
    Nf = me.ReferenceFrame("N")
    A = me.ReferenceFrame("A")
    A.orient_axis(Nf, Nf.z, par.omega * t)
    frames, prev = [], A
    for k in range(n):
        B = me.ReferenceFrame(f"B{k}")
        B.orient_axis(prev, prev.z, q[k])  # relative angle phi_k about the hinge axis
        frames.append(B)
        prev = B

    radius = sp.Symbol("R", positive=True)
    origin = me.Point("O")  # centre of the planet, fixed in N
    origin.set_vel(Nf, 0)
    centre = origin.locatenew("C", radius * A.x)
    mtot = sum(par.m)
    # c_0n = l_0 + ... + l_(n-1) + c_n (Eq. 12); e_0 from Eq. (14); e_n = e_0 + c_0n (Eq. 13).
    c0n = [0 * A.x]
    chain = 0 * A.x
    for k in range(1, n):
        chain = chain + _plane(frames[k - 1], par.l[k - 1])
        c0n.append(chain + _plane(frames[k], par.c[k]))
    e0 = -sum((par.m[k] * c0n[k] for k in range(1, n)), 0 * A.x) / mtot
    e = [e0 + c0n[k] for k in range(n)]

    # Point-mass potential at R a1 + r, to second order in r: U0 + g.r + r.H.r / 2.
    x, y, z = sp.symbols("x y z", real=True)
    mu = par.omega**2 * radius**3
    U = -mu / sp.sqrt((radius + x) ** 2 + y**2 + z**2)
    at0 = {x: 0, y: 0, z: 0}
    U0 = U.subs(at0)
    grad = sp.Matrix([U.diff(s) for s in (x, y, z)]).subs(at0)
    hess = sp.hessian(U, (x, y, z)).subs(at0)
    eps = sp.Symbol("eps")
    r = sp.Matrix([x, y, z])
    taylor = U0 + eps * (grad.T * r)[0] + eps**2 * (r.T * hess * r)[0] / 2
    series = sp.series(U.subs({x: eps * x, y: eps * y, z: eps * z}), eps, 0, 3).removeO()
    assert sp.simplify(series - taylor) == 0

    bodies, V = [], sp.Integer(0)
    for k in range(n):
        G = centre.locatenew(f"G{k}", e[k])
        G.set_vel(Nf, G.pos_from(origin).dt(Nf))
        I11, I22, I33, I12 = par.inertia[k]
        Ik = me.inertia(frames[k], I11, I22, I33, ixy=I12)
        bodies.append(me.RigidBody(f"body{k}", G, frames[k], par.m[k], (Ik, G)))
        # Integrate U over the body: first moment about G is zero, second moment J.
        ek = e[k].to_matrix(A)
        J = (I11 + I22 + I33) / 2 * sp.eye(3) - Ik.to_matrix(A)
        V += (par.m[k] * U0 + par.m[k] * (grad.T * ek)[0]
              + (par.m[k] * (ek.T * hess * ek)[0] + (hess * J).trace()) / 2)
    sum_me = sum((par.m[k] * e[k] for k in range(n)), 0 * A.x).to_matrix(A).applyfunc(sp.expand)

    tau = sp.symbols(f"tau0:{n}")
    hinge = sp.symbols(f"hinge1:{n}") if n > 1 else ()
    loads = [(frames[k], tau[k] * A.z) for k in range(n)]
    for k in range(1, n):
        loads += [(frames[k], hinge[k - 1] * A.z), (frames[k - 1], -hinge[k - 1] * A.z)]

    kinetic = sp.expand(sum(b.kinetic_energy(Nf) for b in bodies))
    V = sp.expand(V)
    L = kinetic - V
    lm = me.LagrangesMethod(L, q, forcelist=loads, frame=Nf)
    lm.form_lagranges_equations()

    p = sp.symbols(f"p0:{n}")
    w = sp.symbols(f"w0:{n}")

    def plain(expr):  # dynamicsymbols -> plain symbols (rates first)
        expr = expr.xreplace(dict(zip(qd, w, strict=True)))
        return expr.xreplace(dict(zip(q, p, strict=True)))

    u = (*tau, *hinge)
    F_all = plain(lm.forcing).applyfunc(sp.expand)
    M = plain(lm.mass_matrix).applyfunc(sp.expand)
    Q = F_all.jacobian(u)
    F = F_all.subs(dict.fromkeys(u, 0))
    s = sp.Symbol("s")

    def by_degree(expr: sp.Matrix) -> tuple:  # parts of degree 0, 1, 2 in the rates
        scaled = expr.xreplace({wk: s * wk for wk in w}).applyfunc(sp.expand)
        parts = tuple(scaled.applyfunc(lambda f, k=k: f.coeff(s, k)) for k in range(3))
        rest = (scaled - sum((s**k * parts[k] for k in range(3)), sp.zeros(*expr.shape)))
        assert rest.applyfunc(sp.expand) == sp.zeros(*expr.shape), "degree > 2 in the rates"
        return parts

    F_deg = by_degree(F)
    T_deg = tuple(part[0] for part in by_degree(sp.Matrix([plain(kinetic)])))
    Lp = plain(L)
    h_full = sp.expand(sum(wk * Lp.diff(wk) for wk in w) - Lp)
    h = sp.expand(h_full - h_full.subs(dict.fromkeys((*p, *w), 0)))
    return SymbolicChain(p, w, u, M, F, F_deg, Q, h, radius, sum_me, h_full, T_deg, plain(V))


# --------------------------------------------------------------------------------------------
# Random chains: exact rationals for sympy, the same values as floats for chainsat
# --------------------------------------------------------------------------------------------

OFF, PROD = sp.symbols("off prod")
OMEGA = sp.Rational(11, 10000)  # rad/s, about a 95 min orbit


def _rat(rng: np.random.Generator, lo: float, hi: float, den: int = 1000) -> sp.Rational:
    return sp.Rational(int(rng.integers(round(lo * den), round(hi * den) + 1)), den)


def random_params(n: int, seed: int) -> tuple[ChainParams, dict]:
    """A random chain with t2 components scaled by OFF and products of inertia by PROD.

    Returns the symbolic parameters and the raw rational values (for the chainsat model).
    """
    rng = np.random.default_rng(seed)
    raw: dict = {"m": [], "inertia": [], "l": [], "c": []}
    for k in range(n):
        raw["m"].append(_rat(rng, 1.0, 500.0))
        a, b = _rat(rng, 10.0, 1000.0), _rat(rng, 10.0, 1000.0)
        i33 = (a + b) * _rat(rng, 0.6, 1.0)
        i12 = min(a, b) * _rat(rng, -0.3, 0.3)
        raw["inertia"].append((a, b, i33, i12))
        raw["l"].append((_rat(rng, -3.0, 3.0), _rat(rng, -3.0, 3.0)) if k < n - 1 else (0, 0))
        raw["c"].append((_rat(rng, -3.0, 3.0), _rat(rng, -3.0, 3.0)) if k > 0 else (0, 0))
    par = ChainParams(
        m=tuple(raw["m"]),
        inertia=tuple((a, b, i33, PROD * i12) for a, b, i33, i12 in raw["inertia"]),
        l=tuple((v[0], OFF * v[1]) for v in raw["l"]),
        c=tuple((v[0], OFF * v[1]) for v in raw["c"]),
        omega=OMEGA,
    )
    return par, raw


def spacecraft(raw: dict, off: float, prod: float) -> Spacecraft:
    """The same chain for chainsat, with t2 arms scaled by ``off`` and I12 by ``prod``."""
    bodies = []
    for k, (m, (a, b, i33, i12), lv, cv) in enumerate(
            zip(raw["m"], raw["inertia"], raw["l"], raw["c"], strict=True)):
        tensor = np.diag([float(a), float(b), float(i33)])
        tensor[0, 1] = tensor[1, 0] = prod * float(i12)
        bodies.append(Body(f"B{k}", float(m), tensor,
                           l=(float(lv[0]), off * float(lv[1]), 0.0),
                           c=(float(cv[0]), off * float(cv[1]), 0.0)))
    hinges = tuple(Hinge() for _ in range(len(bodies) - 1))
    return Spacecraft(tuple(bodies), hinges, Orbit.from_rate(float(OMEGA)))


@dataclass(frozen=True)
class Derived:
    """One derivation, lambdified; every function takes (phi, dphi, off, prod) as needed."""

    n: int
    sym: SymbolicChain
    raw: dict
    mass: Callable
    gravity: Callable  # F of degree 0 (gravity + centrifugal), sign of the right side
    rate_jac: Callable  # dF/dw, degree-1 part is rate_jac @ w
    quadratic: Callable  # F of degree 2 in the rates
    forcing: Callable  # F, all of it
    loads: np.ndarray  # dF/du, constant
    jacobi: Callable
    stiffness0: Callable  # -dF_0/dphi at phi = 0 (function of off, prod)

    def inertia_scale(self) -> float:
        """max |M| at phi = 0 (kg m^2), the scale of the mass matrix."""
        return float(np.max(np.abs(self.mass(np.zeros(self.n), 1, 1))))

    def scale(self) -> float:
        """Torque (and energy) scale Omega^2 max |M|, N m, for absolute tolerances."""
        return float(OMEGA) ** 2 * self.inertia_scale()


def _lambdify(args: Sequence, expr: sp.Matrix) -> Callable:
    fn = sp.lambdify(args, expr, modules="numpy", cse=True)
    shape = expr.shape
    return lambda *a: np.array(fn(*a), dtype=float).reshape(shape)


def _column(args: Sequence, expr: sp.Matrix) -> Callable:
    fn = _lambdify(args, expr)
    return lambda *a: fn(*a)[:, 0]


@functools.cache
def derived(n: int) -> Derived:
    """The derivation for the random chain of n bodies, done once per session."""
    par, raw = random_params(n, seed=1000 + n)
    sym = derive(par)
    p, w = list(sym.p), list(sym.w)
    pw = [p, w, OFF, PROD]
    pp = [p, OFF, PROD]
    F0 = sym.F_deg[0]
    K0 = (-F0.jacobian(p)).subs(dict.fromkeys(p, 0))
    Q = np.array(sym.Q.tolist(), dtype=float)
    return Derived(
        n=n, sym=sym, raw=raw,
        mass=_lambdify(pp, sym.M),
        gravity=_column(pp, F0),
        rate_jac=_lambdify(pp, sym.F.jacobian(w).subs(dict.fromkeys(w, 0))),
        quadratic=_column(pw, sym.F_deg[2]),
        forcing=_column(pw, sym.F),
        loads=Q,
        jacobi=(lambda f: lambda *a: float(f(*a)[0]))(_column(pw, sp.Matrix([sym.h]))),
        stiffness0=_lambdify([OFF, PROD], K0),
    )


def random_state(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Large relative angles (rad) and rates comparable to Omega (rad/s)."""
    return rng.uniform(-np.pi, np.pi, n), float(OMEGA) * rng.uniform(-2.0, 2.0, n)


def assert_close(actual, desired, scale: float, what: str) -> None:
    """|actual - desired| <= RTOL * max(|desired|, scale), elementwise, with a clear message."""
    actual, desired = np.asarray(actual, float), np.asarray(desired, float)
    bound = RTOL * max(float(np.max(np.abs(desired), initial=0.0)), scale)
    err = float(np.max(np.abs(actual - desired), initial=0.0))
    assert err <= bound, f"{what}: max error {err:.3e} > {bound:.3e}\n{actual}\nvs\n{desired}"


# --------------------------------------------------------------------------------------------
# 0. Sanity of the derivation itself
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_derivation_structure(n: int) -> None:
    """Composite mass centre on the orbit (Eq. 5), R drops out of the equations, M symmetric,
    the rate coupling antisymmetric (Eqs. 43-44), constant load weights, h = T2 - T0 + V."""
    d = derived(n)
    sym = d.sym
    assert sym.sum_me == sp.zeros(3, 1)  # Eq. (5) holds identically with Eq. (14)
    for name, expr in (("M", sym.M), ("F", sym.F), ("Q", sym.Q), ("h", sym.h)):
        assert sym.radius not in expr.free_symbols, f"orbit radius left in {name}"
    assert (sym.M - sym.M.T).applyfunc(sp.expand) == sp.zeros(n, n)
    G = sym.F.jacobian(list(sym.w)).subs(dict.fromkeys(sym.w, 0))
    assert (G + G.T).applyfunc(sp.expand) == sp.zeros(n, n)
    assert not sym.Q.free_symbols  # torques enter with constant weights
    T0, _, T2 = sym.T_deg
    assert sp.expand(sym.h_full - (T2 - T0 + sym.V)) == 0  # h = T2 - T0 + V


# --------------------------------------------------------------------------------------------
# 1. Full equations against route 2 (exact.planar_terms) in relative angles
# --------------------------------------------------------------------------------------------

def _route2(sc: Spacecraft, phi: np.ndarray, dphi: np.ndarray):
    model = exact.PlanarModel.from_arrays(sc.arrays)
    T = exact.relative_to_absolute(sc.n_bodies)
    return model, T, exact.planar_terms(model, T @ phi, T @ dphi)


angles = st.floats(-np.pi, np.pi, allow_nan=False)
rates = st.floats(-2.0, 2.0, allow_nan=False)


@pytest.mark.parametrize("n", SIZES)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_full_equations_match_exact(n: int, data: st.DataObject) -> None:
    """M, gyroscopic, quadratic and gravity terms equal T^T(exact terms) T, off-vertical chain
    with full in-plane inertia, at large angles and rates up to 2 Omega."""
    d = derived(n)
    phi = np.array(data.draw(st.lists(angles, min_size=n, max_size=n), label="phi"))
    dphi = float(OMEGA) * np.array(data.draw(st.lists(rates, min_size=n, max_size=n),
                                             label="dphi/Omega"))
    ddphi = float(OMEGA) ** 2 * np.array(data.draw(st.lists(rates, min_size=n, max_size=n),
                                                   label="ddphi/Omega^2"))
    sc = spacecraft(d.raw, 1.0, 1.0)
    _, T, terms = _route2(sc, phi, dphi)
    Is = d.inertia_scale()
    assert_close(d.mass(phi, 1, 1), T.T @ terms.M @ T, Is, "mass matrix")
    assert_close(-d.rate_jac(phi, 1, 1), T.T @ terms.gyro @ T, Is * float(OMEGA), "gyroscopic")
    assert_close(-d.quadratic(phi, dphi, 1, 1), T.T @ terms.quadratic, d.scale(), "quadratic")
    assert_close(-d.gravity(phi, 1, 1), T.T @ terms.gravity, d.scale(), "gravity")
    lhs = d.mass(phi, 1, 1) @ ddphi - d.forcing(phi, dphi, 1, 1)
    rhs = T.T @ (terms.M @ T @ ddphi + terms.gyro @ T @ dphi + terms.quadratic + terms.gravity)
    assert_close(lhs, rhs, d.scale(), "full equations")


# --------------------------------------------------------------------------------------------
# 2. The paper's nonlinear Eq. (45) = symbolic equations without the terms quadratic in rates
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_eq45_matches_symbolic_without_quadratic_terms(n: int) -> None:
    """paper.eq45_matrices (M = I'^33, G = Omega lambda', f = -3 Omega^2 I''^12) and
    paper.eq45_residual against the symbolic equations minus their degree-2 rate part.

    Off-vertical chain, principal body axes (Eq. 52 uses I^11 - I^22 only)."""
    d = derived(n)
    sc = spacecraft(d.raw, 1.0, 0.0)
    rng = np.random.default_rng(45 + n)
    Is = d.inertia_scale()
    for _ in range(6):
        phi, dphi = random_state(rng, n)
        ddphi = float(OMEGA) ** 2 * rng.uniform(-2.0, 2.0, n)
        u = rng.uniform(-1.0, 1.0, 2 * n - 1) * d.scale()
        Mp, Gp, fp = paper.eq45_matrices(sc.arrays, phi)
        Ms, Gs, fs = d.mass(phi, 1, 0), -d.rate_jac(phi, 1, 0), -d.gravity(phi, 1, 0)
        assert_close(Mp, Ms, Is, f"Eq. (45) mass matrix I'^33 at phi={phi!r}")
        assert_close(Gp, Gs, Is * float(OMEGA), f"Eq. (45) Omega lambda' at phi={phi!r}")
        assert_close(fp, fs, d.scale(), f"Eq. (45) -3 Omega^2 I''^12 at phi={phi!r}")
        # The whole of Eq. (45) with loads: forcing minus its part quadratic in the rates.
        without_quadratic = d.forcing(phi, dphi, 1, 0) - d.quadratic(phi, dphi, 1, 0)
        symbolic = Ms @ ddphi - without_quadratic - d.loads @ u
        hinge = np.concatenate([[0.0], u[n:]])
        residual = paper.eq45_residual(sc.arrays, phi, dphi, ddphi, u[:n], hinge)
        assert_close(residual, symbolic, d.scale(), "Eq. (45) residual")


@pytest.mark.parametrize("n", SIZES)
def test_eq52_needs_product_of_inertia_term(n: int) -> None:
    """Eq. (52) writes I_0q^12 for principal axes ((I^11 - I^22) s c). With a product of
    inertia I^12 the (1,2) element of R I R^T gains I^12 (cos^2 - sin^2) per body; with that
    term added the paper's f equals the symbolic gravity terms, without it it does not."""
    d = derived(n)
    sc = spacecraft(d.raw, 1.0, 1.0)
    i12 = np.array([float(i[3]) for i in d.raw["inertia"]])
    T = exact.relative_to_absolute(n)
    rng = np.random.default_rng(52 + n)
    for _ in range(4):
        phi, _ = random_state(rng, n)
        _, _, f_printed = paper.eq45_matrices(sc.arrays, phi)
        term = i12 * np.cos(2.0 * (T @ phi))  # body n's addition to I_0q^12 for q <= n
        f_full = f_printed - 3.0 * float(OMEGA) ** 2 * (T.T @ term)
        assert_close(f_full, -d.gravity(phi, 1, 1), d.scale(), "Eq. (52) with I^12")
        gap = np.max(np.abs(f_printed + d.gravity(phi, 1, 1)))
        assert gap > 1e3 * RTOL * d.scale(), "I^12 term should matter for this chain"


# --------------------------------------------------------------------------------------------
# 3. Linearization about phi = 0 for a chain on the local vertical
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_linearization_on_local_vertical(n: int) -> None:
    """Symbolic Jacobian of the gravity terms at phi = 0 vs 3 Omega^2 paper.stiffness_K (Eq. 55)
    and linearize(sc).K; the mass matrix vs Eq. (57a)'s M and lin.M; lin.G = 0 (Eq. 44)."""
    d = derived(n)
    sc = spacecraft(d.raw, 0.0, 0.0)
    K_sym = d.stiffness0(0, 0)
    scale = d.scale()
    assert_close(3.0 * float(OMEGA) ** 2 * paper.stiffness_K(sc.arrays), K_sym, scale,
                 "3 Omega^2 K of Eq. (55)")
    lin = chainsat.linearize(sc, warn=False)
    np.testing.assert_array_equal(lin.phi_eq, np.zeros(n))
    assert_close(lin.K, K_sym, scale, "linearize(sc).K")
    assert_close(lin.K_gravity, K_sym, scale, "linearize(sc).K_gravity")
    M0 = d.mass(np.zeros(n), 0, 0)
    M57, K57 = paper.linear_model_57(sc.arrays)
    Is = d.inertia_scale()
    assert_close(M57, M0, Is, "M of Eq. (57a)")
    assert_close(K57, K_sym, scale, "3 Omega^2 K of Eq. (57a)")
    assert_close(lin.M, M0, Is, "linearize(sc).M")
    assert_close(lin.G, -d.rate_jac(np.zeros(n), 0, 0), Is * float(OMEGA), "linearize(sc).G")
    assert_close(d.gravity(np.zeros(n), 0, 0), np.zeros(n), scale, "phi = 0 is an equilibrium")


# --------------------------------------------------------------------------------------------
# 4. Jacobi integral
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_jacobi_integral_differences(n: int) -> None:
    """h = sum dphi dL/ddphi - L (= T2 - T0 + V) vs exact.jacobi_integral, up to a constant."""
    d = derived(n)
    sc = spacecraft(d.raw, 1.0, 1.0)
    model = exact.PlanarModel.from_arrays(sc.arrays)
    T = exact.relative_to_absolute(n)
    rng = np.random.default_rng(4 + n)
    states = [random_state(rng, n) for _ in range(6)]
    h_sym = np.array([d.jacobi(phi, dphi, 1, 1) for phi, dphi in states])
    h_ex = np.array([exact.jacobi_integral(model, T @ phi, T @ dphi) for phi, dphi in states])
    energy = d.scale()  # J per rad^2
    assert_close(h_ex[1:] - h_ex[0], h_sym[1:] - h_sym[0], energy, "Jacobi integral differences")


# --------------------------------------------------------------------------------------------
# 5. Generalized forces of body and hinge torques
# --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("n", SIZES)
def test_generalized_forces(n: int) -> None:
    """Generalized forces of torques G_E^p on the bodies and G_H^(n-1,n) at the hinges (equal and
    opposite on B_n, B_(n-1)) vs T^T exact.generalized_forces, the paper's right sides
    G_ET^m + G_H^(m-1,m) (Eqs. 37, 39, 56c, 57b) and linearize(sc).B."""
    d = derived(n)
    sc = spacecraft(d.raw, 1.0, 1.0)
    T = exact.relative_to_absolute(n)
    lin = chainsat.linearize(sc, phi=np.zeros(n), warn=False)
    rng = np.random.default_rng(5 + n)
    for _ in range(4):
        body = rng.uniform(-1.0, 1.0, n)
        hinge = np.concatenate([[rng.uniform(-1.0, 1.0)], rng.uniform(-1.0, 1.0, n - 1)])
        u = np.concatenate([body, hinge[1:]])
        q_sym = d.loads @ u
        assert_close(T.T @ exact.generalized_forces(body, hinge), q_sym, 1.0, "route 2 Q_phi")
        rhs = paper.total_external_torques(body)  # G_ET^m = sum_{n >= m} G_E^n, Eqs. 37, 39
        rhs[1:] += hinge[1:]  # + G_H^(m-1,m), Eq. (56c)
        assert_close(rhs, q_sym, 1.0, "paper right sides, Eq. (57b)")
        assert_close(lin.B @ u, q_sym, 1.0, "linearize(sc).B")
    # and the loads do not depend on the state: Q is a constant matrix
    assert d.loads.shape == (n, 2 * n - 1)


# --------------------------------------------------------------------------------------------
# Two bodies, fully symbolic: Eq. (58)-(59)
# --------------------------------------------------------------------------------------------

TB = sp.symbols("m0 m1", positive=True)
TB_L = sp.symbols("l0 c1", real=True)
TB_I0 = sp.symbols("I0_11 I0_22 I0_33", positive=True)
TB_I1 = sp.symbols("I1_11 I1_22 I1_33", positive=True)
TB_OMEGA = sp.Symbol("Omega", positive=True)


@functools.cache
def two_body_linear() -> tuple[sp.Matrix, sp.Matrix]:
    """M and K (dimensionless, physical stiffness 3 Omega^2 K) of Eq. (58), derived."""
    m0, m1 = TB
    l0, c1 = TB_L
    par = ChainParams(m=(m0, m1), inertia=((*TB_I0, 0), (*TB_I1, 0)),
                      l=((l0, 0), (0, 0)), c=((0, 0), (c1, 0)), omega=TB_OMEGA)
    sym = derive(par)
    at0 = dict.fromkeys(sym.p, 0)
    M = sym.M.subs(at0).applyfunc(sp.factor)
    K = (-sym.F_deg[0].jacobian(list(sym.p)).subs(at0) / (3 * TB_OMEGA**2)).applyfunc(sp.factor)
    return M, K


def _eq59(fn: Callable) -> tuple[sp.Matrix, sp.Matrix]:
    M, K = fn(*TB, *TB_L, TB_I0, TB_I1)
    return sp.Matrix(M.tolist()), sp.Matrix(K.tolist())


def _zero(expr: sp.Matrix) -> bool:
    return expr.applyfunc(sp.simplify) == sp.zeros(*expr.shape)


def test_two_body_mass_matrix_as_printed() -> None:
    """The printed M of Eq. (59) (I'^33_00, I'^33_10, I'^33_11) is right."""
    M, _ = two_body_linear()
    M59, _ = _eq59(paper.two_body_eq59)
    assert _zero(M - M59)
    m0, m1 = TB
    l0, c1 = TB_L
    red = m0 * m1 / (m0 + m1)
    expected = sp.Matrix([[TB_I0[2] + TB_I1[2] + red * (l0 + c1) ** 2,
                           TB_I1[2] + red * c1 * (l0 + c1)],
                          [TB_I1[2] + red * c1 * (l0 + c1), TB_I1[2] + red * c1**2]])
    assert _zero(M - expected)


def test_two_body_stiffness_erratum() -> None:
    """K of Eq. (59) as printed is wrong in K00, K01 and K11 by the same m0 m1 c1 (l0 + c1)/m;
    the derived K equals paper.two_body_corrected:

    K00 = (I0^22 - I0^11) + (I1^22 - I1^11) + m0 m1 (l0 + c1)^2 / m,
    K01 = K11 = (I1^22 - I1^11) + m0 m1 c1 (l0 + c1) / m.
    """
    _, K = two_body_linear()
    _, K59 = _eq59(paper.two_body_eq59)
    _, Kc = _eq59(paper.two_body_corrected)
    assert _zero(K - Kc)
    m0, m1 = TB
    l0, c1 = TB_L
    missing = m0 * m1 * c1 * (l0 + c1) / (m0 + m1)
    assert _zero(K - K59 - missing * sp.ones(2, 2))
