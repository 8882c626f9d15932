"""float32 pair arithmetic (the scheme key ``pair_precision``, issue 26 item 5): the variant is
really single precision, agrees with float64 to single precision on a disordered state, and keeps
the dam break's front; the key is checked."""
import dataclasses

import numpy as np
import pytest

from sphillway.cases import CaseError, build_preset
from sphillway.cases.casefile import load_case_file
from sphillway.core.compiled import pair_float, single_precision
from sphillway.core.state import FLUID
from sphillway.physics.kernels import WENDLAND, kernel_grad_factor
from sphillway.simulation import Simulation
from sphillway.solver.model import Model
from sphillway.solver.scheme import Scheme

from dam_break_bands import assert_front_in_the_experiments_bands


def test_the_single_precision_variant_computes_in_float32():
    """The variant of an @njit function: float32 in, float32 out (its float literals and the
    module's float constants taken as float32, not promoting the arithmetic back to float64),
    within float32's rounding of the float64 value; ``pair_float`` rounds there only."""
    grad = single_precision(kernel_grad_factor)
    q, h = np.float32(0.7), np.float32(0.013)
    value = grad(WENDLAND.code, q, h)  # numba hands a float32 result back as a Python float
    assert value == pytest.approx(kernel_grad_factor(WENDLAND.code, float(q), float(h)), rel=1e-6)
    assert value != kernel_grad_factor(WENDLAND.code, float(q), float(h))
    assert [str(sig.return_type) for sig in grad.nopython_signatures] == ["float32"]
    assert pair_float(1.0 + 1e-12) == 1.0 + 1e-12
    assert single_precision(pair_float)(1.0 + 1e-12) == np.float32(1.0)


@pytest.fixture(scope="module")
def disordered_dam_break():
    """The dam break at dx 0.02 m after 300 steps (the column collapsing: walls, a free surface,
    every pair term at work)."""
    case = build_preset("dam-break", dx=0.02, t_end=0.62)
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    sim.run(stop_step=300)
    return case, sim.model.particles.copy()


def _one_pass(case, particles, precision):
    model = Model(particles.copy(), case.scheme.with_(pair_precision=precision), case.eos, case.dx, list_margin=0.3)
    model.prepare_step(0, 1e-5)
    r = model.rates(0.0)
    fluid = model.particles.kind == FLUID
    return {k: getattr(r, k)[fluid].copy() for k in ("ax", "ay", "drho", "signal")} | {
        "shift": model._shift_sums[fluid].astype(float)}


def test_float32_rates_agree_with_float64_to_single_precision(disordered_dam_break):
    """One interaction pass in each precision on the same state: each rate within 5e-5 of its
    field's rms (float32's 6e-8 grown by ~20 terms a sum of either sign; measured 2026-12-24: ay
    9.3e-6, drho 7.6e-6, ax 6.0e-6; drho was 2.5e-4 while the density diffusion took the
    difference of two float32 densities of ~1000 kg/m^3), and not equal to it (the pass did
    compute in float32)."""
    case, particles = disordered_dam_break
    double, single = _one_pass(case, particles, "float64"), _one_pass(case, particles, "float32")
    for name in double:
        scale = np.sqrt(np.mean(double[name] ** 2))
        difference = np.max(np.abs(single[name] - double[name])) / scale
        assert 0.0 < difference < 5e-5, (name, difference)


def test_a_float32_dam_break_keeps_the_fronts_bands():
    """The dam break (dx 0.02 m) in float32: the front against Koshizuka & Oka in the bands the
    float64 run is held to (tests/dam_break_bands.py), and 99.9 % of the fluid within 0.5 % of rho0
    at t = 0.62 s (measured 2026-12-24: float64 0.347 %, float32 0.367 %; the densest one or two
    particles 0.49 % in float64 and 0.44-1.08 % in float32 as
    the rounding changes their history)."""
    case = build_preset("dam-break", dx=0.02, t_end=0.62)
    case = dataclasses.replace(case, scheme=case.scheme.with_(pair_precision="float32"))
    sim = Simulation(case, progress_seconds=1e9, snapshots=False)
    sim.run()
    assert_front_in_the_experiments_bands(sim)
    p = sim.particles
    assert np.percentile(np.abs(p.rho[p.kind == FLUID] / 1000.0 - 1.0), 99.9) < 0.005


def test_the_case_file_key(tmp_path):
    """``pair_precision`` in [scheme]: float32 kept in the run's description (a resumed run
    keeps it), another value refused naming the key and the choices (the CUDA kernels take
    float32 too: tests/test_cuda_backend.py)."""
    path = tmp_path / "case.toml"
    path.write_text('[case]\npreset = "dam-break"\ndx = 0.05\n[scheme]\npair_precision = "float32"\n')
    scheme = load_case_file(path).scheme
    assert scheme.pair_precision == "float32"
    assert Scheme.from_dict(scheme.describe()).pair_precision == "float32"
    assert Scheme.from_dict({k: v for k, v in scheme.describe().items() if k != "pair_precision"}).pair_precision \
        == "float64"
    path.write_text('[case]\npreset = "dam-break"\ndx = 0.05\n[scheme]\npair_precision = "float16"\n')
    with pytest.raises(CaseError, match="pair_precision.*float64.*float32"):
        load_case_file(path)
