"""Rotor-agnostic periodic collocation core: grid, Fourier projection, controls, NLP, IPOPT."""
from .collocation import CollocationGrid
from .controls import FreeControl, HarmonicControl
from .fourier import (FourierProjection, amplitude, coefficient_labels, harmonic_basis,
                      harmonics_from_samples, n_coefficients)
from .problem import Parameter, PeriodicOCP, Solution, Symbols
from .solver import IpoptOptions, NlpSolver, SolveError, SolverStats

__all__ = [
    "CollocationGrid", "FourierProjection", "FreeControl", "HarmonicControl", "IpoptOptions",
    "NlpSolver", "Parameter", "PeriodicOCP", "Solution", "SolveError", "SolverStats", "Symbols",
    "amplitude", "coefficient_labels", "harmonic_basis", "harmonics_from_samples", "n_coefficients",
]
