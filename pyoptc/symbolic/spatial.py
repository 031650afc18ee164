"""Spatial algebra on CasADi scalars: the twin of cpp/include/pyoptc/spatial/*.hpp. Value types and
their products only: it must not know about models or joints.

Featherstone's form, the same names and formulas as the C++ core:

- ``Motion(w, v)``: angular part w [rad/s], linear part v [m/s] of the body-fixed point at the
  coordinate origin.
- ``Force(n, f)``: moment n [N m] about the coordinate origin, force f [N].
- ``Transform(E, r)``: Pluecker transform from frame A to frame B; E rotates A coordinates into
  B coordinates, r [m] is the origin of B in A coordinates.
- ``Inertia(m, h, Io)``: mass m [kg], first moment h = m c [kg m], rotational inertia Io about
  the origin [kg m^2].
- ``ArticulatedInertia``: symmetric 6x6 acting on (w, v), blocks [P Q; Q^T R].

Every component is a scalar of :mod:`pyoptc.symbolic.algebra` (a float or a casadi.SX 1x1),
so numeric model parameters fold into the graph at build time. Objects are immutable.
"""

from __future__ import annotations

from . import algebra as al
from .algebra import ZERO3, IDENTITY3


class Motion:
    __slots__ = ("w", "v")

    def __init__(self, w=ZERO3, v=ZERO3):
        self.w = tuple(w)  # angular [rad/s]
        self.v = tuple(v)  # linear  [m/s]

    @staticmethod
    def Zero():
        return Motion()

    def __add__(self, o):
        return Motion(al.vadd(self.w, o.w), al.vadd(self.v, o.v))

    def __sub__(self, o):
        return Motion(al.vsub(self.w, o.w), al.vsub(self.v, o.v))

    def __mul__(self, s):
        return Motion(al.vscale(s, self.w), al.vscale(s, self.v))

    def to_vector(self):
        """[linear; angular] (6 scalars), the order used at the Python boundary."""
        return self.v + self.w


class Force:
    __slots__ = ("n", "f")

    def __init__(self, n=ZERO3, f=ZERO3):
        self.n = tuple(n)  # moment [N m]
        self.f = tuple(f)  # force  [N]

    @staticmethod
    def Zero():
        return Force()

    def __add__(self, o):
        return Force(al.vadd(self.n, o.n), al.vadd(self.f, o.f))

    def __sub__(self, o):
        return Force(al.vsub(self.n, o.n), al.vsub(self.f, o.f))

    def __mul__(self, s):
        return Force(al.vscale(s, self.n), al.vscale(s, self.f))

    def to_vector(self):
        """[force; moment] (6 scalars), the order used at the Python boundary."""
        return self.f + self.n

    @staticmethod
    def from_vector(x):
        """From [fx, fy, fz, tx, ty, tz]."""
        return Force(x[3:6], x[0:3])


def cross(m, x):
    """m x x: crm(m) for a Motion x, crf(m) = m x* for a Force x."""
    if isinstance(x, Motion):
        return Motion(al.cross(m.w, x.w), al.vadd(al.cross(m.w, x.v), al.cross(m.v, x.w)))
    return Force(al.vadd(al.cross(m.w, x.n), al.cross(m.v, x.f)), al.cross(m.w, x.f))


def dot(m, f):
    """Power m . f [W] of a Motion and a Force."""
    return al.add(al.dot(m.w, f.n), al.dot(m.v, f.f))


class Transform:
    """Pluecker transform A -> B:  X m = (E w, E (v - r x w)),  X* f = (E (n - r x f), E f)."""

    __slots__ = ("E", "r")

    def __init__(self, E=IDENTITY3, r=ZERO3):
        self.E = tuple(tuple(row) for row in E)
        self.r = tuple(r)

    @staticmethod
    def Identity():
        return Transform()

    @staticmethod
    def from_pose(R, p):
        """From the pose (R, p) of B in A."""
        return Transform(al.transpose(R), p)

    def apply(self, x):
        """Motion or Force from A to B coordinates."""
        E, r = self.E, self.r
        if isinstance(x, Motion):
            return Motion(al.matvec(E, x.w), al.matvec(E, al.vsub(x.v, al.cross(r, x.w))))
        return Force(al.matvec(E, al.vsub(x.n, al.cross(r, x.f))), al.matvec(E, x.f))

    def rotate(self, x):
        """E x: a 3-vector from A to B coordinates."""
        return al.matvec(self.E, x)

    def apply_inverse(self, m):
        """Motion from B to A coordinates: (E^T w, E^T v + r x E^T w)."""
        w = al.tmatvec(self.E, m.w)
        return Motion(w, al.vadd(al.tmatvec(self.E, m.v), al.cross(self.r, w)))

    def apply_transpose(self, f):
        """Force from B to A coordinates: (E^T n + r x E^T f, E^T f)."""
        fA = al.tmatvec(self.E, f.f)
        return Force(al.vadd(al.tmatvec(self.E, f.n), al.cross(self.r, fA)), fA)

    def point_to_parent(self, pB):
        """Point with B coordinates pB, in A coordinates: r + E^T pB."""
        return al.vadd(self.r, al.tmatvec(self.E, pB))

    def __mul__(self, X_AB):
        """(X_BC * X_AB) : A -> C."""
        X_AB = X_AB.evaluated()
        return Transform(al.matmul(self.E, X_AB.E), al.vadd(X_AB.r, al.tmatvec(X_AB.E, self.r)))

    def evaluated(self):
        return self

    def rotation(self):
        """Orientation of B in A (3x3) = E^T."""
        return al.transpose(self.E)

    def pose(self):
        """Homogeneous pose of B in A, 4x4 nested tuples."""
        R = self.rotation()
        return tuple(R[i] + (self.r[i],) for i in range(3)) + ((0.0, 0.0, 0.0, 1.0),)


class Product:
    """X_BC * X_AB kept as its two factors (A -> C), applied one after the other.

    Made by :func:`compose` when that is cheaper than the product: the transform of a body,
    Xup = XJ(q) Xtree, has a numeric factor Xtree and a joint factor with few symbolic
    entries. ``evaluated()`` gives the product as one Transform."""

    __slots__ = ("X_BC", "X_AB", "_X")

    def __init__(self, X_BC, X_AB):
        self.X_BC, self.X_AB, self._X = X_BC, X_AB, None

    def apply(self, x):
        return self.X_BC.apply(self.X_AB.apply(x))

    def rotate(self, x):
        return self.X_BC.rotate(self.X_AB.rotate(x))

    def apply_inverse(self, m):
        return self.X_AB.apply_inverse(self.X_BC.apply_inverse(m))

    def apply_transpose(self, f):
        return self.X_AB.apply_transpose(self.X_BC.apply_transpose(f))

    def evaluated(self):
        if self._X is None:
            self._X = self.X_BC * self.X_AB
        return self._X

    def __mul__(self, X):
        return self.evaluated() * X

    @property
    def E(self):
        return self.evaluated().E

    @property
    def r(self):
        """Origin of C in A coordinates, r_AB + E_AB^T r_BC (without forming E)."""
        return self.X_AB.point_to_parent(self.X_BC.r)

    def point_to_parent(self, pB):
        return self.evaluated().point_to_parent(pB)

    def rotation(self):
        return self.evaluated().rotation()

    def pose(self):
        return self.evaluated().pose()


def compose(X_BC, X_AB):
    """X_BC * X_AB as one Transform or, when applying the factors in turn costs fewer operations
    (counted on the entries: zeros, ones and numbers), as a Product. Same value either way."""
    X = X_BC * X_AB
    two_stage = al.apply_cost(X_BC.E) + al.apply_cost(X_AB.E)
    one_stage = al.apply_cost(X.E) + al.matmul_cost(X_BC.E, X_AB.E) / 4.0  # formed once, applied ~4 times
    return X if one_stage <= two_stage else Product(X_BC, X_AB)


class Inertia:
    """Rigid-body inertia about the frame origin:  I m = (Io w + h x v,  m v - h x w)."""

    __slots__ = ("m", "h", "Io")

    def __init__(self, m=0.0, h=ZERO3, Io=((0.0,) * 3,) * 3):
        self.m = m
        self.h = tuple(h)
        self.Io = tuple(tuple(row) for row in Io)

    def __mul__(self, a):
        return Force(
            al.vadd(al.matvec(self.Io, a.w), al.cross(self.h, a.v)),
            al.vsub(al.vscale(self.m, a.v), al.cross(self.h, a.w)),
        )

    def __add__(self, o):
        return Inertia(al.add(self.m, o.m), al.vadd(self.h, o.h), al.sym_add(self.Io, o.Io))

    def bias(self, w):
        """Velocity-product force (w x Io w, w x (w x h)) for the angular velocity w.

        With the classical acceleration a_c = a + (0, w x v) of the origin (see rnea.py),
        I a + v x* I v = I a_c + (w x Io w, w x (w x h)): the linear velocity drops out. Built
        as numeric quadratic forms in the products w_j w_k when that is cheaper (diagonal or
        symmetric inertias: equal moments cancel exactly), else as cross products."""
        Qn, Qf = _bias_forms(self)
        if al.forms_cost(Qn + Qf) < al.apply_cost(self.Io) + 18 + _cross_cost(self.h):
            W = al.Monomials(w)
            return Force(W.forms(Qn), W.forms(Qf))
        return Force(al.cross(w, al.matvec(self.Io, w)), al.cross(w, al.cross(w, self.h)))


def centripetal(w, r):
    """w x (w x r) [m/s^2] (numeric r: a quadratic form in w, as in Inertia.bias)."""
    if all(al.is_number(x) for x in r):
        Q = _centripetal_forms(r)
        if al.forms_cost(Q) < 9 + _cross_cost(r):
            return al.Monomials(w).forms(Q)
    return al.cross(w, al.cross(w, r))


def _cross_cost(x):
    """Operations of w x x for a symbolic w and a numeric x."""
    if not all(al.is_number(c) for c in x):
        return 9
    return al.apply_cost(al.skew(x))


def _centripetal_forms(r):
    """Coefficients of (w x (w x r))_i = sum_j r_j w_j w_i - r_i w_j w_j."""
    Q = [{} for _ in range(3)]
    for i in range(3):
        for j in range(3):
            al.add_term(Q[i], i, j, r[j])
            al.add_term(Q[i], j, j, -r[i])
    return Q


class ArticulatedInertia:
    """Articulated-body inertia, a symmetric 6x6 M acting on (w, v):
    IA = [P Q; Q^T R]  ->  f_ang = P w + Q v,  f_lin = Q^T w + R v.

    M is a 6-tuple of 6-tuples whose mirrored entries are the same node."""

    __slots__ = ("M",)

    def __init__(self, M):
        self.M = M

    @staticmethod
    def from_inertia(I):
        hx = al.skew(I.h)
        Io, m = I.Io, I.m
        return ArticulatedInertia.from_blocks(Io, hx, ((m, 0.0, 0.0), (0.0, m, 0.0), (0.0, 0.0, m)))

    @staticmethod
    def from_blocks(P, Q, R):
        """From the upper-left P (symmetric), upper-right Q and lower-right R (symmetric)."""
        return ArticulatedInertia(
            tuple(P[i] + Q[i] for i in range(3))
            + tuple(tuple(Q[j][i] for j in range(3)) + R[i] for i in range(3))
        )

    def blocks(self):
        M = self.M
        return (tuple(M[i][0:3] for i in range(3)), tuple(M[i][3:6] for i in range(3)),
                tuple(M[i][3:6] for i in range(3, 6)))

    def __mul__(self, a):
        x = a.w + a.v
        y = tuple(al.dot(row, x) for row in self.M)
        return Force(y[0:3], y[3:6])

    def __add__(self, o):
        return ArticulatedInertia(_sym6(lambda i, j: al.add(self.M[i][j], o.M[i][j])))

    def subtract_outer(self, U, Dinv):
        """IA - U Dinv U^T for the columns U (list of nj Forces) and the symmetric nj x nj Dinv."""
        u = [F.n + F.f for F in U]
        W = [tuple(al.total(al.mul(Dinv[k][l], u[l][a]) for l in range(len(u))) for a in range(6))
             for k in range(len(u))]  # (U Dinv)^T, one row per column of U
        return ArticulatedInertia(
            _sym6(lambda i, j: al.sub(self.M[i][j], al.total(al.mul(u[k][i], W[k][j]) for k in range(len(u)))))
        )


def _bias_forms(I):
    """Coefficients {(j, k): c} (j <= k) of w x (Io w) and w x (w x h), per component, exactly."""
    Io, h = I.Io, I.h
    eps = {(0, 1, 2): 1.0, (1, 2, 0): 1.0, (2, 0, 1): 1.0, (0, 2, 1): -1.0, (2, 1, 0): -1.0, (1, 0, 2): -1.0}
    Qn = [{} for _ in range(3)]
    for (i, j, l), e in eps.items():  # (w x Io w)_i = sum e_ijl w_j Io_lk w_k
        for k in range(3):
            al.add_term(Qn[i], j, k, e * Io[l][k])
    return Qn, _centripetal_forms(h)


def _sym6(upper):
    M = [[None] * 6 for _ in range(6)]
    for i in range(6):
        for j in range(i, 6):
            M[i][j] = M[j][i] = upper(i, j)
    return tuple(tuple(row) for row in M)


def transform_to_parent(X, I):
    """X^T I X: an Inertia or ArticulatedInertia given in B coordinates, in A coordinates (X: A -> B)."""
    if isinstance(X, Product):
        return transform_to_parent(X.X_AB, transform_to_parent(X.X_BC, I))
    E, r = X.E, X.r
    if isinstance(I, Inertia):
        h = al.tmatvec(E, I.h)
        Io = al.congruence(E, I.Io)
        # Io' = Io - ([r]x[h]x + [h]x[r]x + m [r]x[r]x), with [a]x[b]x = b a^T - (a.b) 1
        diagonal = al.add(al.mul(2.0, al.dot(r, h)), al.mul(I.m, al.dot(r, r)))
        shift = al.symmetric(lambda i, j: al.sub(
            al.total((al.mul(h[i], r[j]), al.mul(r[i], h[j]), al.mul(I.m, al.mul(r[i], r[j])))),
            diagonal if i == j else 0.0))
        return Inertia(I.m, al.vadd(h, al.vscale(I.m, r)), al.symmetric(lambda i, j: al.sub(Io[i][j], shift[i][j])))
    # Rotate every block by E, then shift by r:  R' = R,  Q' = Q + rx R,
    # P' = P - Q rx + rx Q^T - rx R rx,  with rx M column-wise r x M[:, j] and M rx = -(rx M^T)^T.
    P, Q, R = I.blocks()
    P, Q, R = al.congruence(E, P), al.congruence_full(E, Q), al.congruence(E, R)
    rxR = _cross_columns(r, R)
    rxQt = _cross_columns(r, al.transpose(Q))  # = -(Q rx)^T
    Qp = al.madd(Q, rxR)
    rxRrx = _cross_columns(r, al.transpose(rxR))  # = -(rx R rx)^T
    Pp = al.symmetric(lambda i, j: al.total((P[i][j], rxQt[i][j], rxQt[j][i], rxRrx[j][i])))
    return ArticulatedInertia.from_blocks(Pp, Qp, R)


def _cross_columns(r, M):
    """[r]x M, column by column: r x M[:, j]."""
    columns = [al.cross(r, (M[0][j], M[1][j], M[2][j])) for j in range(3)]
    return tuple(tuple(columns[j][i] for j in range(3)) for i in range(3))
