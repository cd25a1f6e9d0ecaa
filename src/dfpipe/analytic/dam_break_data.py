"""Dam-break front positions for a water column of width a and height 2a.

Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, Tables 2 and 6, a = 2.25 in
(0.05715 m), as tabulated in the reference notes (also in TormodLandet/Ocellaris
``scripts/plot_dam_break.py`` and openmps ``Benchmark/DamBreak/martin_moyce_1952_225.csv``):
T = t sqrt(2 g / a), Z = x_front / a (x measured from the upstream wall).

Koshizuka & Oka (1996) experiment (L = 0.146 m), same scaling, as digitised in
PySPH ``db_exp_data.py``.
"""

from __future__ import annotations

import numpy as np

MARTIN_MOYCE_T = np.array([0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33])
MARTIN_MOYCE_Z = np.array([1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11])

KOSHIZUKA_OKA_T = np.array([0.0, 0.381, 0.769, 1.153, 1.537, 1.935, 2.323, 2.719, 3.096])
KOSHIZUKA_OKA_Z = np.array([1.000, 1.111, 1.252, 1.505, 1.892, 2.241, 2.615, 3.003, 3.624])


def dimensionless_time(t, a, g=9.81):
    return np.asarray(t) * np.sqrt(2.0 * g / a)


def martin_moyce_front(T):
    """Front Z = x/a interpolated in the Martin & Moyce table (T inside 0.41..3.33)."""
    return np.interp(T, MARTIN_MOYCE_T, MARTIN_MOYCE_Z)
