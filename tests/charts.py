"""The charts an AppTest run drew: by ``appkit.chart.plotly_chart`` (a custom component,
which AppTest lists as an unknown element) or by ``st.plotly_chart``."""

import json
from dataclasses import dataclass
from functools import cached_property


@dataclass(frozen=True)
class DrawnChart:
    key: str        # the key the page gave the chart
    spec: str       # the figure's plotly JSON

    @cached_property
    def figure(self) -> dict:
        return json.loads(self.spec)


def charts(at) -> list[DrawnChart]:
    """Every chart of the run, in page order."""
    drawn = []
    for node in at._tree:
        proto = getattr(node, "proto", None)
        if getattr(node, "type", None) == "plotly_chart":
            drawn.append(DrawnChart(proto.id.rsplit("-", 1)[-1], proto.spec))
        elif getattr(proto, "component_name", None) == "rlcore_chart":
            payload = proto.bytes               # {"figure": <the figure's JSON>,"themes":...} (appkit/chart.py)
            spec = payload[len(b'{"figure":'):payload.rindex(b',"themes":')].decode()
            drawn.append(DrawnChart(proto.id.rsplit("-", 1)[-1], spec))
    return drawn
