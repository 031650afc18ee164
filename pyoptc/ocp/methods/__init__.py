"""The discretization methods of the OCP, as objects (rockit's ``ocp.method(...)``, Drake's
DirectCollocation): :class:`Trapezoidal`, :class:`HermiteSimpson`, :class:`MultipleShooting` (exact contacts,
solved by pyoptc.ocp.shooting), their interface :class:`Discretization`, and :class:`Collocation`, the user's
choice (method name, N, dynamics form).

Everything that differs between methods is a method of these objects; the rest of pyoptc.ocp asks
them and never branches on which one it has. This package must not import the problem, the
transcription or the solution.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..spec import FORMS, INVERSE
from .discretization import CONTACT_CONSTRAINTS, Discretization, bernstein_interior, check_contact_constraints
from .hermite_simpson import HermiteSimpson
from .multiple_shooting import MultipleShooting
from .trapezoidal import Trapezoidal

#: The methods by name (Problem.solve(method=...)).
REGISTRY: dict[str, type[Discretization]] = {cls.name: cls for cls in (HermiteSimpson, Trapezoidal, MultipleShooting)}
METHODS = tuple(REGISTRY)
DEFAULT_METHOD = HermiteSimpson.name

__all__ = ["CONTACT_CONSTRAINTS", "Collocation", "DEFAULT_METHOD", "Discretization", "HermiteSimpson", "METHODS", "MultipleShooting",
           "REGISTRY", "Trapezoidal", "bernstein_interior", "check_contact_constraints", "check_form", "check_method",
           "discretization"]


def check_method(method: str) -> str:
    """The method name, or ValueError listing the known ones."""
    if not isinstance(method, str) or method not in REGISTRY:
        raise ValueError(f"unknown collocation method {method!r}; use one of {', '.join(METHODS)}")
    return method


def check_form(form: str) -> str:
    """The dynamics form, or ValueError listing the known ones."""
    if form not in FORMS:
        raise ValueError(f"unknown dynamics form {form!r}; use one of {', '.join(FORMS)}")
    return form


def discretization(method: str, N: int, contact_constraints: str = "knots") -> Discretization:
    """The method object named ``method`` on N intervals (ValueError naming a bad argument)."""
    return REGISTRY[check_method(method)](N, contact_constraints)


@dataclass(frozen=True)
class Collocation:
    """How a problem is discretized, as the user chooses it (validated where it is given).

    method: "hermite-simpson" (separated form, default), "trapezoidal" or "multiple-shooting" (the exact-contact
        Euler step of pyoptc.ocp.shooting, its own solvers; legged plans);
    N: number of uniform intervals (>= 1);
    form: "inverse" (default: tau = RNEA(q, v, a) as constraints, linear defects) or "forward"
        (a = ABA(q, v, tau) inside the defects). Both reach the same optimum for the same method and N.
    :meth:`discretization` gives the method object."""

    method: str = DEFAULT_METHOD
    N: int = 50
    form: str = INVERSE

    def __post_init__(self):
        check_method(self.method)
        check_form(self.form)
        if isinstance(self.N, bool) or not isinstance(self.N, (int, np.integer)) or self.N < 1:
            raise ValueError(f"N (number of intervals) must be an integer >= 1, got {self.N!r}")
        object.__setattr__(self, "N", int(self.N))

    def discretization(self, contact_constraints: str = "knots") -> Discretization:
        """The method object (:class:`Trapezoidal` or :class:`HermiteSimpson`) on N intervals."""
        return discretization(self.method, self.N, contact_constraints)

    @property
    def midpoints(self) -> bool:
        """Deprecated: whether the method has interior points (``bool(collocation.discretization().interior)``)."""
        warnings.warn("Collocation.midpoints is deprecated: ask the method object, "
                      "collocation.discretization().interior", DeprecationWarning, stacklevel=2)
        return bool(self.discretization().interior)
