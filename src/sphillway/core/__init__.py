"""The lowest layer: inputs and their checks, the particle state, schedules, Froude scaling, published reference data and closed forms, the version."""
