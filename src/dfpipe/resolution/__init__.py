"""Resolution check of the runout: the same scene at a finer cell size and particle spacing, and how far
the results move (reach, inundated area, peak maps, gauge series), with both run times."""
