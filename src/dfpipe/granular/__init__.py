"""Granular incline stage: DEM chute runs, profiles, Kano's micropolar model, fitted friction laws."""
