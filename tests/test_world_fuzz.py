"""Fuzzing GridWorld.from_json: any text gives a GridWorld or an InvalidWorld, quickly.

Structured mutations of valid worlds (fields deleted, renamed or replaced by wrong types, huge,
negative, NaN and infinite numbers, deep nesting) and raw text. 300 examples per test by default;
``HYPOTHESIS_PROFILE=soak`` runs 20 000.
"""

from __future__ import annotations

import json
import os
import time

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from mwnav.world import GridWorld, InvalidWorld  # noqa: E402

settings.register_profile(
    "default", max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile(
    "soak", max_examples=20_000, deadline=None, suppress_health_check=list(HealthCheck)
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

FIELDS = ("size", "start", "goal", "waypoints", "obstacles", "cell_size")
VALID = json.loads(GridWorld.random(0).to_json())
# Ten seconds per call is far above what any input takes (milliseconds): it only catches hangs.
HANG = 10.0

huge_ints = st.sampled_from([10**6, 10**18, 10**400, -(10**400), 2**63, -1, 0, 201])
odd_floats = st.sampled_from(
    [float("nan"), float("inf"), -float("inf"), 5e-324, 1e300, -0.0, 0.5, 0.09, 100.01]
)
literals = st.one_of(
    st.integers(min_value=-(10**6), max_value=10**6),
    huge_ints,
    odd_floats,
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.none(),
    st.text(max_size=8),
)
values = st.recursive(
    literals,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=3), inner),
    max_leaves=12,
)


def _nested(depth: int, leaf: object) -> object:
    for _ in range(depth):
        leaf = [leaf]
    return leaf


@st.composite
def mutated_worlds(draw) -> dict:
    data = dict(VALID)
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        key = draw(st.sampled_from(FIELDS))
        action = draw(st.sampled_from(["delete", "rename", "replace", "nest", "cell", "number"]))
        if action == "delete":
            data.pop(key, None)
        elif action == "rename":
            data[draw(st.text(min_size=1, max_size=10))] = data.pop(key, None)
        elif action == "replace":
            data[key] = draw(values)
        elif action == "nest":
            data[key] = _nested(draw(st.integers(min_value=1, max_value=200)), data.get(key))
        elif action == "cell":  # one cell of a list (or the cell itself) changed
            cells = data.get(key)
            if isinstance(cells, list) and cells:
                cells = list(cells)
                cells[draw(st.integers(0, len(cells) - 1))] = [draw(literals), draw(literals)]
                data[key] = cells
        else:
            data[key] = draw(st.one_of(huge_ints, odd_floats))
    return data


def _text(data: dict) -> str:
    try:
        return json.dumps(data)  # NaN/Infinity written as JSON's extensions, which json reads
    except (ValueError, RecursionError):
        return json.dumps(VALID)


def _total(text: str) -> None:
    start = time.perf_counter()
    try:
        world = GridWorld.from_json(text)
    except InvalidWorld as err:
        message = str(err)
        assert message and "\n" not in message and len(message) < 400, message
    else:
        assert isinstance(world, GridWorld)
        assert GridWorld.from_json(world.to_json()) == world
    assert time.perf_counter() - start < HANG


@given(mutated_worlds())
def test_mutated_worlds_give_a_world_or_invalid_world(data):
    _total(_text(data))


@given(st.text(max_size=200))
def test_raw_text_gives_a_world_or_invalid_world(text):
    _total(text)


@given(
    st.integers(min_value=0, max_value=len(json.dumps(VALID))),
    st.text(alphabet='[]{}",:0123456789.eE-+ nNaIfty\\', max_size=60),
)
def test_spliced_json_gives_a_world_or_invalid_world(at, insert):
    base = json.dumps(VALID)
    _total(base[:at] + insert + base[at:])


@given(st.integers(min_value=33, max_value=200_000), st.sampled_from(["[]", "{}", '{"a":}']))
def test_deep_nesting_is_refused_by_the_scan(depth, pair):
    text = pair[0] * depth + pair[1:] * depth if pair != '{"a":}' else '{"a":' * depth + "}" * depth
    with pytest.raises(InvalidWorld, match=r"nests \d+ brackets deep"):
        GridWorld.from_json(text)


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100000 + "]" * 100000,
        '{"size": 10, "cell_size": ' + "9" * 400 + "}",
        '{"size": ' + "9" * 5000 + "}",
        json.dumps({**VALID, "cell_size": 1e400}),
        json.dumps({**VALID, "size": 10**400}),
        json.dumps({**VALID, "size": 10**18}),
        json.dumps({**VALID, "cell_size": 5e-324}),
        json.dumps({**VALID, "cell_size": 0.05}),
        json.dumps({**VALID, "start": [10**5000 // 10**4000, 0]}),
        json.dumps({**VALID, "obstacles": [[1, 1]] * 1000}),  # repeats are fine
    ],
)
def test_reported_inputs(text):
    _total(text)


def _endless():
    while True:
        yield (1, 1)


api_values = st.one_of(
    values, st.just(_endless), st.builds(lambda n: [(1, 1)] * n, st.integers(0, 50))
)


@given(st.fixed_dictionaries({key: api_values for key in FIELDS}), st.sets(st.sampled_from(FIELDS)))
def test_constructor_gives_a_world_or_invalid_world(changes, keep):
    kwargs = {k: (v() if v is _endless else v) for k, v in changes.items() if k not in keep}
    kwargs = {**{k: VALID[k] for k in FIELDS}, **kwargs}
    start = time.perf_counter()
    try:
        GridWorld(**kwargs)
    except InvalidWorld as err:
        assert "\n" not in str(err) and len(str(err)) < 400, str(err)
    assert time.perf_counter() - start < HANG
