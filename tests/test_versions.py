"""The one function that records library versions (:mod:`runners.versions`), as the engines
and the track analyses call it."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from slabtrack.runners.versions import library_versions


def test_the_versions_are_the_modules_own_in_the_order_named():
    import scipy

    assert list(library_versions("scipy", "numpy").items()) == [
        ("scipy", scipy.__version__), ("numpy", np.__version__)]
    assert library_versions() == {}


def test_the_periodic_engines_versions_import_no_exudyn():
    code = ("import sys\n"
            "from slabtrack.runners.engines.periodic.summary import library_versions\n"
            "print(sorted(library_versions('numpy', 'scipy')), 'exudyn' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.split() == ["['numpy',", "'scipy']", "False"]
