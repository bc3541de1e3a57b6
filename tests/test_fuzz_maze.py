"""The maze parser under generated hostile input (Hypothesis; profiles in tests/conftest.py).

Every text either parses to a maze that round-trips through the text format
(``parse(text(parse(x))) == parse(x)``) or raises :class:`rlcore.InputError` with a one-line
message; nothing else, and no input takes more than a second (the profile's deadline).
The parser's verdict and rows are compared with an independent reading of the format
written here from the README (``oracle``), so a parser that accepted a bad maze, refused
a good one, or read the rows differently fails the test.
"""

import re

import pytest
from hypothesis import example, given, strategies as st

from rlcore import MAX_CELLS, InputError, parse_maze

CELLS = "#.~GXS"
#: Characters an editor, a paste or a hostile user puts in a maze file besides the cells.
HOSTILE = ["\n", "\r", "\r\n", " ", "\t", "\ufeff", "\x00", "\x0b", "\x0c", "\x85", "\u2028", "\u00a0", "é",
           "g", "0", "\U0001f600", "\ufffd"]
MAX_TEXT = 64_000  # README: a maze text of at most 64,000 characters (64 kB)


def oracle(text: str, require_goal: bool) -> tuple[str, ...] | None:
    """The rows of a valid maze text by the README's rules, or None where it must be refused."""
    if len(text) > MAX_TEXT:
        return None
    if text.startswith("\ufeff"):
        text = text[1:]
    lines = [re.sub(r"[ \t]+$", "", line) for line in re.split(r"\r\n|\r|\n", text)]
    while lines and not lines[-1]:
        lines.pop()
    while lines and not lines[0]:
        lines.pop(0)
    if not lines or "" in lines or len({len(line) for line in lines}) != 1:
        return None
    if any(ch not in CELLS for line in lines for ch in line) or len(lines) * len(lines[0]) > MAX_CELLS:
        return None
    flat = "".join(lines)
    if flat.count("#") == len(flat) or flat.count("S") > 1:
        return None
    if require_goal:
        h, w = len(lines), len(lines[0])
        open_next_to_goal = any(
            lines[r][c] == "G" and any(0 <= r + dr < h and 0 <= c + dc < w and lines[r + dr][c + dc] in ".~XS"
                                       for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)))
            for r in range(h) for c in range(w))
        if not open_next_to_goal:
            return None
    return tuple(lines)


def check(text: str, require_goal: bool = True):
    """Parse ``text``: the maze agrees with the oracle and round-trips, or an InputError does."""
    expected = oracle(text, require_goal)
    try:
        maze = parse_maze(text, "fuzzed", require_goal=require_goal)
    except InputError as err:
        message = str(err)
        assert expected is None, f"refused a valid maze: {message}"
        assert message and "\n" not in message and len(message) < 300 and message.endswith("."), message
        return None
    assert expected is not None, f"accepted an invalid maze {text[:80]!r}"
    assert maze.rows == expected
    assert parse_maze(maze.text, "fuzzed", require_goal=require_goal) == maze  # round trip
    return maze


@st.composite
def valid_rows(draw) -> list[str]:
    """A valid maze: random cells, a goal with an open neighbour, at most one start."""
    h, w = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    if h * w < 2:
        w = 2
    cells = draw(st.lists(st.sampled_from("#....~X"), min_size=h * w, max_size=h * w))
    goal = draw(st.integers(0, h * w - 1))
    r, c = divmod(goal, w)
    neighbours = [(r + dr) * w + c + dc for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))
                  if 0 <= r + dr < h and 0 <= c + dc < w]
    cells[draw(st.sampled_from(neighbours))] = "."
    cells[goal] = "G"
    if draw(st.booleans()):
        cells[draw(st.sampled_from([i for i in range(h * w) if i != goal]))] = "S"
    return ["".join(cells[i * w:(i + 1) * w]) for i in range(h)]


@st.composite
def as_an_editor_writes_it(draw, rows: list[str]) -> str:
    """``rows`` with a BOM, CRLF / CR / LF, trailing spaces and tabs, blank lines around."""
    end = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    blank = st.text(alphabet=" \t", max_size=2)
    before = [draw(blank) for _ in range(draw(st.integers(0, 2)))]
    after = [draw(blank) for _ in range(draw(st.integers(0, 2)))]
    body = [row + draw(st.text(alphabet=" \t", max_size=3)) for row in rows]
    text = end.join(before + body + after) + (end if draw(st.booleans()) else "")
    return ("\ufeff" if draw(st.booleans()) else "") + text


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` after one to three edits: a character replaced, inserted or deleted, a row
    duplicated, cut short or split by a blank line."""
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(text)))
        ch = draw(st.sampled_from(HOSTILE + list(CELLS)))
        edit = draw(st.sampled_from(["replace", "insert", "delete", "blank", "duplicate"]))
        if edit == "replace":
            text = text[:i] + ch + text[i + 1:]
        elif edit == "insert":
            text = text[:i] + ch + text[i:]
        elif edit == "delete":
            text = text[:i] + text[i + 1:]
        elif edit == "blank":
            text = text[:i] + "\n\n" + text[i:]
        else:
            lines = text.split("\n")
            j = draw(st.integers(0, len(lines) - 1))
            text = "\n".join(lines[:j + 1] + lines[j:])
    return text


def huge_texts() -> st.SearchStrategy[str]:
    """Huge rows and huge inputs: up to a million characters, a few rows, some valid-looking."""
    row = st.builds(lambda ch, n: ch * n, st.sampled_from(list(".#G") + ["\x00", "é", " ", "\t"]),
                    st.integers(1, 1_000_000))
    return st.one_of(
        st.lists(row, min_size=1, max_size=4).map("\n".join),
        st.builds(lambda n, end: (("#" * 98 + "G.") + end) * n, st.integers(90, 20_000),
                  st.sampled_from(["\n", "\r\n", "\r"])),
        st.builds(lambda n: "G" + "." * n, st.integers(MAX_CELLS - 5, MAX_CELLS + 5)),
        st.builds(lambda n: "G." + " " * n, st.integers(MAX_TEXT - 10, MAX_TEXT + 10)),
    )


@given(text=st.text(max_size=400), require_goal=st.booleans())
@example(text="\ufeff#####\r\n#..G#\r\n#####\r\n", require_goal=True)
@example(text="###\r#.G\r###\r", require_goal=True)
def test_random_unicode_text(text, require_goal):
    check(text, require_goal)


@given(text=st.lists(st.sampled_from(HOSTILE + list(CELLS) * 4), max_size=300).map("".join),
       require_goal=st.booleans())
def test_text_over_the_maze_alphabet_and_its_neighbours(text, require_goal):
    check(text, require_goal)


@given(rows=valid_rows(), data=st.data())
def test_a_valid_maze_as_an_editor_writes_it_parses_to_its_rows(rows, data):
    text = data.draw(as_an_editor_writes_it(rows))
    maze = check(text)
    assert maze is not None and list(maze.rows) == rows


@given(rows=valid_rows(), data=st.data(), require_goal=st.booleans())
def test_near_valid_mazes(rows, data, require_goal):
    text = data.draw(mutated(data.draw(as_an_editor_writes_it(rows))))
    check(text, require_goal)


@given(text=huge_texts())
def test_huge_rows_and_huge_inputs_are_refused_within_the_deadline(text):
    check(text)


@pytest.mark.parametrize("text, message", [
    ("\ufeff###\n#G.\n###", None),
    ("###\r\n#G.\r\n###\r\n\r\n", None),
    ("###\r#G.\r###", None),
    ("###  \n#G.\t\n### \t\n\n", None),
    ("\n\n###\n#G.\n###", None),
    ("###\n\n#G.\n###", "blank"),
    ("###\n G.\n###", "unknown character ' '"),
    ("###\n#\t.\n#G.", "unknown character '\\\\t'"),
    ("###\n#G\x00\n###", "unknown character '\\\\x00'"),
    ("\ufeff\ufeff###\n#G.\n###", "unknown character '\\\\ufeff'"),
    ("G" + "." * MAX_CELLS, "the limit is 10,000"),
    ("." * 1_000_000, "1,000,000 characters"),
    ("G." + " " * (MAX_TEXT - 1), "at most 64,000"),
])
def test_what_editors_write_is_read_and_the_rest_gets_a_clear_message(text, message):
    if message is None:
        assert parse_maze(text).rows == ("###", "#G.", "###")
    else:
        with pytest.raises(InputError, match=message):
            parse_maze(text)


def test_the_largest_maze_is_accepted_at_the_limit():
    assert parse_maze("G" + "." * (MAX_CELLS - 1)).shape == (1, MAX_CELLS)
    one_column = "\r\n".join(["G"] + ["."] * (MAX_CELLS - 1)) + "  "
    assert parse_maze(one_column).shape == (MAX_CELLS, 1)  # 30,000 characters with CRLF
