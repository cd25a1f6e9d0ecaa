"""Bingham material presets: O'Brien & Julien (1988) concentration laws in SI.

tau_y = alpha2 exp(beta2 C_v) (dyn cm-2) and eta = alpha1 exp(beta1 C_v) (poise),
natural-log exponents, from the FLO-2D Reference Manual table "after O'Brien and
Julien, 1988" (J. Hydraul. Eng. 114(8), 877-887). Converted to SI here:
1 dyn cm-2 = 0.1 Pa, 1 P = 0.1 Pa s. Only rows with both laws are kept; rows
the source lists ambiguously (Qian, Fei) or with one law (Iida, Chien & Ma) are
left out. FLO-2D recommends glenwood_4 as a conservative viscous default and
aspen_natural_soil for dilute mud floods.
"""

from __future__ import annotations

import math

from dfpipe.errors import InputError

DYN_CM2_TO_PA = 0.1
POISE_TO_PA_S = 0.1

# name: (alpha2 dyn/cm2, beta2, alpha1 poise, beta1, source label)
_TABLE = {
    "aspen_pit_1": (0.181, 25.7, 0.0360, 22.1, "Aspen Pit 1"),
    "aspen_pit_2": (2.72, 10.4, 0.0538, 14.5, "Aspen Pit 2"),
    "aspen_natural_soil": (0.152, 18.7, 0.00136, 28.4, "Aspen Natural Soil"),
    "aspen_mine_fill": (0.0473, 21.1, 0.128, 12.0, "Aspen Mine Fill"),
    "aspen_watershed": (0.0383, 19.6, 0.000495, 27.1, "Aspen Watershed"),
    "aspen_mine_source_area": (0.291, 14.3, 0.000201, 33.1, "Aspen Mine Source Area"),
    "glenwood_1": (0.0345, 20.1, 0.00283, 23.0, "Glenwood 1"),
    "glenwood_2": (0.0765, 16.9, 0.648, 6.20, "Glenwood 2"),
    "glenwood_3": (0.000707, 29.8, 0.00632, 19.9, "Glenwood 3"),
    "glenwood_4": (0.00172, 29.5, 0.000602, 33.1, "Glenwood 4"),
    "dai_1980": (2.60, 17.48, 0.00750, 14.39, "Dai et al. (1980)"),
    "kang_zhang_1980": (1.75, 7.82, 0.0405, 8.29, "Kang & Zhang (1980)"),
}

PRESETS: dict[str, dict] = {
    name: {
        "label": label,
        "tau_y_alpha_pa": a2 * DYN_CM2_TO_PA, "tau_y_beta_e": b2,
        "eta_alpha_pa_s": a1 * POISE_TO_PA_S, "eta_beta_e": b1,
    }
    for name, (a2, b2, a1, b1, label) in _TABLE.items()
}
PRESET_NAMES = tuple(PRESETS)


def bingham_preset(name: str, c_v: float) -> tuple[float, float]:
    """(tau_y Pa, eta_B Pa s) of the named preset at solid fraction ``c_v`` (0 < c_v < 1)."""
    if name not in PRESETS:
        raise InputError(f"unknown rheology preset '{name}'; known: {', '.join(PRESET_NAMES)}", key="preset")
    if not 0.0 < float(c_v) < 1.0:
        raise InputError(f"C_v must be in (0, 1), got {c_v}", key="c_v")
    p = PRESETS[name]
    return (p["tau_y_alpha_pa"] * math.exp(p["tau_y_beta_e"] * c_v),
            p["eta_alpha_pa_s"] * math.exp(p["eta_beta_e"] * c_v))


def material(block: dict) -> tuple[float, float]:
    """(tau_y Pa, eta_B Pa s) of a validated ``rheology.schema.yaml#/$defs/bingham_material`` block."""
    if "preset" in block:
        return bingham_preset(block["preset"], block["c_v"])
    return float(block["tau_y_pa"]), float(block["eta_b_pa_s"])
