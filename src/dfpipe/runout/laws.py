"""The basal laws of the runout: one table that the schema, ``params``, ``physics`` and the docs follow.

Each law has a scene name (``runout.friction.model``, with ``bingham_law`` telling the two Bingham
laws apart), the integer code the kernels switch on, and its two kernel parameters: ``p0`` (the
rate-independent part: a friction coefficient or a yield stress) and ``p1`` (the rate-dependent
part), each with its name, units and how it is computed from the scene keys. ``physics.resistance``
unpacks them under these names. tests/unit/test_runout_laws.py checks the schema against this
table; ``python -m dfpipe.runout.laws`` rewrites the law table of docs/runout.md from it, and the
same test checks that the file is current. docs/developing.md says how to add a law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Parameter:
    """One kernel parameter of a law."""
    name: str  # the name physics.resistance gives it
    units: str
    formula: str  # how it follows from the scene keys (docs)


@dataclass(frozen=True)
class Law:
    name: str  # the law's name in the docs and Params.law_name
    code: int  # the kernels' switch (physics.resistance)
    model: str  # runout.friction.model
    bingham_law: str | None  # runout.friction.bingham_law that selects it (None: not a Bingham law)
    p0: Parameter
    p1: Parameter
    keys: tuple[tuple[str, str], ...]  # (runout.friction key, units as the schema states them)
    resistance: str  # A, B, C of the resistance A + B s + C s^2 per unit mass (docs)
    convert: Callable[[dict], tuple[float, float]]  # the friction block (defaults filled) -> (p0, p1)
    # kernel parameters beyond p0, p1 (physics.BasalLaw's GRANULAR_FIELDS, in order) and the friction
    # block -> their values; only pouliquen_forterre has them
    extra: tuple[Parameter, ...] = ()
    convert_extra: Callable[[dict], tuple[float, ...]] | None = None


def _coulomb(fr: dict, coefficient: float) -> float:
    """Effective-stress Coulomb coefficient (1 - lambda) c (Iverson 1997)."""
    return (1.0 - fr["pore_pressure_ratio"]) * coefficient


def _bingham(fr: dict) -> tuple[float, float]:
    return fr["tau_y_pa"], fr["eta_b_pa_s"]  # bingham_from replaces them (params.from_scene)


_BINGHAM = dict(model="bingham", p0=Parameter("tau_y", "Pa", "tau_y_pa"),
                p1=Parameter("eta_b", "Pa s", "eta_b_pa_s"),
                keys=(("tau_y_pa", "Pa"), ("eta_b_pa_s", "Pa s")), convert=_bingham)

LAWS = (
    Law("manning_coulomb", 0, "manning_coulomb", None,
        Parameter("tan_delta", "-", "(1 - pore_pressure_ratio) tan(friction_angle_deg)"),
        Parameter("manning_n", "s m-1/3", "manning_n"),
        (("friction_angle_deg", "degrees"), ("pore_pressure_ratio", "-"), ("manning_n", "s m-1/3")),
        "A = g_n tan_delta, B = 0, C = g_n manning_n^2 / h^(4/3) (eqs. 5-7)",
        lambda fr: (_coulomb(fr, math.tan(math.radians(fr["friction_angle_deg"]))), fr["manning_n"])),
    Law("voellmy", 1, "voellmy", None,
        Parameter("mu", "-", "(1 - pore_pressure_ratio) voellmy_mu"),
        Parameter("xi", "m s-2", "voellmy_xi"),
        (("voellmy_mu", "-"), ("pore_pressure_ratio", "-"), ("voellmy_xi", "m s-2")),
        "A = g_n mu, B = 0, C = g / (xi h)",
        lambda fr: (_coulomb(fr, fr["voellmy_mu"]), fr["voellmy_xi"])),
    Law("bingham", 2, bingham_law="approximate",
        resistance="A = 1.5 tau_y / (rho h), B = 3 eta_b / (rho h^2), C = 0", **_BINGHAM),
    Law("bingham_exact", 3, bingham_law="exact",
        resistance="plug-flow stress: root tau_b >= tau_y of 2 tau_b^3 - 3 (tau_y + 2 eta_b s / h) tau_b^2 "
                   "+ tau_y^3 = 0", **_BINGHAM),
)

_PF_KEYS = ("pf_mu3", "pf_beta", "pf_length_m", "pf_froude_offset", "pf_exponent")
LAWS += (
    Law("pouliquen_forterre", 4, "pouliquen_forterre", None,
        Parameter("mu1", "-", "pf_mu1"), Parameter("mu2", "-", "pf_mu2"),
        (("pf_mu1", "-"), ("pf_mu2", "-"), ("pf_mu3", "-"), ("pf_beta", "-"), ("pf_length_m", "m"),
         ("pf_froude_offset", "-"), ("pf_exponent", "-")),
        "A = g_n mu(h, Fr), Fr = s / sqrt(g_n h), B = C = 0; mu = mu1 + (mu2 - mu1) / (beta h / (L (Fr + Gamma)) + 1) "
        "for Fr >= beta, (Fr / beta)^gamma (mu(h, beta) - mu_start) + mu_start below, "
        "mu_start = mu3 + (mu2 - mu1) / (h / L + 1) (Pouliquen & Forterre 2002)",
        lambda fr: (fr["pf_mu1"], fr["pf_mu2"]),  # granular_from replaces them (params.law_parameters)
        (Parameter("mu3", "-", "pf_mu3"), Parameter("beta", "-", "pf_beta"), Parameter("length", "m", "pf_length_m"),
         Parameter("froude_offset", "-", "pf_froude_offset"), Parameter("exponent", "-", "pf_exponent")),
        lambda fr: tuple(float(fr[k]) for k in _PF_KEYS)),
)

BY_NAME = {law.name: law for law in LAWS}
MANNING_COULOMB, VOELLMY, BINGHAM, BINGHAM_EXACT = (BY_NAME[k].code for k in
                                                    ("manning_coulomb", "voellmy", "bingham", "bingham_exact"))
POULIQUEN_FORTERRE = BY_NAME["pouliquen_forterre"].code


def law_of(fr: dict) -> Law:
    """The law a friction block (defaults filled) selects."""
    for law in LAWS:
        if law.model == fr["model"] and law.bingham_law in (None, fr.get("bingham_law")):
            return law
    raise KeyError(fr["model"])  # the schema's enum and this table disagree (tests/unit/test_runout_laws.py)


BEGIN, END = "<!-- BEGIN GENERATED LAWS -->", "<!-- END GENERATED LAWS -->"


def table() -> str:
    """The markdown table of the laws (docs/runout.md)."""
    rows = ["| law | `friction` keys | p0 | p1 | resistance per unit mass `A + B s + C s^2` |",
            "|---|---|---|---|---|"]
    for law in LAWS:
        sel = f"`model: {law.model}`" + (f", `bingham_law: {law.bingham_law}`" if law.bingham_law else "")
        keys = ", ".join(f"`{k}` ({u})" for k, u in law.keys)
        par = [f"`{q.name}` ({q.units}) = `{q.formula}`" for q in (law.p0, law.p1)]
        if law.extra:
            par[1] += "; " + ", ".join(f"`{q.name}` ({q.units}) = `{q.formula}`" for q in law.extra)
        rows.append(f"| `{law.name}` ({sel}; code {law.code}) | {keys} | {par[0]} | {par[1]} | {law.resistance} |")
    return "\n".join(rows)


def render(doc: str) -> str:
    """``doc`` with the part between the markers replaced by the current table."""
    head, _, rest = doc.partition(BEGIN)
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{table()}\n{END}{tail}"


def main(path: str = "docs/runout.md") -> int:
    from pathlib import Path

    p = Path(path)
    p.write_text(render(p.read_text()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
