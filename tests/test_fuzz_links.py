"""The link decoder under generated hostile input (Hypothesis; profiles in tests/conftest.py).

``read_link`` on any dict of strings returns a :class:`appkit.ui.LinkState` and never
raises; what it accepts passes the registry's checks and reads back the same; every
encodable value round-trips through its link text; a packed maze comes back as it was,
and any other token is an InputError.
"""

import math
import string

from hypothesis import example, given, strategies as st

import rlcore
from appkit import ui
from rlcore import InputError
from rlcore.maze_edit import grid_rows, pack_maze, unpack_maze

METHOD_KEYS = sorted(
    [f"{owner}_{m}_{p.name}" for owner in ("repr_0", "repr_1", "ctl") for m in rlcore.REGISTRY
     for p in rlcore.REGISTRY[m].params]
    + [f"repr_0_{m}_{name}" for m in rlcore.REGISTRY for name in ("dim", "seed")])
KNOWN_KEYS = sorted(set(METHOD_KEYS) | set(ui.LINK_SETTINGS) | ui.LINK_PARAMS | ui.STREAMLIT_PARAMS |
                    {"repr_0_method", "ctl_method", "cr_window", "maze_arrows", "env_source", "maze_text_x",
                     "cr_run", "__class__", ""})
#: Texts that are numbers at the edges of what a widget holds, or look like numbers and are not.
NUMBERS = ["nan", "NaN", "inf", "-inf", "1e999", "-1e999", "1e308", "1e-320", "0", "-0", "-1", "0.0", "1",
           "200", "201", "2000", "2001", "9007199254740991", "999999999999999", "1000000000", "²", "１２",
           "1" + "0" * 5000, "0x10", "1_000", "1e+5", "1.5e+16", ".5", "5.", "-.5", "+1", "1/2", "10**9"]


def link_texts() -> st.SearchStrategy[str]:
    return st.one_of(
        st.text(max_size=40),
        st.sampled_from(NUMBERS),
        st.integers(-10 ** 20, 10 ** 20).map(str),
        st.floats(allow_nan=True, allow_infinity=True).map(repr),
        st.lists(st.one_of(st.integers(), st.floats(), st.text(max_size=5), st.booleans()), max_size=5)
          .map(lambda v: repr(v).replace("'", '"')),
        st.sampled_from(["true", "false", "'true", "'10", "[", "[1,", "[NaN]", "[Infinity]", "{}", "[[1]]"]),
        st.builds(lambda ch, n: ch * n, st.sampled_from("9a'[\x00"), st.integers(150, 300)),
    )


def maze_tokens() -> st.SearchStrategy[str]:
    return st.one_of(
        st.text(alphabet=string.ascii_letters + string.digits + "-_", max_size=60),
        st.text(max_size=30),
        st.text(alphabet="#.~GXS\n\r \t\ufeffq", max_size=200).map(
            lambda t: pack_maze(t) if t.isascii() else t),
        st.builds(lambda n: pack_maze("#" * n), st.integers(19_990, 40_000)),  # a small "zip bomb"
        st.builds(lambda t, k: pack_maze(t)[:k], st.sampled_from(["###\n#G.\n###", "G." * 500]),
                  st.integers(0, 30)),
    )


def links() -> st.SearchStrategy[dict]:
    key = st.one_of(st.sampled_from(KNOWN_KEYS), st.from_regex(ui.LINK_KEY, fullmatch=True), st.text(max_size=20))
    plain = st.dictionaries(key, link_texts(), max_size=8)
    with_env = st.fixed_dictionaries({}, optional={"env": st.sampled_from(sorted(rlcore.PRESETS) + ["nowhere"]),
                                                   "maze": maze_tokens(), "method": st.text(max_size=10) | st.sampled_from(sorted(rlcore.REGISTRY)),
                                                   "dim": st.sampled_from(NUMBERS), "lecture": st.sampled_from(["1", "0", "yes", "true"])})
    return st.builds(lambda a, b: {**a, **b}, plain, with_env) | st.dictionaries(st.text(max_size=3), st.text(max_size=3),
                                                                                 min_size=75, max_size=90)


@given(params=links())
@example(params={"repr_0_node2vec_p": "nan"})
@example(params={"env": "four-room", "dim": "1" + "0" * 5000})
@example(params={"method": "graphwave", "dim": "3"})
def test_read_link_never_raises_and_what_it_accepts_reads_back(params):
    link = ui.read_link(params)
    assert isinstance(link, ui.LinkState)
    assert all(isinstance(p, str) and p for p in link.problems)
    if link.problems:
        assert link.values == {} and not link.lecture
        return
    for key, value in link.values.items():
        if key.startswith("maze_text_"):
            assert "\n".join(grid_rows(value)) == value
            continue
        if key in ("env_source", "env_preset"):
            continue
        rule = ui.link_rule(key)
        if rule is not None:
            assert rule.check(value) == value  # within the registry's (or the widget's) bounds
        if isinstance(value, float):
            assert math.isfinite(value)
        text = ui.encode_value(value)
        assert text is not None and ui.decode_param(key, text) == value


@given(params=st.dictionaries(st.text(max_size=30), st.text(max_size=30), max_size=6))
def test_read_link_on_arbitrary_text_dicts(params):
    assert isinstance(ui.read_link(params), ui.LinkState)


@given(key=st.sampled_from(KNOWN_KEYS) | st.text(max_size=30), text=link_texts())
def test_decode_param_returns_a_checked_value_or_an_input_error(key, text):
    try:
        value = ui.decode_param(key, text)
    except InputError as err:
        assert str(err)
        return
    rule = ui.link_rule(key)
    if rule is not None:
        assert rule.check(value) == value


@given(text=link_texts())
def test_decode_value_is_total_and_idempotent(text):
    try:
        value = ui.decode_value(text)
    except InputError:
        return
    again = ui.encode_value(value)
    if again is None:  # a list written longer than it came ("[1e5]" -> [100000.0])
        assert isinstance(value, list), value
        return
    assert _same_value(ui.decode_value(again), value)


def _same_value(a, b) -> bool:
    """Equal with the same types, -0.0 told from 0.0; a tuple reads back as a list."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b and math.copysign(1, a) == math.copysign(1, b)
    return type(a) is type(b) and a == b


SCALARS = st.one_of(st.booleans(), st.integers(-10 ** 16, 10 ** 16), st.floats(), st.text(max_size=210))


@given(value=SCALARS | st.lists(SCALARS, max_size=40) | st.tuples(SCALARS, SCALARS))
@example(value=1e16)
@example(value="9" * 200)
@example(value=["\x7f"])
def test_every_encodable_value_round_trips(value):
    text = ui.encode_value(value)
    if text is None:
        scalar_reasons = (
            isinstance(value, float) and not math.isfinite(value),
            isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 15,
            isinstance(value, str) and (not value.isprintable() or len(value) >= ui.MAX_VALUE_CHARS),
            isinstance(value, (list, tuple)),
        )
        assert any(scalar_reasons), value
        return
    assert len(text) <= ui.MAX_VALUE_CHARS
    assert _same_value(ui.decode_value(text), value)


@given(value=st.one_of(st.booleans(), st.integers(-10 ** 14, 10 ** 14),
                       st.floats(allow_nan=False, allow_infinity=False),
                       st.text(alphabet=string.printable.strip() + "λ²√", max_size=150)))
def test_small_plain_values_are_always_encodable(value):
    assert _same_value(ui.decode_value(ui.encode_value(value)), value)


@given(rows=st.integers(1, 40), cols=st.integers(1, 40), data=st.data())
def test_a_packed_maze_unpacks_to_the_same_text(rows, cols, data):
    cells = data.draw(st.text(alphabet="#.~GXS", min_size=rows * cols, max_size=rows * cols))
    text = "\n".join(cells[i * cols:(i + 1) * cols] for i in range(rows))
    assert unpack_maze(pack_maze(text)) == text


@given(token=maze_tokens())
def test_unpack_maze_returns_text_or_an_input_error(token):
    try:
        text = unpack_maze(token)
    except InputError:
        return
    assert isinstance(text, str) and len(text) <= 2 * rlcore.MAX_CELLS + 2


@st.composite
def valid_settings(draw) -> dict:
    """A view a user can make: a method, in-range hyperparameters, a dimension and a seed."""
    name = draw(st.sampled_from(sorted(rlcore.REGISTRY)))
    method = rlcore.REGISTRY[name]
    values = {"repr_0_method": name}
    for p in method.params:
        if p.choices is not None:
            value = draw(st.sampled_from(p.choices))
        elif p.kind is bool:
            value = draw(st.booleans())
        elif p.kind is int:
            value = draw(st.integers(int(p.low) + (1 if p.low_open else 0) if p.low is not None else -10 ** 6,
                                     int(p.high) if p.high is not None else 10 ** 6))
        else:
            value = draw(st.floats(p.low if p.low is not None else -1e6, p.high if p.high is not None else 1e6,
                                   exclude_min=p.low_open))
        values[f"repr_0_{name}_{p.name}"] = value
    values[f"repr_0_{name}_dim"] = draw(st.integers(0, (ui.MAX_APP_DIM - method.min_dim) // method.dim_step)
                                        ) * method.dim_step + method.min_dim
    values[f"repr_0_{name}_seed"] = draw(st.integers(0, 10 ** 12))
    values["cr_lam"] = draw(st.floats(0, 1))
    values["mc_m"] = draw(st.sampled_from(ui.LINK_SETTINGS["mc_m"].choices))
    return values


@given(values=valid_settings(), env=st.sampled_from(sorted(rlcore.PRESETS)))
def test_a_link_of_valid_settings_opens_with_exactly_those_settings(values, env):
    params = {"env": env, **{k: ui.encode_value(v) for k, v in values.items()}}
    link = ui.read_link(params)
    assert not link.problems, link.problems
    assert link.values == {"env_source": "Preset", "env_preset": env, **values}
    assert all(type(link.values[k]) is type(v) for k, v in values.items())
