"""Intermediate form (inputs, outputs, straight-line assignments; a module of routines) and lowering into it.

The entry points are :mod:`eomgen.ir.routine`, :mod:`eomgen.ir.module` and :mod:`eomgen.ir.lower`; users reach
them through :func:`eomgen.derive` (``Derivation.routine``, ``Derivation.module``).
"""
