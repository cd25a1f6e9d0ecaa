"""Constitutive laws of the flow-curve fits, in SI units.

Every model maps onto one kernel form so the Couette integral needs one code path:
a Herschel-Bulkley form ``tau = tau_y + k * rate**n`` (Bingham: n = 1; power law:
tau_y = 0) or the Casson form ``sqrt(tau) = sqrt(tau_y) + sqrt(k * rate)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

HB_FORM = 0
CASSON_FORM = 1


@dataclass(frozen=True)
class Parameter:
    name: str
    units: str
    log: bool  # fitted as log10 (positive, spans decades)
    lower: float
    upper: float


@dataclass(frozen=True)
class Model:
    name: str
    form: int
    parameters: tuple[Parameter, ...]

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def kernel_params(self, p: np.ndarray) -> tuple[float, float, float]:
        """(tau_y, k, n) of the kernel form for physical parameters ``p``."""
        d = dict(zip(self.names, (float(v) for v in p)))
        if self.name == "bingham":
            return d["tau_y"], d["mu_B"], 1.0
        if self.name == "herschel_bulkley":
            return d["tau_y"], d["K"], d["n"]
        if self.name == "power_law":
            return 0.0, d["K"], d["n"]
        return d["tau_y"], d["eta_C"], 1.0

    def stress(self, rate: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Shear stress (Pa) at shear rate ``rate`` (s-1) in steady simple shear."""
        tau_y, k, n = self.kernel_params(p)
        rate = np.asarray(rate, dtype=float)
        if self.form == CASSON_FORM:
            return (np.sqrt(tau_y) + np.sqrt(k * rate)) ** 2
        return tau_y + k * rate**n

    def rate(self, stress: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Shear rate (s-1) at shear stress ``stress`` (Pa); 0 below the yield stress."""
        tau_y, k, n = self.kernel_params(p)
        s = np.asarray(stress, dtype=float)
        if self.form == CASSON_FORM:
            return np.where(s > tau_y, (np.sqrt(s) - np.sqrt(tau_y)) ** 2 / k, 0.0)
        return np.where(s > tau_y, (np.clip(s - tau_y, 0.0, None) / k) ** (1.0 / n), 0.0)

    def yield_stress(self, p: np.ndarray) -> float:
        return self.kernel_params(p)[0]


_TAU_Y = Parameter("tau_y", "Pa", True, 1e-6, 1e5)
_N = Parameter("n", "1", False, 0.05, 2.0)

MODELS: dict[str, Model] = {
    "bingham": Model("bingham", HB_FORM, (_TAU_Y, Parameter("mu_B", "Pa s", True, 1e-6, 1e5))),
    "herschel_bulkley": Model("herschel_bulkley", HB_FORM, (_TAU_Y, Parameter("K", "Pa s^n", True, 1e-6, 1e5), _N)),
    "power_law": Model("power_law", HB_FORM, (Parameter("K", "Pa s^n", True, 1e-6, 1e5), _N)),
    "casson": Model("casson", CASSON_FORM, (_TAU_Y, Parameter("eta_C", "Pa s", True, 1e-6, 1e5))),
}
