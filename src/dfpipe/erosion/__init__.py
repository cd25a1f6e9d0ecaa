"""Erodible-bed budget: what each erodible area held, lost and has left after a runout."""
