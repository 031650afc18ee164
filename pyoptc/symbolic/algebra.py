"""Exact entrywise arithmetic on mixed numeric / symbolic scalars.

A *scalar* is either a Python ``float`` (a model parameter, known when the graph is built)
or a ``casadi.SX`` 1x1 expression. Products and sums fold numbers at build time and skip
exact zeros, ones and minus ones, so a numeric model parameter costs an instruction only
where it really multiplies a symbol. Nothing is rounded or dropped: an entry of 1e-12 is
multiplied like any other, the graph evaluates to the same value as the dense formula.

A 3-vector is a tuple of 3 scalars; a 3x3 matrix is a tuple of 3 rows. Symmetric results
are built from their upper triangle and mirrored (the same node on both sides).
"""

from __future__ import annotations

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
    return -a if not (isinstance(a, float) and a == 0.0) else 0.0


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


def dot(x, y):
    """Sum_k x_k y_k of two equally long sequences of scalars."""
    return total(mul(a, b) for a, b in zip(x, y))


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


def msub(A, B):
    return tuple(tuple(sub(A[i][j], B[i][j]) for j in range(3)) for i in range(3))


def mscale(s, A):
    return tuple(tuple(mul(s, A[i][j]) for j in range(3)) for i in range(3))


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


def rotate(E, A):
    """E^T A E for any A."""
    return matmul(transpose(E), matmul(A, E))


def numeric_vector(x):
    return tuple(number(c) for c in x)


def numeric_matrix(A):
    return tuple(tuple(number(c) for c in row) for row in A)
