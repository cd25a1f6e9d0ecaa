"""Case file names: ``tauB{tau}_etaB{eta}_theta{theta}_h{h}`` with compact, reversible numbers."""

from __future__ import annotations

import re

_PATTERN = re.compile(r"^tauB(?P<tau>[^_]+)_etaB(?P<eta>[^_]+)_theta(?P<theta>[^_]+)_h(?P<h>[^_]+)$")


def number(x: float) -> str:
    """Shortest text that reads back as the same float (repr), in plain or exponent form."""
    s = repr(float(x))
    if s.endswith(".0"):
        s = s[:-2]
    return s


def reservoir_case_name(tau: float, eta: float, theta: float, h: float) -> str:
    return f"tauB{number(tau)}_etaB{number(eta)}_theta{number(theta)}_h{number(h)}"


def parse_case_name(name: str) -> tuple[float, float, float, float]:
    m = _PATTERN.match(name)
    if not m:
        raise ValueError(f"not a reservoir case name: {name!r}")
    return float(m["tau"]), float(m["eta"]), float(m["theta"]), float(m["h"])
