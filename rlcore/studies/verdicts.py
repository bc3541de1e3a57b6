"""Each study's verdict under each reading, read from the summary table of ``REPRODUCTION.md``.

The table at the top of ``REPRODUCTION.md`` is the one place where verdicts are written
(by people, from full runs); the app shows them beside each claim.  Its rows are

    | study | thesis claim | reading A: verdict | reading B: verdict | deciding choice |

where a verdict cell starts with ``agree``, ``partly`` or ``disagree`` (bold allowed),
then a colon-free gap and the reading's name and numbers, e.g.
``**partly** (per-step: ET 2-15 % lower)``.  A row may name several studies
(``fig6.4, fig6.6``).  Rows whose study cell names no study id are ignored.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

VERDICTS = ("agree", "partly", "disagree")
REPRODUCTION = Path(__file__).resolve().parents[2] / "REPRODUCTION.md"
_ID = re.compile(r"\b(?:fig|tab)[0-9A-Z]+\.\d+\b|\bcontrol-qet\b")


@dataclass(frozen=True)
class ReadingVerdict:
    verdict: str          # one of VERDICTS, or "" when the cell gives none
    text: str             # the whole cell, markdown


@dataclass(frozen=True)
class StudyVerdicts:
    readings: tuple[ReadingVerdict, ...]
    deciding: str         # the choice that decides the verdict, or "none"


def _verdict(cell: str) -> ReadingVerdict:
    word = re.match(r"\W*(agree|partly|disagree)\b", cell.strip().lower())
    return ReadingVerdict(word[1] if word else "", cell.strip())


def parse_verdicts(markdown: str) -> dict[str, StudyVerdicts]:
    """Study id -> its verdicts, from the first table whose header has a "deciding" column."""
    out: dict[str, StudyVerdicts] = {}
    in_table = False
    for line in markdown.splitlines():
        if not line.startswith("|"):
            if in_table:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not in_table:
            in_table = any("deciding" in c.lower() for c in cells)
            continue
        if len(cells) < 5 or set(cells[0]) <= set("-: "):
            continue
        entry = StudyVerdicts(tuple(_verdict(c) for c in cells[2:-1]), cells[-1])
        for study_id in _ID.findall(cells[0]):
            out[study_id] = entry
    return out


@lru_cache(maxsize=1)
def study_verdicts() -> dict[str, StudyVerdicts]:
    """The verdicts of ``REPRODUCTION.md`` (empty when the file is not there, e.g. an installed package)."""
    if not REPRODUCTION.exists():
        return {}
    return parse_verdicts(REPRODUCTION.read_text(encoding="utf-8"))


#: A code span (the name of a parameter or a function in the table, for developers), with the
#: parentheses or the comma that set it into the sentence.
_CODE = re.compile(r"\s*\((?:\s*`[^`]*`\s*,?)+\s*\)|,?\s*`[^`]*`")


def for_visitors(text: str) -> str:
    """A verdict cell as a web visitor reads it: without the code spans of the table (parameter
    and function names such as ``step_size`` or ``estimated_graph(chain_episodes=...)``, which
    name a setting for developers), the sentence closed up around them; a reading written as
    ``name=value`` stays, in words ("expected transform sgd")."""
    out = re.sub(r"`(\w+)=(\w+)`", lambda m: f"{m[1].replace('_', ' ')} {m[2]}", text)  # a reading: in words
    out = _CODE.sub("", out)
    out = re.sub(r"\(\s*:\s*", "(", out)               # "(`x=adam`: stored run" -> "(stored run"
    out = re.sub(r"\s+([,:;)])", r"\1", out)
    out = re.sub(r"\(\s*\)", "", out)
    return re.sub(r"[ \t]{2,}", " ", out).strip()


def describe(entry: StudyVerdicts) -> str:
    """Markdown for the Studies page: each reading's verdict and, when two readings differ, what
    decides, worded for a visitor (:func:`for_visitors`)."""
    shown = [r for r in entry.readings if r.text not in ("", "-")]
    lines = [f"- {for_visitors(r.text)}" for r in shown]
    if len({r.verdict for r in shown}) > 1:
        lines.append(f"- *Decided by:* {for_visitors(entry.deciding)}")
    return "\n".join(lines)
