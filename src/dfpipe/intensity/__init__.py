"""Intensity and hazard-zone classes from peak maps: for one runout (``dfpipe intensity``) and for an ensemble's
class probability maps (dfpipe.ensemble), with the same class tables."""
