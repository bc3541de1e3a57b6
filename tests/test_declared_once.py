"""Each constant of the app and each widget key is written down once (issue: one declaration per view).

A limit, a tuple of choices or a widget key written in two modules drifts apart: the Control
page's dimension cap, the Credit page's schedules and ``export``'s copies of them once had to be
kept equal by a test that read page sources.  Here the sources are scanned instead: a module-level
assignment of one of these names from a literal is made in exactly one module, and a declared
setting's key is never spelled as a widget's ``key=`` in a page (the page draws it from its view).
"""

import ast
import re
from collections import Counter
from pathlib import Path

from rlcore import views

ROOT = Path(__file__).resolve().parent.parent
SOURCES = sorted([ROOT / "app.py", *ROOT.glob("pages/*.py"), *ROOT.glob("appkit/*.py"), *ROOT.glob("rlcore/**/*.py")])
#: Names that used to be defined in two to four modules.
ONCE = ("MAX_APP_DIM", "GALLERY", "BUDGET_SECONDS", "MAX_WALKS", "MAX_WIDGET_INT", "FIG_DIMS", "VALUE_SCALES",
        "CREDIT_TABS", "REPR_TABS", "CONTROL_TABS", "CONTROL_TOOLS", "CREDIT_ENVS", "CREDIT_SCHEDULES",
        "CREDIT_VIEWS", "CREDIT_STRIDES", "CREDIT_SPEEDS", "SET_BY_GRPI")


def literal_definitions(path: Path) -> set[str]:
    """Names a module assigns at its top level from a literal (a number, string, tuple, dict, ...)."""
    names = set()
    for node in ast.parse(path.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        value = getattr(node, "value", None)
        if value is None:
            continue
        try:
            ast.literal_eval(value)
        except ValueError:
            if not (isinstance(value, ast.BinOp)):      # 2 ** 53 - 1 is a literal too
                continue
        names |= {t.id for t in targets if isinstance(t, ast.Name)}
        names |= {e.id for t in targets if isinstance(t, ast.Tuple) for e in t.elts if isinstance(e, ast.Name)}
    return names


def test_each_constant_is_defined_by_one_module():
    counts = Counter(name for path in SOURCES for name in literal_definitions(path) if name in ONCE)
    places = {name: [str(p.relative_to(ROOT)) for p in SOURCES if name in literal_definitions(p)] for name in ONCE}
    assert {name: places[name] for name in ONCE if counts[name] != 1} == {}


def test_the_own_parameters_tuple_is_written_once():
    text = '("graph", "sample_walks", "sample_steps")'
    assert sum(path.read_text().count(text) for path in SOURCES) == 1


def test_a_declared_setting_is_drawn_from_its_view_not_keyed_again_in_a_page():
    keyed = Counter(key for path in [ROOT / "app.py", *ROOT.glob("pages/*.py"), *ROOT.glob("appkit/*.py")]
                    for key in re.findall(r"key=\"([A-Za-z0-9_]+)\"", path.read_text()))
    assert sorted(k for k in keyed if k in views.SETTINGS) == []
    # and no widget key twice (a chart's key names its export menu too: the chart and its menu share it)
    from rlcore.commands.export import FIGURES

    charts = {key for keys in FIGURES.values() for key in keys}
    assert {k: n for k, n in keyed.items() if n > 1 and k not in charts} == {}


def test_every_declared_setting_is_a_valid_link_setting_at_its_default():
    from appkit import ui

    for name, decl in views.SETTINGS.items():
        rule = ui.link_rule(name) if name not in ui.LINK_LISTS else None
        if rule is not None:
            assert rule.check(decl.default) == decl.default, name
        assert ui.LINK_KEY.fullmatch(name) and not ui.NOT_LINKED.fullmatch(name), name
