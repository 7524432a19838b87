"""Configuration: defaults, overrides, errors that name the key, generated docs."""

import pathlib
import tomllib

import numpy as np
import pytest

from vdwdrop import config


def test_defaults_are_the_paper_case():
    cfg = config.default_config()
    assert cfg["model"]["kernel"] == "hyperbolic" and cfg["model"]["eta"] == 1.0 and cfg["model"]["dt"] == 0.005
    assert cfg["drop"]["nx"] * cfg["drop"]["ny"] == 2500 and cfg["experiment"]["aspect_ratio"] == 4.0
    assert cfg["experiment"]["t_end"] == 400.0
    # chosen by measurement, docs/validation.md: the paper's KGC, the drop condensed with it, and the
    # interface relaxation of the free run's continuity density
    assert cfg["model"]["kgc"] is True and cfg["equilibrate"]["kgc"] is True
    assert cfg["model"]["interface_relaxation"] == 0.3 and cfg["model"]["relaxation_cap"] is True
    assert (cfg["model"]["density"], cfg["model"]["work"], cfg["equilibrate"]["density"]) == (
        "continuity", "own", "normalised_summation")
    assert config.validate_config(cfg) == cfg


def test_overrides_and_toml_round_trip(tmp_path):
    p = tmp_path / "run.toml"
    p.write_text('[model]\neta = 0.1\nkernel = "cubic"\n[experiment]\nshape_times = [0, 10]\n')
    cfg = config.load_config(p, ["experiment.aspect_ratio=2", "model.kgc=true"])
    assert cfg["model"]["eta"] == 0.1 and cfg["model"]["kernel"] == "cubic" and cfg["model"]["kgc"] is True
    assert cfg["experiment"]["aspect_ratio"] == 2.0 and cfg["experiment"]["shape_times"] == [0.0, 10.0]
    assert config.validate_config(tomllib.loads(config.to_toml(cfg))) == cfg


@pytest.mark.parametrize(
    "override, message",
    [
        ("model.eat=1", r"unknown key 'model.eat'; did you mean 'model.eta'\?"),
        ("modle.eta=1", r"unknown key 'modle.eta'; did you mean 'model.eta'\?"),
        ("model.eta=fast", "'model.eta' must be a number"),
        ("model.shepard_every=2.5", "'model.shepard_every' must be an integer"),
        ("model.kgc=1", "'model.kgc' must be true or false"),
        ("model.eta=-1", "'model.eta' = -1.0 is not allowed; it must be >= 0"),
        ("model.dt=0", "'model.dt' = 0.0 is not allowed"),
        ("model.kernel=gauss", "'model.kernel' = 'gauss' is not allowed; choose one of"),
        ("model.H=1.0", "'model.H' = 1.0 is not allowed; it must be >= model.h"),
        ("experiment.aspect_ratio=-4", "'experiment.aspect_ratio'"),
        ("drop.spacing=0.5", "'drop.spacing'.*1/beta"),
        ("model.eta", "--set needs key=value"),
    ],
)
def test_bad_values_name_the_key(override, message):
    with pytest.raises(config.ConfigError, match=message):
        config.load_config(None, [override])


def test_bad_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[model\neta = 1")
    with pytest.raises(config.ConfigError, match="not valid TOML"):
        config.load_config(p)
    with pytest.raises(config.ConfigError, match="cannot read config"):
        config.load_config(tmp_path / "missing.toml")


def test_docs_config_md_is_generated_from_the_table():
    doc = pathlib.Path(__file__).parents[1] / "docs" / "config.md"
    assert doc.read_text().strip() == config.config_markdown().strip(), "regenerate: vdwdrop config --markdown > docs/config.md"
    for o in config.OPTIONS:
        assert f"`{o.key}`" in doc.read_text()


def test_equilibration_time_step_shares_the_equilibrium_drop():
    # A time-step study (docs/validation.md) starts every run from one equilibrium drop: the cache
    # key depends on the step the equilibration takes, not on model.dt alone.
    from vdwdrop.experiment import equilibration_dt, equilibrium_key

    base = config.load_config(None, [])
    fine = config.load_config(None, ["model.dt=0.0025", "equilibrate.dt=0.005"])
    fine_eq = config.load_config(None, ["model.dt=0.0025"])
    assert equilibration_dt(fine) == 0.005 and equilibration_dt(fine_eq) == 0.0025
    assert equilibrium_key(fine) == equilibrium_key(base)
    assert equilibrium_key(fine_eq) != equilibrium_key(base)
    with pytest.raises(config.ConfigError, match="equilibrate.dt"):
        config.load_config(None, ["equilibrate.dt=0.1"])


def test_a_fast_configuration_can_equilibrate_as_the_defaults_do():
    # dt 0.02, Shepard every 5, cohesive every 3 for the oscillation; the equilibration at the
    # defaults' step, filter period and exact cohesive force makes the defaults' drop, bitwise,
    # under the defaults' cache key.
    from vdwdrop.experiment import equilibrate, equilibration_model, equilibrium_key

    small = ["drop.nx=8", "drop.ny=8", "equilibrate.t_min=2", "equilibrate.t_max=4", "equilibrate.check_every=2",
             "equilibrate.cache=false"]
    fast = ["model.dt=0.02", "model.cohesive_every=3"]
    as_defaults = ["equilibrate.dt=0.005", "equilibrate.cohesive_every=1"]
    base = config.load_config(None, small)
    own = config.load_config(None, small + fast)
    shared = config.load_config(None, small + fast + as_defaults)
    m = equilibration_model(shared)
    assert (m["dt"], m["density"], m["cohesive_every"]) == (0.005, "normalised_summation", 1)
    assert equilibration_model(own)["cohesive_every"] == 3
    assert equilibrium_key(shared) == equilibrium_key(base) != equilibrium_key(own)
    with pytest.warns(UserWarning, match="t_max"):
        d_base, i_base = equilibrate(base)
    with pytest.warns(UserWarning, match="t_max"):
        d_shared, i_shared = equilibrate(shared)
    with pytest.warns(UserWarning, match="t_max"):
        d_own, _ = equilibrate(own)
    assert i_shared["steps"] == i_base["steps"] == 800
    assert np.array_equal(d_shared.positions, d_base.positions)
    assert np.array_equal(d_shared.density, d_base.density)
    assert not np.array_equal(d_own.positions, d_base.positions)
    # The paper-style filter for a continuity equilibration alone is a value of its own (20), distinct
    # from "as the model" (-1, the model's 0); a summed equilibration density refuses it, naming the key.
    cont = small + ["equilibrate.density=continuity"]
    on = config.load_config(None, cont + ["equilibrate.shepard_every=20"])
    assert equilibration_model(on)["shepard_every"] == 20
    assert equilibrium_key(on) != equilibrium_key(config.load_config(None, cont)) != equilibrium_key(base)
    with pytest.raises(config.ConfigError, match="'equilibrate.shepard_every' = 20 is not allowed with equilibrate.density"):
        config.load_config(None, small + ["equilibrate.shepard_every=20"])
    with pytest.raises(config.ConfigError, match="'model.shepard_every' = 20 is not allowed with model.density = 'summation'"):
        config.load_config(None, ["model.density=summation", "model.shepard_every=20"])
    with pytest.raises(config.ConfigError, match="equilibrate.shepard_every"):
        config.load_config(None, ["equilibrate.shepard_every=-2"])
    for key in ("model.cohesive_every", "equilibrate.cohesive_every"):
        with pytest.raises(config.ConfigError, match=f"'{key}' = 3 is not allowed with model.scheme"):
            config.load_config(None, ["model.scheme=predictor_corrector", f"{key}=3"])


@pytest.mark.parametrize("key", ["model.cohesive_every", "equilibrate.cohesive_every"])
def test_kgc_cohesive_refuses_multiple_time_stepping_at_load(key):
    # The corrected cohesive force is summed every step: refused when the file is read, not when
    # an Integrator is built for the run (or later, for the equilibration of a sweep's run).
    with pytest.raises(config.ConfigError, match=key):
        config.load_config(None, ["model.kgc_cohesive=true", f"{key}=2"])


def test_kgc_form_shapes_the_equilibrium_key_only_when_the_drop_condenses_with_kgc():
    from vdwdrop.experiment import equilibrium_key

    base = config.load_config(None, ["equilibrate.kgc=false"])
    mean = config.load_config(None, ["equilibrate.kgc=false", "model.kgc_form=\"mean\""])
    assert equilibrium_key(mean) == equilibrium_key(base)
    held = config.load_config(None, ["equilibrate.kgc=true"])
    held_mean = config.load_config(None, ["equilibrate.kgc=true", "model.kgc_form=\"mean\""])
    assert equilibrium_key(held) != equilibrium_key(held_mean)


def test_a_checkpoint_from_before_kgc_form_interface_relaxation_or_its_cap_resumes_as_it_ran():
    from vdwdrop.runner import checkpoint_config

    old = {"model": {"kgc": True}}
    assert config.validate_config(checkpoint_config(old))["model"]["kgc_form"] == "mean"
    assert config.validate_config(checkpoint_config({"model": {"kgc": False}}))["model"]["kgc_form"] == "variational"
    assert checkpoint_config({"model": {"kgc": True, "kgc_form": "variational"}})["model"]["kgc_form"] == "variational"
    # one from before the interface relaxation ran without it
    assert config.validate_config(checkpoint_config(old))["model"]["interface_relaxation"] == 0.0
    relaxed = {"model": {"kgc": True, "interface_relaxation": 2.0}}
    assert checkpoint_config(relaxed)["model"]["interface_relaxation"] == 2.0
    # and one from before the relaxation's cap ran it uncapped
    assert config.validate_config(checkpoint_config(relaxed))["model"]["relaxation_cap"] is False
    capped = {"model": {"kgc": True, "interface_relaxation": 0.3, "relaxation_cap": True}}
    assert checkpoint_config(capped)["model"]["relaxation_cap"] is True
