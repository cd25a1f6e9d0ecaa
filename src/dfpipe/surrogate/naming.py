"""Reservoir case names, identical to the reservoir stage's pattern.

``results/{scene}/reservoir/tauB{tau}_etaB{eta}_theta{theta}_h{h}.nc`` with
each number written by ``%g``. Used until ``dfpipe.reservoir.naming`` lands;
both must give the same string.
"""

from __future__ import annotations


def case_name(tau_B: float, eta_B: float, slope_deg: float, water_level: float) -> str:
    try:
        from dfpipe.reservoir.naming import reservoir_case_name
    except ImportError:
        return "tauB%g_etaB%g_theta%g_h%g" % (tau_B, eta_B, slope_deg, water_level)
    return reservoir_case_name(tau_B, eta_B, slope_deg, water_level)
