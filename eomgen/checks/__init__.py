"""Numeric reference dynamics and the cross-checks run by ``eomgen check``."""
