"""The solver's parts above physics and boundaries: the scheme's options, the model (particles + scheme + EOS), the time step, the integrators, the instability checks."""
