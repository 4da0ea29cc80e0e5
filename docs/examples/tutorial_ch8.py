import periodic_ocp as po

p = po.load("problems/ch8_dampers.toml")    # Ch. 8: flap + lag dampers, 2,3/rev, ±80 %, mu = 0.35
ocp = po.solve(p, "ocp")                    # one IPOPT solve: trim + response + damping modulation
tm = po.solve(p, "tmatrix_scaled")          # the seed's T-matrix controller, scaled to ±80 %
print(f"Jz: OCP {ocp.Jz:.2f}, T-matrix {tm.Jz:.2f} (uncontrolled 100); verified: {ocp.verification['verified']}")
for d in ocp.inputs:
    print(f"  {d['device']} {d['harmonic']}/rev: {d['amplitude_percent']:.1f} % at {d['phase_deg']:.1f} deg")
