"""Property-based fuzzing of what users type: config files and ``--set`` values.

Whatever the input, ``validate`` and ``run`` end with exit status 0 or 2 and one ``error:``
message, never a traceback or an "unexpected" exception; a ``run`` refused at validation
creates nothing on disk. The inputs are random edits of a valid config (any key, any YAML value:
nested containers, huge or non-finite numbers, strings, nulls), random ``--set`` pairs and
random bytes as a config file.
"""

from __future__ import annotations

import copy
import math

import yaml
from click.testing import CliRunner
from conftest import BASE_CONFIG
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from colloidkit.cli import cli
from colloidkit.config import parse_config

EXAMPLES = settings(max_examples=200, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])

scalars = st.one_of(
    st.none(), st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 1e-300, 1e300, 0.5, 2, 3, "rate", "stress", "fcc2", "bcc",
                     "dilute", "stokesian", "far_field", "base", "no_normal", "auto", ""]),
    st.text(max_size=12),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.text(max_size=8), inner, max_size=4)), max_leaves=8)


def _dotted_keys(data: dict, prefix: str = "") -> list[str]:
    out = []
    for key, value in data.items():
        name = f"{prefix}{key}"
        out.extend(_dotted_keys(value, name + ".") if isinstance(value, dict) else [name])
    return out


#: Every key of the resolved base config (all sections, with their defaults).
KNOWN_KEYS = sorted(_dotted_keys(parse_config(copy.deepcopy(BASE_CONFIG)).resolved()))
keys = st.one_of(st.sampled_from(KNOWN_KEYS), st.sampled_from(KNOWN_KEYS),
                 st.text(min_size=1, max_size=16))
#: Numbers in the ranges the physics takes, so that many edits pass validation and reach the
#: model checks at the initial lattice.
plausible = st.one_of(st.floats(min_value=-0.1, max_value=0.7),
                      st.floats(min_value=1e-6, max_value=20),
                      st.integers(min_value=-2, max_value=400))
edit_values = st.one_of(plausible, plausible, values)
set_values = st.one_of(plausible.map(repr), plausible.map(repr), st.text(max_size=20))


def _set_in(data: dict, dotted: str, value) -> None:
    *path, last = dotted.split(".")
    node = data
    for part in path:
        if not isinstance(node.get(part), dict):
            node[part] = {}
        node = node[part]
    node[last] = value


def _invoke(args: list[str]):
    return CliRunner().invoke(cli, args, catch_exceptions=True)


def _assert_clean_exit(result, allowed=(0, 2)) -> None:
    text = result.output + (result.stderr if result.stderr_bytes else "")
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}")
    assert result.exit_code in allowed, text
    event(f"exit {result.exit_code}")
    assert "Traceback" not in text and "error: unexpected " not in text, text
    if result.exit_code == 2:
        assert "error:" in text, text


def _yaml_text(data) -> str:
    """YAML for data that safe_dump can write; non-finite floats as YAML's .nan / .inf."""
    return yaml.safe_dump(data, allow_unicode=True)


@EXAMPLES
@given(edits=st.lists(st.tuples(keys, edit_values), min_size=1, max_size=3),
       drop=st.sets(st.sampled_from(sorted(BASE_CONFIG)), max_size=1))
def test_a_randomly_edited_config_validates_or_is_refused_in_one_message(tmp_path_factory, edits,
                                                                          drop):
    data = copy.deepcopy(BASE_CONFIG)
    for section in drop:
        data.pop(section)
    for key, value in edits:
        _set_in(data, key, value)
    root = tmp_path_factory.mktemp("fuzz")
    path = root / "c.yaml"
    path.write_text(_yaml_text(data))
    result = _invoke(["validate", str(path)])
    _assert_clean_exit(result)
    if result.exit_code == 2:
        out = root / "out"
        refused = _invoke(["run", str(path), "--out", str(out), "--quiet"])
        _assert_clean_exit(refused, allowed=(2,))
        assert not out.exists(), "a run refused at validation created its output directory"


@EXAMPLES
@given(pairs=st.lists(st.tuples(keys, set_values), min_size=1, max_size=3))
def test_random_set_values_validate_or_are_refused_in_one_message(tmp_path_factory, pairs):
    path = tmp_path_factory.mktemp("fuzz") / "c.yaml"
    path.write_text(_yaml_text(BASE_CONFIG))
    args = ["validate", str(path)]
    for key, value in pairs:
        args += ["--set", f"{key}={value}"]
    _assert_clean_exit(_invoke(args))


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.binary(max_size=200))
def test_random_bytes_as_a_config_are_refused_in_one_message(tmp_path_factory, raw):
    path = tmp_path_factory.mktemp("fuzz") / "c.yaml"
    path.write_bytes(raw)
    _assert_clean_exit(_invoke(["validate", str(path)]))


def test_the_fuzzer_reaches_both_outcomes(tmp_path):
    """The properties above are not vacuous: the base config validates, a bad edit is refused."""
    path = tmp_path / "c.yaml"
    path.write_text(_yaml_text(BASE_CONFIG))
    assert _invoke(["validate", str(path)]).exit_code == 0
    bad = copy.deepcopy(BASE_CONFIG)
    _set_in(bad, "lattice.phi", math.inf)
    path.write_text(_yaml_text(bad))
    assert _invoke(["validate", str(path)]).exit_code == 2
