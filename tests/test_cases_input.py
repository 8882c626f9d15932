"""Bad input stops before any compute, naming the field and the allowed range."""
import re
import pytest

from sphillway.cases import PRESETS, CaseError, build_preset
from sphillway.cli import main
from sphillway.solver.scheme import Scheme


def test_unknown_preset_names_nearest():
    with pytest.raises(CaseError, match=r"dam-brake.*did you mean 'dam-break'"):
        build_preset("dam-brake")


@pytest.mark.parametrize("name", sorted(PRESETS))
@pytest.mark.parametrize("dx, match", [(0.0, "dx = 0.0 m: must be > 0"), (-0.01, "must be > 0"),
                                        (0.5, "too coarse.*allowed range 0 < dx <=")])
def test_bad_dx(name, dx, match):
    with pytest.raises(CaseError, match=match):
        build_preset(name, dx=dx)


@pytest.mark.parametrize("t_end, message", [(0.0, "allowed range 0 < t_end <= 1e"), (-1.0, "allowed range 0 <"),
                                            (1e300, "allowed range 0 < t_end <= 1e+06 s"),
                                            (float("inf"), "must be a finite number"),
                                            (float("nan"), "must be a finite number")])
def test_bad_t_end(t_end, message):
    with pytest.raises(CaseError, match=r"t_end = .*" + re.escape(message)):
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
    from sphillway.cases import COARSEST_DX
    from sphillway.simulation import Simulation
    case = build_preset(name, dx=COARSEST_DX[name])
    sim = Simulation(case, t_end=10 * case.scheme.cfl * case.scheme.h_factor * case.dx / case.eos.c0)
    s = sim.run()
    assert s["status"] == "finished" and s["steps"] >= 5
    # the mass ledger closes: what came in = what is there + what left (outlet, inlet back-flow)
    assert abs(s["mass_balance_error_kg_per_m"]) <= 1e-12 * s["mass_in_kg_per_m"]


def test_c0_follows_the_ten_times_rule_and_can_be_overridden(capsys):
    import math
    case = build_preset("dam-break", dx=0.05)
    assert case.eos.c0 == pytest.approx(10 * math.sqrt(2 * 9.81 * 2.0))
    assert build_preset("dam-break", dx=0.05, c0=30.0).eos.c0 == 30.0


@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
def test_every_kernel_runs_the_tank(kernel):
    import numpy as np

    from sphillway.solver.scheme import Scheme
    from sphillway.simulation import Simulation
    scheme = Scheme.standard(0.1).with_(kernel=Scheme.kernel_named(kernel))
    case = build_preset("hydrostatic-tank", dx=0.05, t_end=0.05, scheme=scheme)
    s = Simulation(case).run()
    assert s["status"] == "finished" and s["scheme"]["kernel"] == kernel
    assert np.all(np.isfinite(case.particles.rho))


def test_scheme_rejects_out_of_range_values():
    from sphillway.physics.viscosity import ArtificialViscosity
    from sphillway.solver.scheme import Scheme
    with pytest.raises(ValueError, match=r"cfl = 0.9: allowed range 0.01 to 0.5"):
        Scheme(cfl=0.9)
    with pytest.raises(ValueError, match=r"alpha = 2.0: allowed range 0 to 1"):
        Scheme(artificial=ArtificialViscosity(alpha=2.0))
    with pytest.raises(ValueError, match=r"kernel = 'gauss': allowed \['cubic', 'wendland'\]"):
        Scheme.kernel_named("gauss")


def test_cli_scheme_options(tmp_path, capsys):
    import json
    out = tmp_path / "t"
    assert main(["run", "hydrostatic-tank", "--dx", "0.05", "--t-end", "0.01", "--kernel", "cubic",
                 "--alpha", "0.2", "--c0", "30", "--no-snapshots", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["scheme"]["kernel"] == "cubic" and s["scheme"]["artificial"] == {"alpha": 0.2}
    assert s["c0_m_per_s"] == 30.0
    assert main(["run", "hydrostatic-tank", "--alpha", "3", "--out", str(out)]) == 2
    assert "alpha = 3.0: allowed range 0 to 1" in capsys.readouterr().err


def test_cli_scheme_keys(tmp_path, capsys):
    """``--scheme KEY=VALUE`` sets any [scheme] key, on a preset and over a case file; a bad
    key or value is refused naming it, before any step."""
    import json
    from sphillway.cases.casefile import case_template
    out = tmp_path / "t"
    assert main(["run", "hydrostatic-tank", "--dx", "0.05", "--t-end", "0.01", "--scheme", "delta=0.1",
                 "--scheme", "shifting=2", "--scheme", "boundary=mdbc", "--alpha", "0", "--no-snapshots",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())["scheme"]
    assert s["diffusion"]["delta"] == 0.1 and s["shifting"]["coefficient"] == 2.0 and s["boundary"] == "mdbc"
    assert s["artificial"] is None
    path = tmp_path / "db.toml"
    path.write_text(case_template("dam-break"))
    assert main(["run", str(path), "--dx", "0.05", "--t-end", "0.01", "--scheme", "shepard_every=0",
                 "--no-snapshots", "--out", str(tmp_path / "f")]) == 0
    assert json.loads((tmp_path / "f" / "summary.json").read_text())["scheme"]["shepard"] is None
    assert main(["run", "hydrostatic-tank", "--scheme", "shifting=9", "--out", str(tmp_path / "x")]) == 2
    assert "shifting = 9: allowed range 0 to 6" in capsys.readouterr().err
    assert main(["run", "hydrostatic-tank", "--scheme", "detla=0.1", "--out", str(tmp_path / "y")]) == 2
    assert "delta" in capsys.readouterr().err  # the nearest valid name
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_the_scheme_base_names_the_campaigns_choice_and_the_other_keys_change_it():
    """The presets' own scheme is the campaign's choice, ``base = "delta-shifting"``: no
    artificial viscosity and no Shepard filter, delta-SPH 0.1 and shifting A = 2 on the
    preset's own kernel, h and walls; ``base = "artificial-viscosity"`` is the presets' scheme
    before it (Scheme.standard with the preset's alpha); a key given beside a base changes it
    (alpha 0.01 back on), and an unknown base is refused by name."""
    from sphillway.cases import PRESET_SCHEME
    from sphillway.cases.casefile import scheme_from_values
    from sphillway.cases.meireles_matos import ALPHA
    named = PRESET_SCHEME["meireles-matos"]
    s = scheme_from_values({"base": "delta-shifting"}, named)
    assert s.artificial is None and s.shepard is None and s.diffusion.delta == 0.1 and s.diffusion.hydrostatic
    assert s.shifting.coefficient == 2.0 and (s.kernel, s.h_factor, s.boundary) == (named().kernel, named().h_factor,
                                                                                     "dbc")
    assert scheme_from_values({}, named) == named() == s == scheme_from_values({"base": "preset"}, named)
    assert scheme_from_values({"base": "delta-shifting", "alpha": 0.01}, named).artificial.alpha == 0.01
    before = scheme_from_values({"base": "artificial-viscosity"}, named)
    assert before == Scheme.standard(ALPHA) and before.shepard.every == 30 and before.diffusion is None
    assert scheme_from_values({"base": "artificial-viscosity", "alpha": 0.1}, named).artificial.alpha == 0.1
    # every preset names all three; the poiseuille's own has no artificial viscosity to keep
    for name, scheme in PRESET_SCHEME.items():
        assert [scheme(b) for b in ("preset",)] == [scheme()], name
        assert scheme("artificial-viscosity").shifting is None and scheme("delta-shifting").artificial is None, name
    with pytest.raises(CaseError, match="base.*delta-shifting"):
        scheme_from_values({"base": "delta"}, named)


def test_option_of_another_preset_is_rejected(capsys):
    assert main(["run", "dam-break", "--hc", "0.07", "--out", "/nonexistent/x"]) == 2
    assert "unknown key 'hc' in dam-break" in capsys.readouterr().err


def test_a_case_file_s_cfl_follows_its_integrator_unless_given(tmp_path):
    """The template leaves cfl automatic (the integrator's, scheme.STABLE_CFL); a case file that
    picks pec runs at pec's 0.2, not ab3's 0.3 (pec at 0.3 spreads the dam break's density to
    947-1101 kg/m^3), and a cfl it gives is kept."""
    from sphillway.cases.casefile import case_template, load_case_file
    from sphillway.solver.scheme import STABLE_CFL
    path = tmp_path / "db.toml"
    template = case_template("dam-break")
    path.write_text(template)
    assert load_case_file(path).scheme.cfl == STABLE_CFL["ab3"] == 0.3
    path.write_text(template.replace('integrator = "ab3"', 'integrator = "pec"'))
    assert load_case_file(path).scheme.cfl == STABLE_CFL["pec"] == 0.2
    path.write_text(template.replace('integrator = "ab3"', 'integrator = "pec"').replace("# cfl =", "cfl = 0.25"))
    assert load_case_file(path).scheme.cfl == 0.25
