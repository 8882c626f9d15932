import numpy as np
import pytest

from sphillway.physics.eos import TaitEOS, tait_density, tait_pressure


def test_round_trip():
    eos = TaitEOS(c0=30.0)
    rho = np.linspace(990.0, 1030.0, 41)
    assert np.allclose(eos.density(eos.pressure(rho)), rho, rtol=1e-13)
    for r in rho:
        assert tait_density(tait_pressure(r, eos.rho0, eos.b), eos.rho0, eos.b) == pytest.approx(r, rel=1e-13)


def test_constants():
    eos = TaitEOS.for_speed(4.0)
    assert eos.c0 == 40.0
    assert eos.b == pytest.approx(40.0 ** 2 * 1000.0 / 7.0)
    assert eos.pressure(1000.0) == 0.0
    # small compression: dP/drho = c0^2 at rho0
    assert (eos.pressure(1000.001) - eos.pressure(999.999)) / 0.002 == pytest.approx(1600.0, rel=1e-6)
