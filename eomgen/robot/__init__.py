"""Robot descriptions (DH YAML, URDF) and the general internal robot model."""

from .joints import JointKind, Prismatic, Revolute, joint_kind
from .loader import load_robot
from .model import Body, Inertial, Joint, Parameter, RobotModel, Transform

__all__ = ["load_robot", "Body", "Inertial", "Joint", "Parameter", "RobotModel", "Transform", "JointKind", "Revolute",
           "Prismatic", "joint_kind"]
