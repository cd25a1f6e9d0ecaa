"""Runout stage: depth-integrated shallow-water SPH with variable-mass entrainment."""

from dfpipe.runout.simulate import Result, simulate

__all__ = ["Result", "simulate"]
