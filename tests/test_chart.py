"""appkit/chart.py without a browser: the bundle it loads, which charts it draws itself, and
the selection it hands the pages (the browser side: tests/test_browser_chart.py)."""

import re
from pathlib import Path

from streamlit.testing.v1 import AppTest

from charts import charts

ROOT = Path(__file__).resolve().parent.parent


def test_the_bundle_is_the_plotly_js_of_the_plotly_package_and_the_element_loads_that_file():
    import plotly.offline

    js = (ROOT / "appkit" / "chart.js").read_text()
    path = re.search(r'const BUNDLE = "app/(static/[^"]+)"', js).group(1)
    header = (ROOT / path).read_text()[:200]
    assert f"v{plotly.offline.get_plotlyjs_version()}" in header and "cartesian" in header


SCRIPT = '''
import plotly.graph_objects as go
import streamlit as st
from appkit import chart

pick = chart.plotly_chart(go.Figure(go.Scatter(x=[0, 1], y=[2, 3], customdata=[7, 8])), key="pick",
                           on_select="rerun", selection_mode="points")
plain = chart.plotly_chart(go.Figure(go.Heatmap(z=[[1, 2]])), key="plain")
chart.plotly_chart(go.Figure(go.Table(cells=dict(values=[[1, 2]]))), key="table")
st.session_state["seen"] = (pick, plain)
'''


def test_cartesian_figures_go_to_the_element_and_a_table_to_st_plotly_chart():
    at = AppTest.from_string(SCRIPT, default_timeout=60)
    at.run()
    assert not at.exception
    assert [c.key for c in charts(at)] == ["pick", "plain", "table"]
    assert [e.proto.component_name for e in at.get("bidi_component")] == ["rlcore_chart"] * 2
    assert len(at.get("plotly_chart")) == 1 and "table" in at.get("plotly_chart")[0].proto.spec
    pick, plain = at.session_state["seen"]
    assert pick == {"selection": {"points": [], "point_indices": [], "box": [], "lasso": []}} and plain == {}
    assert at.session_state["pick"]["selection"]["points"] == []      # where the pages read a selection
    assert charts(at)[0].figure["data"][0]["customdata"] == [7, 8]


def test_an_unknown_selection_mode_is_refused():
    at = AppTest.from_string(SCRIPT.replace('selection_mode="points"', 'selection_mode="circle"'), default_timeout=60)
    at.run()
    assert at.exception and "circle" in at.exception[0].message


def test_the_payload_is_json_with_the_figure_spliced_in_whole():
    import json

    import plotly.graph_objects as go

    from appkit import chart

    fig = go.Figure(go.Heatmap(z=[[1.5, None]], text=[['a "quoted" cell', "−"]]), layout=dict(title="x,\"themes\":"))
    payload = json.loads(chart._payload(fig.to_json(), {"displayModeBar": False}, ["points"]))
    assert payload["figure"] == json.loads(fig.to_json()) and payload["themes"] == chart.THEMES
    assert (payload["config"], payload["select"], payload["height"]) == ({"displayModeBar": False}, ["points"], 450)


def test_a_selection_belongs_to_the_figure_it_was_made_on(monkeypatch):
    """As with st.plotly_chart (whose element id holds the figure): once the chart draws another
    figure, the old selection reads as empty, so no page acts on points of a changed figure."""
    from appkit import chart

    state = {"pick": {"selection": {"points": [{"customdata": 9}], "point_indices": [3], "box": [], "lasso": [],
                                    "figure": "f1"}},
             chart.DRAWN_KEY: {"pick": "f1"}}
    monkeypatch.setattr(chart.st, "session_state", state)
    assert chart.selection("pick")["points"] == [{"customdata": 9}] and chart.selection("pick")["point_indices"] == [3]
    state[chart.DRAWN_KEY]["pick"] = "f2"                      # the chart now shows another figure
    empty = chart.selection("pick")
    assert empty == chart.EMPTY_SELECTION
    empty["points"].append("x")                                  # a page's change stays its own
    assert chart.selection("pick") == chart.EMPTY_SELECTION and chart.selection("other") == chart.EMPTY_SELECTION
    del state[chart.DRAWN_KEY]["pick"]                          # never drawn in this session
    assert chart.selection("pick") == chart.EMPTY_SELECTION


def test_on_select_must_be_ignore_rerun_or_a_callable():
    at = AppTest.from_string(SCRIPT.replace('on_select="rerun"', 'on_select="rerum"'), default_timeout=60)
    at.run()
    assert at.exception and "rerum" in at.exception[0].message
