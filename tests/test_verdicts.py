"""The per-reading verdict table of REPRODUCTION.md, as the Studies page reads it."""

from rlcore.studies import STUDIES
from rlcore.studies.verdicts import VERDICTS, parse_verdicts, study_verdicts

TABLE = """# Title

| study | thesis claim | reading A: verdict | reading B: verdict | deciding choice |
| --- | --- | --- | --- | --- |
| fig6.4, fig6.6 | ET better | **partly** (per-step: 2-15 %) | **agree** (per-weight: x10) | step sizes |
| fig4.4 | v2 splits | agree (one reading) | - | none |
| notes | no id here | agree | agree | none |

| other | table |
| --- | --- |
| fig9.9 | agree |
"""


def test_parse_verdicts_reads_each_reading_and_the_deciding_choice():
    v = parse_verdicts(TABLE)
    assert set(v) == {"fig6.4", "fig6.6", "fig4.4"}
    assert [r.verdict for r in v["fig6.4"].readings] == ["partly", "agree"]
    assert v["fig6.6"].readings[1].text == "**agree** (per-weight: x10)"
    assert v["fig6.4"].deciding == "step sizes"
    assert [r.verdict for r in v["fig4.4"].readings] == ["agree", ""]


def test_reproduction_md_gives_a_verdict_for_the_studies_whose_readings_decide():
    v = study_verdicts()
    for study_id in ("tab4.1", "fig4.6", "fig4.9", "fig5.1", "fig6.2", "fig6.4", "fig6.6"):
        assert study_id in STUDIES and study_id in v, study_id
        assert v[study_id].readings[0].verdict in VERDICTS
    for study_id in ("fig5.1", "fig6.2", "fig6.4", "fig6.6", "tab4.1"):   # two readings, both judged
        assert all(r.verdict in VERDICTS for r in v[study_id].readings[:2]), study_id


def test_describe_names_the_deciding_choice_only_when_readings_differ():
    from rlcore.studies.verdicts import describe
    v = parse_verdicts(TABLE)
    assert describe(v["fig6.4"]).splitlines() == ["- **partly** (per-step: 2-15 %)", "- **agree** (per-weight: x10)",
                                                  "- *Decided by:* step sizes"]
    assert describe(v["fig4.4"]) == "- agree (one reading)"
