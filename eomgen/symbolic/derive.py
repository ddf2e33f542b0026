"""Derivation front door: every emitted quantity of a robot as a straight-line program.

``derive(model, method)`` returns a :class:`Derivation`; ``program(name)`` gives the assignments and the
output matrix of one quantity (cached), ``closed_form(name)`` its simplified closed form.
Methods: ``newton_euler`` (recursive: RNEA for τ, composite first moments for g, CRBA for M, the
body-coordinate Echeandia–Wensing recursion for the Christoffel C, LDLᵀ or the articulated-body
algorithm for forward dynamics) and ``lagrange`` (explicit, the independent cross-check). Some
quantities have algorithm variants (``VARIANTS``); ``program(name, variant)`` builds one, the first
listed is the default, and lowering keeps the cheapest.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..robot.model import RobotModel
from . import linalg as la
from .aba import aba
from .coriolis import coriolis_matrix
from .gravity import gravity_torques
from .kinematics import Kinematics
from .lagrange import lagrange_kinematics, lagrange_terms
from .ldlt import ldlt_solve
from .newton_euler import crba, origin_inertials, rnea, rnea_khalil
from .program import Program
from .simplify import closed_form

METHODS = ("newton_euler", "lagrange")


@dataclass(frozen=True)
class Quantity:
    name: str
    inputs: tuple[str, ...]
    doc: str


QUANTITIES = {
    q.name: q
    for q in (
        Quantity("mass_matrix", ("q",), "Joint-space mass matrix M(q), n x n, symmetric positive definite."),
        Quantity("coriolis_matrix", ("q", "qd"), "Christoffel Coriolis matrix C(q, qd), n x n; Mdot - 2C is skew."),
        Quantity("gravity", ("q",), "Gravity torques g(q), n."),
        Quantity("inverse_dynamics", ("q", "qd", "qdd"), "Joint torques tau = M qdd + C qd + g, n."),
        Quantity("forward_dynamics", ("q", "qd", "tau"), "Joint accelerations qdd = M^-1 (tau - C qd - g), n."),
        Quantity("ee_pose", ("q",), "End-effector pose in base coordinates, 4 x 4 homogeneous."),
        Quantity("ee_jacobian", ("q",), "Geometric end-effector Jacobian in base coordinates, 6 x n, rows [linear; angular]."),
        Quantity("all_dynamics", ("q", "qd"), "M(q), C(q, qd) and g(q) in one pass (shared kinematics and subexpressions), "
                 "(2n + 1) x n: rows 0..n-1 M, rows n..2n-1 C, row 2n g."),
    )
}


# Algorithm variants per quantity and method; the first one is the default of ``program(name)``.
VARIANTS = {
    ("newton_euler", "forward_dynamics"): ("ldlt", "aba"),
    ("newton_euler", "inverse_dynamics"): ("rnea", "rnea_khalil"),
    ("lagrange", "forward_dynamics"): ("ldlt",),
}


class Derivation:
    """Symbolic equations of motion of one robot."""

    def __init__(self, model: RobotModel, method: str = "newton_euler", progress=None):
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
        self.model, self.method = model, method
        n = model.dof
        self.q = tuple(sp.Symbol(f"q{i + 1}", real=True) for i in range(n))
        self.qd = tuple(sp.Symbol(f"qd{i + 1}", real=True) for i in range(n))
        self.qdd = tuple(sp.Symbol(f"qdd{i + 1}", real=True) for i in range(n))
        self.tau = tuple(sp.Symbol(f"tau{i + 1}", real=True) for i in range(n))
        self.params = {p.name: p.symbol for p in model.parameters}
        self._programs: dict[str, tuple[list, sp.Matrix]] = {}
        self._closed: dict[str, sp.Matrix] = {}
        self._lagrange_cache = None
        self._progress = progress or (lambda stage: None)

    @property
    def inputs(self):
        return {"q": self.q, "qd": self.qd, "qdd": self.qdd, "tau": self.tau}

    def variants(self, name: str) -> tuple[str, ...]:
        """Algorithm variants of quantity ``name`` for this method (empty: only one algorithm)."""
        return VARIANTS.get((self.method, name), ())

    def program(self, name: str, variant: str | None = None):
        """(assignments, outputs) of quantity ``name``; outputs is a sympy Matrix over the temporaries."""
        if name not in QUANTITIES:
            raise KeyError(f"unknown quantity {name!r}; expected one of {', '.join(QUANTITIES)}")
        options = self.variants(name)
        if variant is not None and variant not in options:
            raise ValueError(f"{name} ({self.method}) has no variant {variant!r}; expected one of {', '.join(options) or 'none'}")
        variant = variant or (options[0] if options else None)
        key = name if variant is None or variant == options[0] else f"{name}:{variant}"
        if key not in self._programs:
            self._progress(f"derive {name} ({self.method}{', ' + variant if variant else ''})")
            P = Program()
            out = getattr(self, f"_{self.method}")(P, name, variant)
            self._programs[key] = (P.assignments, sp.Matrix(out))
        return self._programs[key]

    def closed_form(self, name: str, simplify: bool = True) -> sp.Matrix:
        """The quantity with every temporary substituted back, simplified (meant for small robots)."""
        key = (name, simplify)
        if key not in self._closed:
            assignments, out = self.program(name)
            self._progress(f"simplify {name}")
            self._closed[key] = closed_form(assignments, out, simplify=simplify)
        return self._closed[key]

    # ------------------------------------------------------------------ recursive path
    def _newton_euler(self, P: Program, name: str, variant: str | None):
        model, n = self.model, self.model.dof
        kin = Kinematics(P, model, self.q)
        zeros = [sp.S.Zero] * n
        if name == "ee_pose":
            R, p = kin.ee_pose()
            return [R[0] + [p[0]], R[1] + [p[1]], R[2] + [p[2]], [0, 0, 0, 1]]
        if name == "ee_jacobian":
            return kin.ee_jacobian()
        if name == "coriolis_matrix":
            return coriolis_matrix(P, model, kin, self.qd)
        inertials = origin_inertials(P, model)
        if name == "all_dynamics":
            M = self._add_armature(P, crba(P, model, kin, inertials))
            C = coriolis_matrix(P, model, kin, self.qd)
            return [list(row) for row in M] + [list(row) for row in C] + [list(gravity_torques(P, model, kin, inertials))]
        arm, fric = self._armature(), self._friction()
        if name == "mass_matrix":
            return self._add_armature(P, crba(P, model, kin, inertials))
        if name == "gravity":
            return [[t] for t in gravity_torques(P, model, kin, inertials)]
        if name == "inverse_dynamics":
            if variant == "rnea_khalil":
                tau = rnea_khalil(P, model, kin, self.qd, self.qdd, True, inertials)
            else:
                tau = rnea(P, model, kin, self.qd, self.qdd, True, inertials)
            return [[P.let(t + arm[i] * self.qdd[i] + fric[i])] for i, t in enumerate(tau)]
        if name == "forward_dynamics" and variant == "aba":
            return [[x] for x in aba(P, model, kin, self.qd, self.tau, inertials, arm, [P.let(f) for f in fric])]
        if name == "forward_dynamics":
            h = [P.let(t + fric[i]) for i, t in enumerate(rnea(P, model, kin, self.qd, zeros, True, inertials))]
            M = self._add_armature(P, crba(P, model, kin, inertials))
            return [[x] for x in ldlt_solve(P, M, la.sub(self.tau, h))]
        raise AssertionError(name)

    # ------------------------------------------------------------------ actuators and friction (JointDrive)
    def _armature(self):
        """Reflected rotor inertia G² J_m per joint (added to M's diagonal)."""
        return [sp.sympify(b.joint.drive.armature) for b in self.model.bodies]

    def _friction(self):
        """Joint friction τ_f(q̇) per joint (part of the inverse dynamics)."""
        return [b.joint.drive.friction(qd) for b, qd in zip(self.model.bodies, self.qd)]

    def _add_armature(self, P: Program, M):
        arm = self._armature()
        if any(a != 0 for a in arm):
            M = [list(row) for row in M]
            for i, a in enumerate(arm):
                M[i][i] = P.let(M[i][i] + a)
        return M

    # ------------------------------------------------------------------ explicit path
    def _lagrange_terms(self):
        if self._lagrange_cache is None:
            self._lagrange_cache = lagrange_terms(self.model, self.q, self.qd)
        return self._lagrange_cache

    def _lagrange(self, P: Program, name: str, variant: str | None):
        if name in ("ee_pose", "ee_jacobian"):
            T, J = lagrange_kinematics(self.model, self.q)
            return T if name == "ee_pose" else J
        M, C, g = self._lagrange_terms()
        M = M + sp.diag(*self._armature())
        fric = sp.Matrix(self._friction())
        if name == "mass_matrix":
            return M
        if name == "coriolis_matrix":
            return C
        if name == "gravity":
            return g
        if name == "all_dynamics":
            return M.col_join(C).col_join(g.T)
        if name == "inverse_dynamics":
            return M * sp.Matrix(self.qdd) + C * sp.Matrix(self.qd) + g + fric
        if name == "forward_dynamics":
            h = C * sp.Matrix(self.qd) + g + fric
            Ml = [[P.let(M[r, c]) for c in range(M.shape[1])] for r in range(M.shape[0])]
            return [[x] for x in ldlt_solve(P, Ml, [t - h[k] for k, t in enumerate(self.tau)])]
        raise AssertionError(name)


def derive(model: RobotModel, method: str = "newton_euler", progress=None) -> Derivation:
    """Symbolic equations of motion of ``model`` by ``method`` (``newton_euler`` or ``lagrange``)."""
    return Derivation(model, method, progress)
