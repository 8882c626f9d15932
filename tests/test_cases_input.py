"""Bad input stops before any compute, naming the field and the allowed range."""
import pytest

from sphillway.cases import PRESETS, CaseError, build_preset
from sphillway.cli import main


def test_unknown_preset_names_nearest():
    with pytest.raises(CaseError, match=r"dam-brake.*did you mean 'dam-break'"):
        build_preset("dam-brake")


@pytest.mark.parametrize("name", sorted(PRESETS))
@pytest.mark.parametrize("dx, match", [(0.0, "dx = 0.0 m: must be > 0"), (-0.01, "must be > 0"),
                                        (0.5, "too coarse.*allowed range 0 < dx <=")])
def test_bad_dx(name, dx, match):
    with pytest.raises(CaseError, match=match):
        build_preset(name, dx=dx)


@pytest.mark.parametrize("t_end", [0.0, -1.0])
def test_bad_t_end(t_end):
    with pytest.raises(CaseError, match=r"t_end = .* must be > 0"):
        build_preset("dam-break", t_end=t_end)


def test_too_much_memory():
    with pytest.raises(CaseError, match=r"GiB are available; allowed range dx >="):
        build_preset("dam-break", dx=1e-5)


def test_cli_reports_bad_input(capsys):
    assert main(["run", "dam-break", "--dx", "-1", "--out", "/nonexistent/x"]) == 2
    assert "dx = -1.0 m: must be > 0" in capsys.readouterr().err
    assert main(["run", "hydrostatic", "--out", "/nonexistent/x"]) == 2
    assert "did you mean 'hydrostatic-tank'" in capsys.readouterr().err


def test_cli_lists_cases(capsys):
    assert main(["cases"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in PRESETS)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_runs_a_few_steps(name):
    from sphillway.simulation import Simulation
    case = build_preset(name, dx=0.05)
    sim = Simulation(case, t_end=10 * case.scheme.cfl * 1.3 * 0.05 / case.eos.c0)
    s = sim.run()
    assert s["status"] == "finished" and s["steps"] >= 5
    assert s["mass_present_kg_per_m"] == s["mass_in_kg_per_m"]
