"""``eomgen check ROBOT --against pinocchio``: eomgen's generated code against Pinocchio (optional).

For a URDF robot Pinocchio (PyPI ``pin``) parses the file itself, independently of eomgen's reader; eomgen
only hands it the part of the file it models: the links of the chosen chain and everything attached to
them by fixed joints (links above ``--base`` and behind off-chain moving joints are dropped from the XML,
nothing else is changed). A DH robot is built joint by joint by :mod:`.pinocchio_build`, the one builder
of a Pinocchio model from an eomgen model. Compared at random states, to 1e-9 (relative):
M with ``pin.crba`` (upper triangle symmetrised), C q̇ and the full C with ``pin.computeCoriolisMatrix``,
g with ``pin.computeGeneralizedGravity``, τ with ``pin.rnea``, q̈ with ``pin.aba``, the end-effector pose
with ``pin.forwardKinematics`` + ``pin.updateFramePlacements`` and the Jacobian with
``pin.computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)`` (rows [linear; angular], like eomgen's).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import EomgenError
from ..robot.model import RobotModel
from ..pipeline import numpy_module
from .pinocchio_build import build_pinocchio_model
from .suite import TOL, CheckResult, call, random_states, rel_error

INSTALL_HINT = (
    "the Pinocchio cross-check is optional and Pinocchio is not installed; install it with "
    "'pip install pin' (or 'pip install eomgen[test]') to use --against pinocchio"
)


class PinocchioUnavailable(EomgenError):
    """``--against pinocchio`` was asked for but the optional ``pin`` package is missing."""


def import_pinocchio():
    try:
        import pinocchio
    except ImportError:
        raise PinocchioUnavailable(INSTALL_HINT) from None
    return pinocchio


def pruned_urdf(path, base=None, tip=None) -> tuple[str, str]:
    """(URDF text with only the modelled links and the joints between them, tip link name)."""
    from ..robot.urdf import parse_urdf, read_xml, select_chain

    robot = parse_urdf(path)
    chain = select_chain(robot, base, tip)
    keep = set().union(*chain.groups)
    root, _ = read_xml(Path(path))
    for el in list(root):
        tag = el.tag.rsplit("}", 1)[-1]
        if tag == "link" and el.get("name") not in keep:
            root.remove(el)
        elif tag == "joint":
            parent, child = el.find("parent"), el.find("child")
            if parent.get("link") not in keep or child.get("link") not in keep:
                root.remove(el)
    return ET.tostring(root, encoding="unicode"), chain.tip


def pinocchio_model(model: RobotModel, base=None, tip=None):
    """(pinocchio Model, end-effector frame id) of the robot ``model`` was loaded from."""
    pin = import_pinocchio()
    source = Path(model.source)
    if source.suffix.lower() == ".urdf":
        text, tip_link = pruned_urdf(source, base, tip)
        pmodel = pin.buildModelFromXML(text)
        pmodel.gravity.linear = np.array([float(g) for g in model.numeric().gravity])
        frame = pmodel.getFrameId(tip_link)
    else:
        pmodel, frame = build_pinocchio_model(pin, model)
    if pmodel.nv != model.dof:
        raise EomgenError(f"Pinocchio built {pmodel.nv} velocity coordinates from {source.name}, eomgen {model.dof}")
    return pmodel, frame


def pin_configuration(pmodel, q):
    """Pinocchio's q for eomgen joint angles (continuous joints are [cos, sin] in Pinocchio)."""
    out = []
    for k, joint in enumerate(list(pmodel.joints)[1:]):
        if joint.nq == 2:
            out += [np.cos(q[k]), np.sin(q[k])]
        else:
            out.append(q[k])
    return np.array(out)


def pinocchio_values(pin, pmodel, frame, q, qd, qdd, tau):
    """Every compared quantity at one state, from Pinocchio."""
    data = pmodel.createData()
    qp = pin_configuration(pmodel, q)
    M = pin.crba(pmodel, data, qp).copy()
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(pmodel, data, qp, qd).copy()
    g = pin.computeGeneralizedGravity(pmodel, data, qp).copy()
    t = pin.rnea(pmodel, data, qp, qd, qdd).copy()
    a = pin.aba(pmodel, data, qp, qd, tau).copy()
    pin.forwardKinematics(pmodel, data, qp)
    pin.updateFramePlacements(pmodel, data)
    T = data.oMf[frame].homogeneous.copy()
    J = pin.computeFrameJacobian(pmodel, data, qp, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).copy()
    return {"M": M, "C": C, "Cqd": C @ qd, "g": g, "tau": t, "qdd": a, "T": T, "J": J}


def eomgen_values(module, q, qd, qdd, tau, p=()):
    C = call(module, "coriolis_matrix", q, qd, qdd, tau, p)
    return {
        "M": call(module, "mass_matrix", q, qd, qdd, tau, p),
        "C": C,
        "Cqd": C @ qd,
        "g": call(module, "gravity", q, qd, qdd, tau, p),
        "tau": call(module, "inverse_dynamics", q, qd, qdd, tau, p),
        "qdd": call(module, "forward_dynamics", q, qd, qdd, tau, p),
        "T": call(module, "ee_pose", q, qd, qdd, tau, p),
        "J": call(module, "ee_jacobian", q, qd, qdd, tau, p),
    }


LABELS = {
    "M": "mass_matrix vs pin.crba",
    "Cqd": "C qd vs pin.computeCoriolisMatrix qd",
    "C": "full C (Christoffel) vs pin.computeCoriolisMatrix",
    "g": "gravity vs pin.computeGeneralizedGravity",
    "tau": "inverse_dynamics vs pin.rnea",
    "qdd": "forward_dynamics vs pin.aba",
    "T": "ee_pose vs pin.forwardKinematics",
    "J": "ee_jacobian vs pin.computeFrameJacobian (LOCAL_WORLD_ALIGNED)",
}


def run_pinocchio_checks(model: RobotModel, base=None, tip=None, samples=5, seed=0, progress=None) -> list[CheckResult]:
    pin = import_pinocchio()
    pmodel, frame = pinocchio_model(model, base, tip)
    module = numpy_module(model, numeric=True, progress=progress)
    if progress:
        progress("compare with Pinocchio")
    q, qd, qdd, tau = random_states(model.dof, samples, seed)
    errors = {k: 0.0 for k in LABELS}
    for s in range(samples):
        ref = pinocchio_values(pin, pmodel, frame, q[s], qd[s], qdd[s], tau[s])
        got = eomgen_values(module, q[s], qd[s], qdd[s], tau[s])
        for k in LABELS:
            errors[k] = max(errors[k], rel_error(got[k], ref[k]))
    return [CheckResult(f"{LABELS[k]} (numpy)", errors[k], TOL) for k in LABELS]
