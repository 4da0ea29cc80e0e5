"""Free-vortex-wake inflow (seed Appendix C.2): Biot–Savart kernels, the periodic wake relaxation and
its coupling to the periodic trim/response."""
