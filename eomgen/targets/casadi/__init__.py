"""The CasADi target: SX Functions, as a generated module (``templates/casadi/``) and built in-process (``graph``)."""

from .target import CasadiTarget

TARGET = CasadiTarget()
