"""Evolution parameters: SPEC §3 defaults, the TOML file, ``--set``, changes, every refusal."""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import pytest
import tomli_w

from ens3.errors import Ens3Error, ParameterError, is_whole
from ens3.params import (
    FIELDS,
    NAMES,
    Params,
    changes,
    load_params,
    markdown_table,
    parse_set,
    write_params,
)

SPEC_DEFAULTS = {
    "population": 50,
    "selection_pressure": 0.55,
    "selection": "poisson",
    "keep_best": 1,
    "p_insert_neuron": 0.1,
    "p_delete_neuron": 0.1,
    "p_insert_synapse": 0.1,
    "p_delete_synapse": 0.1,
    "connectivity": 0.5,
    "max_hidden": 5,
    "symmetric": False,  # an extension: SPEC §3 has none
    "p_weight": 0.3,
    "sigma_weight": 1.0,
    "limit_weight": 20.0,
    "p_bias": 0.2,
    "sigma_bias": 0.5,
    "limit_bias": 10.0,
    "decay": False,
    "p_decay": 0.1,
    "sigma_decay": 0.1,
    "cost_neuron": 0.0,
    "cost_synapse": 0.0,
    "evaluation_steps": 0,
}

ODD = Params(
    population=7,
    selection_pressure=1 / 3,
    selection="rank",
    keep_best=0,
    p_insert_neuron=0.0,
    p_delete_neuron=1.0,
    p_insert_synapse=0.123456789012345678,
    p_delete_synapse=1e-300,
    connectivity=0.7,
    max_hidden=0,
    symmetric=True,
    p_weight=0.1 + 0.2,
    sigma_weight=2.5e-7,
    limit_weight=1e300,
    p_bias=0.9999999999999999,
    sigma_bias=0.0,
    limit_bias=5e-324,
    decay=True,
    p_decay=0.05,
    sigma_decay=3.0,
    cost_neuron=0.01,
    cost_synapse=12345.678,
    evaluation_steps=2000,
)


def test_defaults_are_spec_section_3():
    assert Params().to_dict() == SPEC_DEFAULTS
    assert list(Params().to_dict()) == list(SPEC_DEFAULTS) == list(NAMES)
    assert {f.name: f.default for f in FIELDS} == SPEC_DEFAULTS
    assert all(type(v) is type(SPEC_DEFAULTS[k]) for k, v in Params().to_dict().items())


def test_params_is_frozen_and_errors_are_user_errors():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Params().population = 3  # type: ignore[misc]
    assert issubclass(ParameterError, Ens3Error)


def test_every_field_is_documented_with_a_range():
    for f in FIELDS:
        assert f.doc and f.symbol and f.range, f.name
        assert f.type in (int, float, str, bool)


def test_construction_validates_and_normalises():
    p = Params(limit_weight=3, population=60.0)
    assert p.limit_weight == 3.0 and type(p.limit_weight) is float
    assert p.population == 60 and type(p.population) is int
    with pytest.raises(ParameterError, match=r"population must be an integer in \[1, 10000\], got 0"):
        Params(population=0)


def test_from_dict_fills_from_base_and_replace_validates():
    base = Params(population=80)
    p = Params.from_dict({"p_weight": 0.5}, base=base)
    assert (p.population, p.p_weight) == (80, 0.5)
    assert Params.from_dict({}).to_dict() == SPEC_DEFAULTS
    assert base.replace(selection="rank").selection == "rank"
    assert base.replace(selection="rank").population == 80
    with pytest.raises(ParameterError, match=r"p_bias must be a number in \[0, 1\], got 2"):
        base.replace(p_bias=2)
    with pytest.raises(ParameterError, match=r"did you mean 'keep_best'"):
        base.replace(keep_bset=2)


@pytest.mark.parametrize(
    ("changes_", "pattern"),
    [
        ({"popluation": 3}, r"src: unknown parameter 'popluation' \(did you mean 'population'\?\)"),
        ({"sigma_weigth": 1}, r"did you mean 'sigma_weight'\?"),
        ({"zzz": 1}, r"unknown parameter 'zzz' \(known: population, selection_pressure"),
        ({"params": {"population": 3}}, r"unknown table \[params\]"),
        ({"population": True}, r"population must be an integer in \[1, 10000\], got true \(a boolean\)"),
        ({"max_hidden": 2.5}, r"max_hidden must be an integer in \[0, 100\], got 2\.5"),
        ({"evaluation_steps": "100"}, r"evaluation_steps must be an integer ≥ 0, got the string"),
        ({"p_weight": "0.5"}, r"p_weight must be a number in \[0, 1\], got the string '0\.5'"),
        ({"sigma_bias": False}, r"sigma_bias must be a number ≥ 0, got false"),
        ({"p_weight": [0.5]}, r"p_weight must be a number in \[0, 1\], got an array"),
        ({"p_insert_neuron": 1.5}, r"p_insert_neuron must be a number in \[0, 1\], got 1\.5"),
        ({"connectivity": -0.1}, r"connectivity must be a number in \[0, 1\], got -0\.1"),
        ({"population": 0}, r"population must be an integer in \[1, 10000\], got 0 \(an integer\)"),
        ({"keep_best": -1}, r"keep_best must be an integer ≥ 0, got -1"),
        ({"limit_weight": 0}, r"limit_weight must be a number > 0, got 0"),
        ({"limit_bias": -1.0}, r"limit_bias must be a number > 0, got -1\.0"),
        ({"cost_neuron": float("inf")}, r"cost_neuron must be a number ≥ 0, got inf"),
        ({"sigma_weight": float("nan")}, r"sigma_weight must be a number ≥ 0, got nan"),
        ({"selection": "Rank"}, r"selection must be one of 'poisson', 'rank', got the string 'Rank'"),
        ({"selection": 1}, r"selection must be one of 'poisson', 'rank', got 1"),
        ({"decay": 1}, r"decay must be true or false, got 1 \(an integer\)"),
        ({"decay": "true"}, r"decay must be true or false, got the string 'true'"),
    ],
)
def test_from_dict_refusals(changes_, pattern):
    with pytest.raises(ParameterError, match=pattern):
        Params.from_dict(changes_, source="src")


def test_from_dict_reports_every_problem_at_once():
    with pytest.raises(ParameterError, match=r"unknown parameter 'xyz'.*; population must be"):
        Params.from_dict({"xyz": 1, "population": -2})


def test_boundaries_are_allowed():
    p = Params.from_dict({"p_weight": 0, "p_bias": 1, "keep_best": 0, "max_hidden": 0, "selection_pressure": 0})
    assert (p.p_weight, p.p_bias, p.selection_pressure) == (0.0, 1.0, 0.0)


def test_toml_round_trip_is_exact(tmp_path):
    path = tmp_path / "params.toml"
    write_params(ODD, path)
    back = load_params(path)
    assert back == ODD
    assert all(type(getattr(back, n)) is type(getattr(ODD, n)) for n in NAMES)
    write_params(Params(), path)  # overwriting works too
    assert load_params(path) == Params()


def test_written_file_is_commented_flat_toml(tmp_path):
    path = tmp_path / "params.toml"
    write_params(ODD, path)
    text = path.read_text(encoding="utf-8")
    assert "re-read at every generation boundary" in text
    assert "--set key=value" in text
    lines = text.splitlines()
    assert lines[0].startswith("# ")
    for f in FIELDS:
        i = next(j for j, line in enumerate(lines) if line.startswith(f"{f.name} = "))
        assert lines[i - 1].startswith("# "), f.name
        comment = " ".join(line[2:] for line in _comment_block(lines, i))
        assert comment.endswith(f"ENS³ default: {_toml(f.default)}."), f.name
        assert f"Allowed: {f.range}." in comment
        assert f.doc.split()[0] in comment
    table = tomllib.loads(text)
    assert list(table) == list(NAMES)  # flat, in field order
    assert not any(isinstance(v, dict) for v in table.values())


def _comment_block(lines, i):
    block = []
    while i > 0 and lines[i - 1].startswith("#"):
        i -= 1
        block.insert(0, lines[i])
    return block


def _toml(value):
    return tomli_w.dumps({"v": value}).strip().removeprefix("v = ")


def test_write_is_atomic_and_leaves_no_temporary_file(tmp_path):
    path = tmp_path / "params.toml"
    write_params(Params(), path)
    path.chmod(0o640)
    write_params(ODD, path)
    assert [p.name for p in tmp_path.iterdir()] == ["params.toml"]
    assert path.stat().st_mode & 0o777 == 0o640  # an existing file keeps its permissions


def test_failed_write_leaves_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "params.toml"
    write_params(Params(), path)

    def boom(*_args):
        raise OSError("disk full")

    monkeypatch.setattr("ens3.params.os.replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_params(ODD, path)
    assert [p.name for p in tmp_path.iterdir()] == ["params.toml"]
    assert load_params(path) == Params()


def test_load_partial_file_uses_base(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("# mine\npopulation = 12\nselection = 'rank'\n", encoding="utf-8")
    assert load_params(path) == Params(population=12, selection="rank")
    base = Params(cost_neuron=0.5)
    assert load_params(path, base=base) == Params(population=12, selection="rank", cost_neuron=0.5)


def test_load_refusals_name_the_file(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("population = 50\np_weight = 0.3\nselection = rank\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=rf"{re.escape(str(path))}: invalid TOML: .*line 3"):
        load_params(path)
    path.write_text("population = 50\npopulation = 60\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=r"invalid TOML: .*line 2"):
        load_params(path)
    path.write_text("polulation = 50\n", encoding="utf-8")
    with pytest.raises(
        ParameterError,
        match=(
            rf"{re.escape(str(path))}: unknown parameter "
            r"'polulation' \(did you mean 'population'\?\)"
        ),
    ):
        load_params(path)
    path.write_text('p_weight = "0.5"\n', encoding="utf-8")
    with pytest.raises(ParameterError, match=r"p\.toml: p_weight must be a number in \[0, 1\]"):
        load_params(path)
    path.write_text("[params]\npopulation = 5\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=r"unknown table \[params\]"):
        load_params(path)
    path.write_bytes(b"population = 5 # \xff\n")
    with pytest.raises(ParameterError, match=r"not UTF-8"):
        load_params(path)
    with pytest.raises(ParameterError, match=r"nothere\.toml: parameter file not found"):
        load_params(tmp_path / "nothere.toml")
    with pytest.raises(ParameterError, match=r"cannot read parameter file"):
        load_params(tmp_path)


def test_parse_set_values():
    p = parse_set(
        [
            "p_weight=0.25",
            "population = 80",
            "limit_weight=7",
            "decay=true",
            "selection=rank",
            "max_hidden=3",
            "max_hidden=4",
        ],
        Params(cost_neuron=0.5),
    )
    assert (p.p_weight, p.population, p.limit_weight, p.decay) == (0.25, 80, 7.0, True)
    assert (p.selection, p.max_hidden, p.cost_neuron) == ("rank", 4, 0.5)
    assert type(p.limit_weight) is float
    assert parse_set(['selection="rank"'], Params()).selection == "rank"
    assert parse_set(["selection='poisson'"], Params(selection="rank")).selection == "poisson"
    assert parse_set([], ODD) == ODD
    assert parse_set(("sigma_weight=1e-3",), Params()).sigma_weight == 0.001


@pytest.mark.parametrize(
    ("item", "pattern"),
    [
        ("population", r"--set population: expected key=value"),
        ("=3", r"--set =3: expected key=value"),
        (
            "popultion=3",
            (
                r"--set popultion=3: unknown parameter 'popultion' \(did you mean "
                r"'population'\?\)"
            ),
        ),
        ("population=0", r"--set population=0: population must be an integer in \[1, 10000\], got 0"),
        ("population=true", r"--set population=true: population must be an integer in \[1, 10000\], got true"),
        ("max_hidden=2.5", r"max_hidden must be an integer in \[0, 100\], got 2\.5"),
        (
            "p_weight=abc",
            (
                r"--set p_weight=abc: p_weight must be a number in \[0, 1\], got the "
                r"string 'abc'"
            ),
        ),
        ('p_weight="0.5"', r"p_weight must be a number in \[0, 1\], got the string '0\.5'"),
        ("p_weight=1.01", r"p_weight must be a number in \[0, 1\], got 1\.01"),
        ("limit_bias=0", r"limit_bias must be a number > 0"),
        ("selection=best", r"--set selection=best: selection must be one of 'poisson', 'rank'"),
        ("decay=True", r"decay must be true or false, got the string 'True'"),
        ("decay=", r"decay must be true or false, got the string ''"),
    ],
)
def test_parse_set_refusals(item, pattern):
    with pytest.raises(ParameterError, match=pattern):
        parse_set(["p_bias=0.5", item], Params())


def test_changes_in_field_order():
    old = Params()
    new = old.replace(cost_synapse=0.1, population=60, selection="rank")
    assert changes(old, new) == [
        ("population", 50, 60),
        ("selection", "poisson", "rank"),
        ("cost_synapse", 0.0, 0.1),
    ]
    assert changes(old, Params()) == []
    assert changes(old, old.replace(limit_weight=20)) == []  # 20 == 20.0


def test_docs_table_matches_the_declarations():
    docs = Path(__file__).resolve().parents[1] / "docs" / "parameters.md"
    assert markdown_table() in docs.read_text(encoding="utf-8"), (
        "docs/parameters.md is out of date: paste ens3.params.markdown_table() into it"
    )


def test_a_whole_number_is_an_integer_of_any_kind_but_never_a_bool():
    import numpy as np

    assert is_whole(3) and is_whole(np.int64(3)) and is_whole(np.uint8(3), 1, 3) and is_whole(-(2**70))
    assert not any(is_whole(v) for v in (True, False, 3.0, "3", None, np.float64(3)))
    assert not is_whole(0, 1) and not is_whole(33, 1, 32) and is_whole(32, 1, 32) and is_whole(0, 0)
