"""Random input: every configuration and array is accepted or refused with an error that names it.

The examples per test come from the hypothesis profile: "default" (60, in `make test`) or "fuzz"
(2000, `make fuzz`)."""

import json
import re

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

import vdwdrop
from vdwdrop import config

OPTION_KEYS = [o.key for o in config.OPTIONS]
SECTIONS = sorted({k.split(".")[0] for k in OPTION_KEYS})


def named_keys(message):
    """The configuration keys (section.name) and sections that an error message names."""
    keys = {k for k in OPTION_KEYS if re.search(r"(?<![\w.])" + re.escape(k) + r"(?![\w])", message)}
    keys |= set(re.findall(r"'([a-z_]+\.[A-Za-z_]+)'", message))
    return keys


@given(st.dictionaries(
    st.sampled_from(OPTION_KEYS + ["model.eat", "drop.n", "output"]),
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6), st.booleans(),
              st.text(max_size=8), st.lists(st.floats(-5, 500), max_size=3)),
    max_size=4))
@example({"model.alpha": 50000001.0})  # found by hypothesis: the Maxwell construction's spinodal search failed
def test_random_configs_are_valid_or_an_error_naming_the_key(entries):
    raw = {}
    for key, value in entries.items():
        sec, _, name = key.partition(".")
        raw.setdefault(sec, {})[name or "x"] = value
    try:
        cfg = config.validate_config(raw)
    except config.ConfigError as err:
        message = str(err)
        # It names a key that was set, or the key that the set ones put out of range.
        assert [k for k in entries if k in message] or named_keys(message), message
        return
    assert cfg["model"]["dt"] > 0 and cfg["model"]["H"] >= cfg["model"]["h"]
    json.dumps(cfg)


DROP_PARAMETERS = ("positions", "velocities", "temperature", "density", "mass")


@given(st.integers(0, 6), st.integers(1, 3), st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=40),
       st.one_of(st.floats(allow_nan=True), st.lists(st.floats(allow_nan=True), max_size=6)))
def test_random_arrays_give_a_drop_or_an_error_naming_the_array(n, cols, values, temperature):
    arr = np.resize(np.asarray(values or [0.0], dtype=float), n * cols).reshape(n, cols)
    try:
        d = vdwdrop.Drop(arr, temperature=temperature)
    except ValueError as err:
        assert any(p in str(err) for p in DROP_PARAMETERS), str(err)
        return
    assert np.all(np.isfinite(d.positions)) and np.all(d.temperature >= 0)
    if len(d) > 0:
        try:
            integ = vdwdrop.Integrator(d)
            integ.run(5)
        except ValueError as err:
            assert any(p in str(err) for p in DROP_PARAMETERS), str(err)
        except vdwdrop.NumericalError as err:
            assert err.quantity in ("density", "temperature", "position", "velocity") and str(err.particle) in str(err)
