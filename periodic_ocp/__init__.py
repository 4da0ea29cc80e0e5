"""periodic_ocp: optimal periodic semi-active/active control of helicopter rotor vibration.

The blade (or isolator) equations with periodic stiffness/damping modulation are posed as a periodic
collocation boundary-value problem in CasADi and solved by IPOPT jointly with trim; the seeds'
T-matrix, genetic-algorithm and adaptive controllers run on the same model as baselines.
"""
__version__ = "0.1.0"
