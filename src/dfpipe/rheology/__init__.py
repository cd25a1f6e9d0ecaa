"""Rheology stage: rotational-viscometer fits, concentration laws, Bingham parameter inputs.

Modules: ``models`` (constitutive laws), ``couette`` (concentric-cylinder
conversions and the Krieger integral), ``fit`` (robust least squares),
``io`` (viscometer CSV), ``laws`` (yield stress and viscosity against C_v),
``sampling`` (joint (tau_y, eta_B) samples), ``presets`` (O'Brien & Julien 1988),
``plots``, ``stage`` (the whole computation), ``outputs`` (the files). See docs/rheology.md.
"""
