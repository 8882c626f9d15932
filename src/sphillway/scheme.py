"""The numerical scheme: kernel, smoothing length, CFL and the optional terms.

Defaults are the paper's (Gu et al. 2017 §2, SPHysics v2): Wendland kernel with
h = 1.3 dx, laminar viscosity + SPS turbulence, XSPH eps = 0.5, Shepard filter every
30 steps, Bonet-Lok kernel correction, predictor-corrector with CFL 0.2. Every optional
term is an object or ``None``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from .kernels import KERNELS, WENDLAND, Kernel
from .physics.correction import KernelCorrection
from .physics.filters import ShepardFilter
from .physics.sps import SPSTurbulence
from .physics.viscosity import ArtificialViscosity, LaminarViscosity
from .physics.xsph import XSPH


@dataclass(frozen=True)
class Scheme:
    kernel: Kernel = WENDLAND
    h_factor: float = 1.3
    cfl: float = 0.2
    gravity: float = 9.81
    laminar: LaminarViscosity | None = field(default_factory=LaminarViscosity)
    sps: SPSTurbulence | None = field(default_factory=SPSTurbulence)
    artificial: ArtificialViscosity | None = None
    xsph: XSPH | None = field(default_factory=XSPH)
    shepard: ShepardFilter | None = field(default_factory=ShepardFilter)
    correction: KernelCorrection | None = field(default_factory=KernelCorrection)

    def __post_init__(self):
        if not 0.5 <= self.h_factor <= 2.5:
            raise ValueError(f"scheme.h_factor = {self.h_factor}: allowed range 0.5 to 2.5 (h = h_factor * dx)")
        if not 0.0 < self.cfl <= 0.5:
            raise ValueError(f"scheme.cfl = {self.cfl}: allowed range (0, 0.5]")
        if self.artificial is not None and not 0.0 <= self.artificial.alpha <= 1.0:
            raise ValueError(f"scheme.artificial.alpha = {self.artificial.alpha}: allowed range [0, 1]")
        if self.xsph is not None and not 0.0 <= self.xsph.eps <= 1.0:
            raise ValueError(f"scheme.xsph.eps = {self.xsph.eps}: allowed range [0, 1]")
        if self.shepard is not None and self.shepard.every < 1:
            raise ValueError(f"scheme.shepard.every = {self.shepard.every}: allowed range >= 1 step")

    @classmethod
    def validated(cls, alpha: float) -> "Scheme":
        """The scheme the presets run: the paper's, plus artificial viscosity ``alpha``,
        without the Bonet-Lok correction.

        Measured (hydrostatic tank, dx = 0.02 m, layer pressures averaged over t = 1-3 s):
        with the correction the pressure 4-5 layers below the free surface is 5-7 % below
        rho0 g (H - y); without it every layer but the top two is within 2.5 %. The dam-break
        front is the same either way (within 1 %). Artificial viscosity: DESIGN §6 (laminar
        + SPS alone leaves 2-4x more pressure noise)."""
        return cls(artificial=ArtificialViscosity(alpha=alpha), correction=None)

    def smoothing_length(self, dx: float) -> float:
        """h = h_factor * dx (m); the paper uses h = 1.3 dx."""
        return self.h_factor * dx

    def with_(self, **changes) -> "Scheme":
        return replace(self, **changes)

    @staticmethod
    def kernel_named(name: str) -> Kernel:
        if name not in KERNELS:
            raise ValueError(f"kernel = {name!r}: allowed {sorted(KERNELS)}")
        return KERNELS[name]

    @classmethod
    def from_dict(cls, d: dict) -> "Scheme":
        """Inverse of :meth:`describe` (used to rebuild a case on resume)."""
        opts = {"laminar": LaminarViscosity, "sps": SPSTurbulence, "artificial": ArtificialViscosity,
                "xsph": XSPH, "shepard": ShepardFilter, "correction": KernelCorrection}
        kw = {k: (None if d.get(k) is None else c(**d[k])) for k, c in opts.items()}
        return cls(kernel=cls.kernel_named(d["kernel"]), h_factor=d["h_factor"], cfl=d["cfl"],
                   gravity=d["gravity"], **kw)

    def describe(self) -> dict:
        """The scheme as plain values (for summary.json)."""
        opt = lambda o: None if o is None else {k: getattr(o, k) for k in o.__dataclass_fields__}
        return {
            "kernel": self.kernel.name, "h_factor": self.h_factor, "cfl": self.cfl,
            "gravity": self.gravity, "laminar": opt(self.laminar), "sps": opt(self.sps),
            "artificial": opt(self.artificial), "xsph": opt(self.xsph),
            "shepard": opt(self.shepard), "correction": opt(self.correction),
            "integrator": "predictor-corrector (Monaghan 1989)",
        }
