"""The quantity registry: every function eomgen derives and emits, described once.

A :class:`Quantity` names its inputs, its output, the shape rule of the output (each dimension a multiple of
the robot's DOF plus a constant), the flat row-major layout and the units of the output, and its docstring.
The derivation (:mod:`eomgen.symbolic.derive`) derives each registered name; lowering (:mod:`eomgen.ir.lower`)
takes shapes, output names and docs from here; the emitters print what the intermediate form carries and
never name a quantity themselves. Adding a quantity is one entry here plus its derivation.

:class:`Input` describes the arguments the quantities take (``q``, ``qd``, ``qdd``, ``tau``, a controller's
reference velocity ``v`` and acceleration ``a``, and the parameter vector ``p``), with their docs and layout text.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Dim:
    """One array dimension ``per_dof * n + const`` for a robot of n DOF, or the number b of its base
    parameters (``base``: :mod:`eomgen.identification.base`)."""

    per_dof: int = 0
    const: int = 0
    base: bool = False

    def size(self, n: int, b: int | None = None) -> int:
        if self.base:
            if b is None:
                raise ValueError("this dimension is the number of base parameters; pass b")
            return b
        return self.per_dof * n + self.const

    def text(self, n_name: str = "N", b_name: str = "B") -> str:
        """The dimension as an expression in ``n_name`` (``N``, ``6``, ``(2*N+1)``, ``B``)."""
        if self.base:
            return b_name
        if self.per_dof == 0:
            return str(self.const)
        term = n_name if self.per_dof == 1 else f"{self.per_dof}*{n_name}"
        if self.const == 0:
            return term
        return f"({term}{'+' if self.const > 0 else '-'}{abs(self.const)})"


N = Dim(1, 0)
B = Dim(base=True)
"""The number of base parameters of the robot."""


def shape_text(shape: tuple[Dim, ...], n_name: str = "N", sep: str = "*", b_name: str = "B") -> str:
    """The number of entries of ``shape`` as an expression (``N*N``, ``16``, ``(2*N+1)*N``, ``N*B``)."""
    if all(d.per_dof == 0 and not d.base for d in shape):
        total = 1
        for d in shape:
            total *= d.const
        return str(total)
    return sep.join(d.text(n_name, b_name) for d in shape)


@dataclass(frozen=True)
class Input:
    """A function argument: a vector of one entry per joint (``per_joint``) or the parameter vector."""

    name: str
    doc: str
    layout: str
    per_joint: bool = True
    size: Dim | None = N
    """Its length (None: the robot's number of symbolic parameters)."""


INPUTS = {
    i.name: i
    for i in (
        Input("q", "joint positions [rad | m]", "q[i] joint i+1 position [rad | m]"),
        Input("qd", "joint velocities [rad/s | m/s]", "qd[i] joint i+1 velocity [rad/s | m/s]"),
        Input("qdd", "joint accelerations [rad/s^2 | m/s^2]", "qdd[i] joint i+1 acceleration [rad/s^2 | m/s^2]"),
        Input("tau", "joint torques/forces [N m | N]", "tau[i] joint i+1 torque/force [N m | N]"),
        Input("v", "reference joint velocities of a controller [rad/s | m/s]",
              "v[i] joint i+1 reference velocity [rad/s | m/s]"),
        Input("a", "reference joint accelerations of a controller [rad/s^2 | m/s^2]",
              "a[i] joint i+1 reference acceleration [rad/s^2 | m/s^2]"),
        Input("p", "robot parameters, in the order of PARAMETERS",
              "p[k] robot parameter k, order and defaults as listed at the top of this header", per_joint=False, size=None),
        Input("pi", "standard parameters, in the order of STANDARD_PARAMETERS",
              "pi[k] standard parameter k (per link m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz about the link "
              "frame origin; then per joint Ia, Fv, Fc), as STANDARD_PARAMETERS lists", per_joint=False, size=Dim(13)),
        Input("beta", "base parameters, in the order of BASE_PARAMETERS",
              "beta[k] base parameter k, the combination of standard parameters BASE_PARAMETERS lists",
              per_joint=False, size=B),
    )
}
"""Every input a quantity may take, by name; ``p`` (symbolic parameters) is appended by lowering."""


@dataclass(frozen=True)
class Quantity:
    """One derived function: ``name(*inputs[, p]) -> output`` of shape ``shape`` (row-major when flat)."""

    name: str
    inputs: tuple[str, ...]
    output: str
    shape: tuple[Dim, ...]
    layout: str
    """The output's flat row-major layout (``M[N*i + j] = M_ij, row-major N x N``), as C comments print it."""
    units: str
    """The output's units (``[N m | N]``: revolute | prismatic); empty when the layout already states them."""
    doc: str
    group: str = "default"
    """``default``: generated unless a caller names the quantities it wants; ``identification``,
    ``adaptive`` (regressors of the passivity torque): generated when named, by group or one by one."""
    tables: tuple[str, ...] = ()
    """Name tables the module exports with this function (``STANDARD_PARAMETERS``, ``BASE_PARAMETERS``)."""

    @property
    def default(self) -> bool:
        return self.group == "default"

    def shape_for(self, n: int, b: int | None = None) -> tuple[int, ...]:
        return tuple(d.size(n, b) for d in self.shape)

    @property
    def uses_base(self) -> bool:
        """True when its shape or an input's size is the number of base parameters."""
        return any(d.base for d in self.shape) or any(INPUTS[k].size == B for k in self.inputs)

    @property
    def description(self) -> str:
        """Layout and units in one line."""
        return f"{self.layout} {self.units}" if self.units else self.layout


QUANTITIES = {
    q.name: q
    for q in (
        Quantity("mass_matrix", ("q",), "M", (N, N), "M[N*i + j] = M_ij, row-major N x N", "[kg m^2 | kg m | kg]",
                 "Joint-space mass matrix M(q), n x n, symmetric positive definite."),
        Quantity("coriolis_matrix", ("q", "qd"), "C", (N, N),
                 "C[N*i + j] = C_ij, row-major N x N (Christoffel; C qd = Coriolis/centrifugal torques)", "[N m s]",
                 "Christoffel Coriolis matrix C(q, qd), n x n; Mdot - 2C is skew."),
        Quantity("gravity", ("q",), "g", (N,), "g[i] gravity torque/force of joint i+1", "[N m | N]",
                 "Gravity torques g(q), n."),
        Quantity("inverse_dynamics", ("q", "qd", "qdd"), "tau", (N,), "tau[i] joint i+1 torque/force", "[N m | N]",
                 "Joint torques tau = M qdd + C qd + g, n."),
        Quantity("passivity_torque", ("q", "qd", "v", "a"), "tau", (N,), "tau[i] joint i+1 torque/force",
                 "[N m | N]",
                 "Passivity-based control torque tau = M(q) a + C(q, qd) v + g(q) (Christoffel C; joint drives: "
                 "armature times a, friction of qd), n; with v = qd, a = qdd it is the inverse dynamics."),
        Quantity("forward_dynamics", ("q", "qd", "tau"), "qdd", (N,), "qdd[i] joint i+1 acceleration",
                 "[rad/s^2 | m/s^2]", "Joint accelerations qdd = M^-1 (tau - C qd - g), n."),
        Quantity("ee_pose", ("q",), "T", (Dim(0, 4), Dim(0, 4)),
                 "T[4*r + c], row-major 4 x 4 homogeneous base -> end-effector transform", "[m]",
                 "End-effector pose in base coordinates, 4 x 4 homogeneous."),
        Quantity("ee_jacobian", ("q",), "J", (Dim(0, 6), N),
                 "J[N*r + c], row-major 6 x N; rows 0-2 linear [m/s], rows 3-5 angular [rad/s] velocity, base axes", "",
                 "Geometric end-effector Jacobian in base coordinates, 6 x n, rows [linear; angular]."),
        Quantity("all_dynamics", ("q", "qd"), "MCg", (Dim(2, 1), N),
                 "MCg[N*r + c], row-major (2N+1) x N: rows 0..N-1 M, rows N..2N-1 C (Christoffel), row 2N g", "",
                 "M(q), C(q, qd) and g(q) in one pass (shared kinematics and subexpressions), "
                 "(2n + 1) x n: rows 0..n-1 M, rows n..2n-1 C, row 2n g."),
        # identification (eomgen.identification; not generated unless asked for)
        Quantity("inverse_dynamics_regressor", ("q", "qd", "qdd"), "Y", (N, Dim(13)),
                 "Y[13*N*i + k] = dtau_i/dpi_k, row-major N x 13N; pi in the order of STANDARD_PARAMETERS", "",
                 "Inverse-dynamics regressor Y(q, qd, qdd), n x 13n: tau = Y pi for the standard parameters pi "
                 "(per link m, m c, inertia about the link frame origin; per joint Ia, Fv, Fc).",
                 group="identification", tables=("STANDARD_PARAMETERS",)),
        Quantity("standard_parameters", (), "pi", (Dim(13),),
                 "pi[k] standard parameter k, in the order of STANDARD_PARAMETERS", "",
                 "The standard parameter vector pi (13n) of the robot description's own values.",
                 group="identification", tables=("STANDARD_PARAMETERS",)),
        Quantity("base_regressor", ("q", "qd", "qdd"), "Yb", (N, B),
                 "Yb[B*i + k] = dtau_i/dbeta_k, row-major N x B; beta in the order of BASE_PARAMETERS", "",
                 "Base regressor Yb(q, qd, qdd), n x b: tau = Yb beta for the base parameters beta.",
                 group="identification", tables=("BASE_PARAMETERS",)),
        Quantity("base_parameters", ("pi",), "beta", (B,),
                 "beta[k] base parameter k, the combination BASE_PARAMETERS lists", "",
                 "The base parameters beta (b) of standard parameters pi (13n): beta = K pi.",
                 group="identification", tables=("STANDARD_PARAMETERS", "BASE_PARAMETERS")),
        Quantity("inverse_dynamics_base", ("q", "qd", "qdd", "beta"), "tau", (N,),
                 "tau[i] joint i+1 torque/force", "[N m | N]",
                 "Joint torques tau = Yb beta from the base parameters beta at run time (a Newton-Euler pass "
                 "with beta as its inertial parameters, cheaper than the product), n.",
                 group="identification", tables=("BASE_PARAMETERS",)),
        # adaptive control: the passivity torque's regressors (docs/control.md)
        Quantity("passivity_regressor", ("q", "qd", "v", "a"), "Y", (N, Dim(13)),
                 "Y[13*N*i + k] = d(M a + C v + g)_i/dpi_k, row-major N x 13N; pi in the order of STANDARD_PARAMETERS", "",
                 "Regressor of the passivity torque, n x 13n: M(q) a + C(q, qd) v + g(q) (+ drives Ia a, Fv qd, "
                 "Fc sign(qd)) = Y pi for the standard parameters pi.", group="adaptive", tables=("STANDARD_PARAMETERS",)),
        Quantity("passivity_base_regressor", ("q", "qd", "v", "a"), "Yb", (N, B),
                 "Yb[B*i + k] = d(M a + C v + g)_i/dbeta_k, row-major N x B; beta in the order of BASE_PARAMETERS", "",
                 "Base-parameter regressor of the passivity torque, n x b: M a + C v + g = Yb beta.",
                 group="adaptive", tables=("BASE_PARAMETERS",)),
    )
}
"""Every quantity, in the order the emitters print them."""

DEFAULT_QUANTITIES = tuple(name for name, q in QUANTITIES.items() if q.default)
"""What is generated when no quantities are named."""
IDENTIFICATION = tuple(name for name, q in QUANTITIES.items() if q.group == "identification")
ADAPTIVE = tuple(name for name, q in QUANTITIES.items() if q.group == "adaptive")


def quantity(name: str) -> Quantity:
    """The registry entry of ``name``, or a clear error listing the known quantities."""
    try:
        return QUANTITIES[name]
    except KeyError:
        raise KeyError(f"unknown quantity {name!r}; expected one of {', '.join(QUANTITIES)}") from None
