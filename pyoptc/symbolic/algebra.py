"""Exact entrywise arithmetic on mixed numeric / symbolic scalars: the building blocks of the
mirror's expressions, which must not know about models, joints or CasADi Functions.

A *scalar* is either a Python ``float`` (a model parameter, known when the graph is built)
or a ``casadi.SX`` 1x1 expression. Products and sums fold numbers at build time and skip
exact zeros, ones and minus ones, so a numeric model parameter costs an instruction only
where it really multiplies a symbol. Nothing is approximated: an entry of 1e-12 is multiplied
like any other and the graph evaluates to the value of the dense formula (up to round-off; the
two places that recognize round-off as an exact zero say so: add_term and model._rotation).

A 3-vector is a tuple of 3 scalars; a 3x3 matrix is a tuple of 3 rows. Symmetric results
are built from their upper triangle and mirrored (the same node on both sides).
"""

from __future__ import annotations

import math

import casadi as cs

ZERO3 = (0.0, 0.0, 0.0)
IDENTITY3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def is_number(x) -> bool:
    return isinstance(x, float)


def number(x) -> float:
    """A model parameter as a plain float (numpy scalars, ints)."""
    return float(x)


# --------------------------------------------------------------------------- scalars


def mul(a, b):
    if isinstance(a, float):
        if isinstance(b, float):
            return a * b
        if a == 0.0:
            return 0.0
        if a == 1.0:
            return b
        if a == -1.0:
            return -b
        return a * b
    if isinstance(b, float):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
        if b == -1.0:
            return -a
    return a * b


def add(a, b):
    if isinstance(a, float) and a == 0.0:
        return b
    if isinstance(b, float) and b == 0.0:
        return a
    return a + b


def sub(a, b):
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return -b
    return a - b


def neg(a):
    if isinstance(a, float):
        return -a if a != 0.0 else 0.0
    return -a


def div(a, b):
    if isinstance(a, float) and a == 0.0:
        return 0.0
    if isinstance(b, float) and b == 1.0:
        return a
    return a / b


def total(terms):
    """Sum of scalars, numbers first folded together, zeros skipped."""
    acc = 0.0
    for t in terms:
        acc = add(acc, t)
    return acc


def combination(terms):
    """sum c_k x_k for numeric c_k and symbolic x_k, grouping equal |c_k|: c (x_1 - x_2 + ...)."""
    groups = {}
    for c, x in terms:
        if c != 0.0:
            groups.setdefault(abs(c), []).append((c > 0.0, x))
    out = 0.0
    for c, xs in groups.items():
        if not all(positive for positive, _ in xs) and not any(positive for positive, _ in xs):
            c, xs = -c, [(True, x) for _, x in xs]
        acc = 0.0
        for positive, x in xs:
            acc = add(acc, x) if positive else sub(acc, x)
        out = add(out, mul(c, acc))
    return out


def dot(x, y):
    """Sum_k x_k y_k of two equally long sequences of scalars."""
    return total(mul(a, b) for a, b in zip(x, y))


# elementary functions of a number (math) or a symbol (casadi)


def sqrt(x):
    return math.sqrt(x) if is_number(x) else cs.sqrt(x)


def sin(x):
    return math.sin(x) if is_number(x) else cs.sin(x)


def cos(x):
    return math.cos(x) if is_number(x) else cs.cos(x)


def atan2(y, x):
    return math.atan2(y, x) if is_number(y) and is_number(x) else cs.atan2(y, x)


def below(x, limit, small, large):
    """small() if x < limit else large(), for a number or a symbol (CasADi's if_else masks the branch
    not taken, a NaN derivative there included)."""
    if is_number(x):
        return small() if x < limit else large()
    return cs.if_else(x < limit, small(), large())


# --------------------------------------------------------------------------- 3-vectors


def vadd(x, y):
    return (add(x[0], y[0]), add(x[1], y[1]), add(x[2], y[2]))


def vsub(x, y):
    return (sub(x[0], y[0]), sub(x[1], y[1]), sub(x[2], y[2]))


def vneg(x):
    return (neg(x[0]), neg(x[1]), neg(x[2]))


def vscale(s, x):
    return (mul(s, x[0]), mul(s, x[1]), mul(s, x[2]))


def cross(x, y):
    return (
        sub(mul(x[1], y[2]), mul(x[2], y[1])),
        sub(mul(x[2], y[0]), mul(x[0], y[2])),
        sub(mul(x[0], y[1]), mul(x[1], y[0])),
    )


def skew(x):
    """[x]x, so that skew(x) y = cross(x, y)."""
    return ((0.0, neg(x[2]), x[1]), (x[2], 0.0, neg(x[0])), (neg(x[1]), x[0], 0.0))


# --------------------------------------------------------------------------- 3x3 matrices


def matvec(A, x):
    """A x."""
    return tuple(dot(row, x) for row in A)


def tmatvec(A, x):
    """A^T x."""
    return tuple(dot((A[0][j], A[1][j], A[2][j]), x) for j in range(3))


def transpose(A):
    return tuple(tuple(A[i][j] for i in range(3)) for j in range(3))


def matmul(A, B):
    """A B."""
    return tuple(tuple(dot(A[i], (B[0][j], B[1][j], B[2][j])) for j in range(3)) for i in range(3))


def madd(A, B):
    return tuple(tuple(add(A[i][j], B[i][j]) for j in range(3)) for i in range(3))


def symmetric(upper):
    """3x3 from a function (i, j) -> entry, evaluated for j >= i only and mirrored."""
    M = [[None] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(i, 3):
            M[i][j] = M[j][i] = upper(i, j)
    return tuple(tuple(row) for row in M)


def sym_add(A, B):
    """A + B of two symmetric matrices."""
    return symmetric(lambda i, j: add(A[i][j], B[i][j]))


def congruence(E, S):
    """E^T S E for a symmetric S (only the upper triangle is computed)."""
    SE = [[None] * 3 for _ in range(3)]  # S E, filled on demand

    def se(k, j):
        if SE[k][j] is None:
            SE[k][j] = dot(S[k], (E[0][j], E[1][j], E[2][j]))
        return SE[k][j]

    return symmetric(lambda i, j: total(mul(E[k][i], se(k, j)) for k in range(3)))


def congruence_full(E, A):
    """E^T A E for any A."""
    return matmul(transpose(E), matmul(A, E))


def apply_cost(A):
    """Operations of A x for a symbolic 3-vector x: multiplications by entries other than 0, +-1,
    and the additions of each row."""
    cost = 0
    for row in A:
        nz = [e for e in row if not (is_number(e) and e == 0.0)]
        cost += sum(1 for e in nz if not (is_number(e) and abs(e) == 1.0)) + max(len(nz) - 1, 0)
    return cost


def matmul_cost(A, B):
    """Operations of forming the symbolic entries of A B."""
    cost = 0
    for i in range(3):
        for j in range(3):
            terms = [(A[i][k], B[k][j]) for k in range(3)
                     if not ((is_number(A[i][k]) and A[i][k] == 0.0) or (is_number(B[k][j]) and B[k][j] == 0.0))]
            symbolic = [t for t in terms if not (is_number(t[0]) and is_number(t[1]))]
            if not symbolic:
                continue
            cost += sum(1 for a, b in symbolic if not any(is_number(x) and abs(x) == 1.0 for x in (a, b)))
            cost += len(terms) - 1
    return cost


def numeric_vector(x):
    return tuple(number(c) for c in x)


def numeric_matrix(A):
    return tuple(tuple(number(c) for c in row) for row in A)


def add_term(form, j, k, c):
    """form[(j, k)] += c for a quadratic form {(j <= k): coefficient}; sums that cancel to
    round-off (|sum| <= 4 eps (|a| + |b|)) are exact zeros and are removed."""
    if c == 0.0:
        return
    key = (j, k) if j <= k else (k, j)
    old = form.get(key, 0.0)
    new = old + c
    if abs(new) <= 8.9e-16 * (abs(old) + abs(c)):
        form.pop(key, None)
    else:
        form[key] = new


def forms_cost(Q):
    """Operations of evaluating the quadratic forms Q (list of {(j, k): c}) with Monomials."""
    monomials = set()
    cost = 0
    for q in Q:
        monomials.update(q)
        groups = {}
        for c in q.values():
            groups[abs(c)] = groups.get(abs(c), 0) + 1
        cost += sum(1 for c in groups if c != 1.0) + max(len(q) - 1, 0)
    return cost + len(monomials)


class Monomials:
    """Products x_j x_k of the entries of a vector of scalars, made once, on demand."""

    def __init__(self, x):
        self.x, self._m = x, {}

    def __call__(self, j, k):
        key = (j, k) if j <= k else (k, j)
        if key not in self._m:
            self._m[key] = mul(self.x[key[0]], self.x[key[1]])
        return self._m[key]

    def form(self, coefficients):
        """sum c_jk x_j x_k for {(j, k): c_jk}; terms with equal |c| share one multiplication."""
        return combination([(c, self(j, k)) for (j, k), c in sorted(coefficients.items())])

    def forms(self, Q):
        return tuple(self.form(q) for q in Q)


class SPDInverse:
    """D^-1 of a symmetric positive-definite n x n matrix of scalars, kept as D = L diag(d) L^T.

    ``inv.solve(b)`` = D^-1 b by substitution (n^2 operations); ``inv[k][l]`` an explicit entry.
    For n = 1 this is 1 / D."""

    def __init__(self, D, floor=None, singular=None):
        """floor: per pivot, the largest value that counts as singular (default 0); singular():
        the exception raised when a numeric pivot is at most its numeric floor (default a
        ValueError "not positive definite"). The pivots are kept in ``d``."""
        n = len(D)
        floor = [0.0] * n if floor is None else floor
        L = [[0.0] * n for _ in range(n)]
        LD = [[0.0] * n for _ in range(n)]  # L[i][k] d[k]
        self.invd = [None] * n
        self.d = [None] * n  # the pivots, D = L diag(d) L^T
        for j in range(n):
            dj = self.d[j] = sub(D[j][j], dot(L[j][:j], LD[j][:j]))
            if is_number(dj) and is_number(floor[j]) and not dj > floor[j]:
                raise singular() if singular else ValueError(f"matrix is not positive definite (pivot {j} is {dj})")
            self.invd[j] = div(1.0, dj)
            for i in range(j + 1, n):
                LD[i][j] = sub(D[i][j], dot(L[i][:j], LD[j][:j]))
                L[i][j] = mul(LD[i][j], self.invd[j])
        self.L, self.n, self._columns = L, n, {}

    def solve(self, b):
        n, L = self.n, self.L
        y = [None] * n
        for i in range(n):  # L y = b
            y[i] = sub(b[i], dot(L[i][:i], y[:i]))
        x = [None] * n
        for i in reversed(range(n)):  # L^T x = d^-1 y
            x[i] = sub(mul(y[i], self.invd[i]), dot([L[k][i] for k in range(i + 1, n)], x[i + 1 :]))
        return x

    def __getitem__(self, k):
        """Row k of D^-1 (= column k, D^-1 is symmetric)."""
        if k not in self._columns:
            self._columns[k] = self.solve([1.0 if l == k else 0.0 for l in range(self.n)])
        return self._columns[k]


# --------------------------------------------------------------------------- casadi.SX <-> scalars


def elements(x):
    """The n entries of an SX column vector as a list of scalars."""
    return [x[k] for k in range(x.numel())]


def column(xs):
    """SX column vector from a sequence of scalars."""
    return cs.vertcat(*[cs.SX(x) for x in xs]) if len(xs) else cs.SX(0, 1)


def matrix(rows):
    """SX matrix from nested sequences of scalars (rows); no rows: 0 x 0."""
    if not len(rows):
        return cs.SX(0, 0)
    return cs.vertcat(*[cs.horzcat(*[cs.SX(x) for x in row]) for row in rows])


# --------------------------------------------------------------------------- triangular solves (SX)


def forward_substitution(L, B):
    """L^-1 B for a lower-triangular SX L."""
    n = L.shape[0]
    X = [None] * n
    for i in range(n):
        acc = B[i, :]
        for j in range(i):
            acc = acc - L[i, j] * X[j]
        X[i] = acc / L[i, i]
    return cs.vertcat(*X)


def back_substitution(U, B):
    """U^-1 B for an upper-triangular SX U."""
    n = U.shape[0]
    X = [None] * n
    for i in reversed(range(n)):
        acc = B[i, :]
        for j in range(i + 1, n):
            acc = acc - U[i, j] * X[j]
        X[i] = acc / U[i, i]
    return cs.vertcat(*X)
