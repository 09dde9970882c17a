"""Named parameter presets: the paper's cases (Sections 4-5, ``docs/paper-reading.md`` §2).

Each preset is a set of dotted overrides on the baseline :class:`ParameterSet`.
"""

from __future__ import annotations

from typing import Any

from slabtrack.models.errors import ParameterError
from slabtrack.models.parameters import ParameterSet

PRESETS: dict[str, tuple[str, dict[str, Any]]] = {
    "baseline": ("paper baseline of §4-5: k_p = 6.0e7 N/m, k_s = 6.5e8 N/m^2, no track damping",
                 {}),
    "kp-7.5e7": ("§5.1 rail pad study: k_p = 7.5e7 N/m", {"pads.k_p": 7.5e7}),
    "kp-9.0e7": ("§5.1 rail pad study: k_p = 9.0e7 N/m", {"pads.k_p": 9.0e7}),
    "ks-6.5e7": ("§5.2 slab bearing study: k_s = 6.5e7 N/m^2", {"slab.k_s": 6.5e7}),
    "ks-6.5e6": ("§5.2 slab bearing study: k_s = 6.5e6 N/m^2", {"slab.k_s": 6.5e6}),
    "table1-damped": ("Table 1 track damping on: c_p = 7.5e4 N s/m, c_s = 7.5e4 N s/m^2",
                      {"pads.c_p": 7.5e4, "slab.c_s": 7.5e4}),
}


def preset(name: str, option: str = "--preset") -> ParameterSet:
    """The parameter set of a named preset (see :data:`PRESETS`); errors name ``option``
    (the public :func:`slabtrack.preset` passes its argument's name)."""
    if not isinstance(name, str) or name not in PRESETS:
        import difflib

        close = difflib.get_close_matches(str(name), PRESETS, n=1, cutoff=0.4)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ParameterError(option, name,
                             f"a preset name{hint} (allowed: {', '.join(PRESETS)})")
    return ParameterSet().with_overrides(PRESETS[name][1])
