"""Installs the Exudyn-marker guard (guard.py) in Python subprocesses started by a test."""

import os

if os.environ.get("SLABTRACK_EXUDYN_GUARD"):
    import guard

    guard.install()
