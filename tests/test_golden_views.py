"""Every number of a fixed list of views is what it was before the views refactor (issue 22).

tests/golden/views.json was recorded by tests/golden_views.py on the commit before the refactor
(cf3a071): for each view (a page on a link's settings), a digest of every chart's numbers and
every metric.  A refactor of the pages, links or declarations that moved any of them fails here,
naming the view, the chart and its count, sum, min and max before and after.
"""

import json
from pathlib import Path

import pytest

from golden_views import cases, view_data

GOLDEN = json.loads((Path(__file__).parent / "golden" / "views.json").read_text())


@pytest.mark.parametrize("name", sorted(cases()))
def test_a_views_figures_are_the_recorded_ones(name):
    assert name in GOLDEN
    now = view_data(*cases()[name])
    assert sorted(now) == sorted(GOLDEN[name])
    moved = {key: (GOLDEN[name][key], now[key]) for key in GOLDEN[name] if now[key] != GOLDEN[name][key]}
    assert moved == {}
