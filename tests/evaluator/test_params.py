"""The model parameters (pianofinger.evaluator.params): TOML round trip and errors."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pianofinger.errors import ParameterError
from pianofinger.evaluator.costs import COST_TERMS
from pianofinger.evaluator.params import (
    DEFAULT_PARAMS,
    HAND_SET_PARAMS,
    LEARNED_PARAMS_FILE,
    PRICE_TABLES,
    ModelParams,
    load_params,
    params_to_toml,
)

FIELDS = [f.name for f in dataclasses.fields(ModelParams) if f.name not in ("weights", "cost_weights")]


def assert_same(a: ModelParams, b: ModelParams):
    for name in FIELDS:
        assert getattr(a, name) == getattr(b, name), name
        assert type(getattr(a, name)) is type(getattr(b, name)), name
    for name in COST_TERMS:
        assert a.weight(name) == b.weight(name), name
        assert a.cost_weight(name) == b.cost_weight(name), name


def write(tmp_path, text: str, name="params.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_defaults_round_trip(tmp_path):
    assert_same(load_params(write(tmp_path, params_to_toml(DEFAULT_PARAMS))), DEFAULT_PARAMS)


def test_an_empty_file_gives_the_defaults(tmp_path):
    assert_same(load_params(write(tmp_path, "")), DEFAULT_PARAMS)


def test_a_file_changes_only_what_it_names(tmp_path):
    loaded = load_params(write(tmp_path, "tip_speed = 0.5\n[cost_weights]\npath = 2.0\n"))
    assert loaded.tip_speed == 0.5 and loaded.cost_weight("path") == 2.0
    assert loaded.cost_weight("posture") == DEFAULT_PARAMS.cost_weight("posture")
    assert loaded.weak_finger_penalty == DEFAULT_PARAMS.weak_finger_penalty
    assert load_params(write(tmp_path, "tip_speed = 0.5\n"), base=HAND_SET_PARAMS).cost_weights == {}


def test_the_shipped_parameters_are_the_learned_file_over_the_hand_set_ones():
    assert DEFAULT_PARAMS == load_params(LEARNED_PARAMS_FILE, base=HAND_SET_PARAMS)
    assert DEFAULT_PARAMS.cost_weights and HAND_SET_PARAMS.cost_weights == {}
    # the fit leaves the pose model alone
    assert all(DEFAULT_PARAMS.weight(name) == HAND_SET_PARAMS.weight(name) for name in COST_TERMS)


def test_weights_default_to_the_table():
    assert all(HAND_SET_PARAMS.weight(name) == term.default_weight for name, term in COST_TERMS.items())
    assert ModelParams(weights={"reach": 5.0}).weight("reach") == 5.0


def test_cost_weights_default_to_the_pose_weights():
    params = ModelParams(weights={"reach": 5.0, "path": 2.0}, cost_weights={"path": 0.1})
    assert params.cost_weight("reach") == 5.0 and params.cost_weight("path") == 0.1
    assert params.cost_weight("posture") == COST_TERMS["posture"].default_weight


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
positive = st.floats(1e-6, 10.0, allow_nan=False)


@settings(
    max_examples=100, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    tip_speed=positive,
    push_constant=positive,
    white_contact_y=st.tuples(*[finite] * 5),
    wrist_height=st.tuples(finite, finite),
    pose_max_iterations=st.integers(1, 1000),
    weights=st.dictionaries(st.sampled_from(sorted(COST_TERMS)), st.floats(0.0, 1e6, allow_nan=False)),
    cost_weights=st.dictionaries(st.sampled_from(sorted(COST_TERMS)), st.floats(0.0, 1e6, allow_nan=False)),
)
def test_any_values_round_trip(tmp_path, tip_speed, push_constant, white_contact_y, wrist_height,
                               pose_max_iterations, weights, cost_weights):
    params = ModelParams(
        tip_speed=tip_speed,
        push_constant=push_constant,
        white_contact_y=white_contact_y,
        wrist_height=wrist_height,
        pose_max_iterations=pose_max_iterations,
        weights=weights,
        cost_weights=cost_weights,
    )
    assert_same(load_params(write(tmp_path, params_to_toml(params))), params)


def test_integers_are_accepted_for_floats(tmp_path):
    params = load_params(write(tmp_path, "tip_speed = 1\nwrist_y = [-1, 0]\n[weights]\nreach = 2\n"))
    assert params.tip_speed == 1.0 and isinstance(params.tip_speed, float)
    assert params.wrist_y == (-1.0, 0.0)
    assert params.weight("reach") == 2.0


def test_unknown_parameter_names_the_file(tmp_path):
    path = write(tmp_path, "tip_speed = 0.3\nfinger_speed = 1.0\n", "mine.toml")
    with pytest.raises(ParameterError, match="finger_speed") as info:
        load_params(path)
    assert str(path) in str(info.value)


PRICES = {
    "succession_prices": ({"24 +3..+4 ww": 0.125, "11 0 bb": 0.0, "31 +1..+2 wb": 2.5}, "12 +1..+2 ww"),
    "chord_prices": ({"15 chord 12 left": 0.125, "14 chord 12 right": 0.0, "23 chord 13+ right": 2.5},
                     "13 chord 4 left"),
    "skip_prices": ({"13 skip +4 right": 0.125, "11 skip 0 left": 0.0, "51 skip -12- right": 2.5}, "12 skip +4 left"),
    "range_prices": ({"1 at 1/5 of 8-12 right": 0.125, "5 at 5/5 of 13+ left": 2.5}, "3 at 3/5 of 0-4 right"),
}


def test_every_price_table_is_exercised():
    assert set(PRICES) == set(PRICE_TABLES)


@pytest.mark.parametrize("table", list(PRICES))
def test_price_tables_round_trip_and_a_written_table_stands_whole(tmp_path, table):
    prices, other = PRICES[table]
    params = dataclasses.replace(HAND_SET_PARAMS, **{table: prices})
    assert getattr(load_params(write(tmp_path, params_to_toml(params))), table) == prices
    base = dataclasses.replace(HAND_SET_PARAMS, **{table: {other: 1.0}})
    # the hand-set parameters written out carry an empty table: no learned price creeps back in
    assert getattr(load_params(write(tmp_path, params_to_toml(HAND_SET_PARAMS)), base=base), table) == {}
    assert getattr(load_params(write(tmp_path, "tip_speed = 0.3\n"), base=base), table) == {other: 1.0}


@pytest.mark.parametrize("table, line, wrong", [
    ("succession_prices", '"24 +9 ww" = 1.0', "24 +9 ww"),
    ("succession_prices", '"24 +3..+4 wc" = 1.0', "24 +3..+4 wc"),
    ("succession_prices", '"24 +3..+4 wb" = -0.5', "24 +3..+4 wb"),
    ("chord_prices", '"51 chord 12" = 1.0', "51 chord 12"),
    ("chord_prices", '"15 chord 12 left" = -0.5', "15 chord 12"),
    ("chord_prices", '"15 chord 12 middle" = 1.0', "15 chord 12 middle"),
    ("skip_prices", '"13 skip +13" = 1.0', "13 skip +13"), ("skip_prices", '"13 skip +4" = -0.5', "13 skip +4"),
    ("skip_prices", '"13 skip" = 1.0', "13 skip"),
    ("range_prices", '"1 at 1/5 of 8-12" = 1.0', "1 at 1/5 of 8-12"),
    ("range_prices", '"6 at 1/5 of 8-12 right" = 1.0', "6 at 1/5 of 8-12 right"),
])
def test_bad_prices_name_the_file(tmp_path, table, line, wrong):
    path = write(tmp_path, f"[{table}]\n{line}\n", "prices.toml")
    with pytest.raises(ParameterError, match=wrong.replace("+", r"\+").replace(".", r"\.")) as info:
        load_params(path)
    assert str(path) in str(info.value)


def test_a_succession_price_written_without_key_colours_stands_for_all_four(tmp_path):
    # as files written before the classes had the keys' colours; a colour class named too keeps its own
    path = write(tmp_path, '[succession_prices]\n"24 +3..+4" = 0.5\n"24 +3..+4 bb" = 0.25\n', "old.toml")
    assert load_params(path).succession_prices == {
        "24 +3..+4 ww": 0.5, "24 +3..+4 wb": 0.5, "24 +3..+4 bw": 0.5, "24 +3..+4 bb": 0.25}


@pytest.mark.parametrize("table, short, full", [("chord_prices", "15 chord 12", "15 chord 12 {}"),
                                                ("skip_prices", "13 skip +4", "13 skip +4 {}")])
def test_a_chord_or_skip_price_written_without_its_hand_stands_for_both(tmp_path, table, short, full):
    # as files written before these classes were kept per hand; a class named with its hand keeps its own price
    path = write(tmp_path, f'[{table}]\n"{short}" = 0.5\n"{full.format("left")}" = 0.25\n', "old.toml")
    assert getattr(load_params(path), table) == {full.format("right"): 0.5, full.format("left"): 0.25}


def test_many_unknown_names_are_listed_in_one_short_line(tmp_path):
    lines = "".join(f'"{a}{b} chord 40" = 1.0\n' for a in range(1, 4) for b in range(4, 6))
    with pytest.raises(ParameterError, match="and 1 more$") as info:
        load_params(write(tmp_path, f"[chord_prices]\n{lines}", "chords.toml"))
    assert "\n" not in str(info.value)


def test_unknown_cost_term_names_the_file(tmp_path):
    path = write(tmp_path, "[weights]\nhappiness = 1.0\n", "weights.toml")
    with pytest.raises(ParameterError, match="happiness") as info:
        load_params(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "text",
    [
        'tip_speed = "fast"',
        "tip_speed = [0.3]",
        "tip_speed = true",
        "white_contact_y = 0.04",
        "white_contact_y = [0.02, 0.04]",
        'white_contact_y = [0.02, 0.04, 0.04, 0.04, "x"]',
        "wrist_y = [-0.2, 0.0, 0.1]",
        'pose_max_iterations = "many"',
        "pose_max_iterations = 2.5",
        'weights = 3.0',
        '[weights]\nreach = "high"',
    ],
)
def test_bad_value_types_raise_parameter_error(tmp_path, text):
    path = write(tmp_path, text + "\n", "bad.toml")
    with pytest.raises(ParameterError) as info:
        load_params(path)
    assert str(path) in str(info.value)


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="TOML"):
        load_params(write(tmp_path, "tip_speed = = 3\n"))
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(ParameterError) as info:
        load_params(missing)
    assert str(missing) in str(info.value)


def test_parameter_error_is_a_user_error():
    from pianofinger.errors import PianofingerError

    assert issubclass(ParameterError, PianofingerError)
