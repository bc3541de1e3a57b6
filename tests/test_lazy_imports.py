"""Start-up imports only what is used (issue 27): ``rlcore --help`` and each command's
``--help`` load no numerical stack beyond numpy; rlcore's public names, the commands
and the studies are declared in tables that agree with the modules."""

from __future__ import annotations

import importlib
import json
import pkgutil
import subprocess
import sys

import pytest

import rlcore
from rlcore import commands
from rlcore.commands import COMMANDS
from rlcore.errors import InputError

HEAVY = ("scipy", "networkx", "sklearn", "plotly", "jax", "jaxlib", "joblib", "pandas", "streamlit")

_PROBE = """
import json, runpy, sys
argv, heavy = json.loads(sys.argv[1]), set(json.loads(sys.argv[2]))
sys.argv = ["rlcore"] + argv
code = 0
try:
    runpy.run_module("rlcore", run_name="__main__")
except SystemExit as exit:
    code = exit.code
print(json.dumps({"code": code, "heavy": sorted({m.split(".")[0] for m in sys.modules} & heavy)}))
"""


def _loaded_by(argv: list[str]) -> dict:
    out = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(argv), json.dumps(HEAVY)],
                         capture_output=True, text=True, check=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"]] + [[name, "--help"] for name in COMMANDS])
def test_help_imports_numpy_alone(argv):
    probe = _loaded_by(argv)
    assert probe["code"] == 0
    assert probe["heavy"] == [], f"`rlcore {' '.join(argv)}` imported {probe['heavy']}"


def test_the_probe_sees_a_heavy_import():
    """The probe itself can fail: a command that runs does load SciPy."""
    assert "scipy" in _loaded_by(["values", "--maze", "two-room"])["heavy"]


def test_import_rlcore_imports_no_submodule():
    code = "import sys, rlcore; print(sorted(m for m in sys.modules if m.startswith('rlcore.')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", rlcore.__all__)
def test_every_public_name_comes_from_its_declared_module(name):
    namespace: dict = {}
    exec(f"from rlcore import {name}", namespace)
    module = importlib.import_module(f"rlcore.{rlcore._MODULE_OF[name]}")
    assert namespace[name] is getattr(module, name)


def test_submodules_and_unknown_names():
    assert rlcore.solvers is importlib.import_module("rlcore.solvers")
    with pytest.raises(AttributeError):
        rlcore.no_such_name  # noqa: B018


def test_commands_table_agrees_with_the_modules():
    modules = sorted(m.name for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_"))
    assert sorted(COMMANDS) == modules
    for name, help_line in COMMANDS.items():
        module = importlib.import_module(f"rlcore.commands.{name}")
        assert (module.NAME, module.HELP) == (name, help_line)


_STUDY_PROBE = """
import importlib, json, sys
from rlcore.studies import STUDIES, STUDY_MODULES
assert not [m for m in sys.modules if m.startswith("rlcore.studies.")], "listing imported a study"
listed = list(STUDIES)
rows = []
for module in dict.fromkeys(STUDY_MODULES.values()):
    before, had = set(STUDIES._items), set(sys.modules)
    importlib.import_module("rlcore.studies." + module)
    new_modules = sorted(m.rsplit(".", 1)[1] for m in set(sys.modules) - had if m.startswith("rlcore.studies."))
    rows.append([module, new_modules, sorted(set(STUDIES._items) - before)])
print(json.dumps({"listed": listed, "rows": rows}))
"""


def test_studies_table_agrees_with_the_modules():
    """Each module registers exactly the ids the table gives it (importing it, with whatever
    other study modules it pulls in), and every module of the package is in the table."""
    from rlcore.studies import STUDY_MODULES
    out = subprocess.run([sys.executable, "-c", _STUDY_PROBE], capture_output=True, text=True, check=True,
                         timeout=300)
    probe = json.loads(out.stdout.strip().splitlines()[-1])
    assert probe["listed"] == list(STUDY_MODULES)
    for module, new_modules, new_ids in probe["rows"]:
        expected = sorted(i for i, m in STUDY_MODULES.items() if m in new_modules)
        assert new_ids == expected, module
    import rlcore.studies as package
    on_disk = {m.name for m in pkgutil.iter_modules(package.__path__) if not m.name.startswith("_")}
    assert on_disk - {"verdicts"} == set(STUDY_MODULES.values())


def test_unknown_study_is_an_input_error():
    from rlcore.studies import get_study
    with pytest.raises(InputError, match="Unknown study"):
        get_study("fig9.99")
