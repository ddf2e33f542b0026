"""Package discovery only (metadata is in pyproject.toml): every ``eomgen.*`` package, so a new target folder
needs no registration here, plus the top-level ``templates/`` and ``robots/`` folders shipped as data packages."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["eomgen", "eomgen.*"]) + ["eomgen.templates", "eomgen.robots"])
