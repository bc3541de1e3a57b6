"""pyproject.toml against the requirement files, and the Gymnasium registration of an installed rlcore.

.ci/package-check builds the wheel, installs it outside the checkout and runs the headless tests
against it; these are the checks that need no build."""

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import gymnasium

import rlcore.gym

ROOT = Path(__file__).resolve().parent.parent
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _pins(name: str) -> dict[str, str]:
    """``package -> version`` of one requirement file's own lines (``-r`` includes left out)."""
    pins = {}
    for line in (ROOT / name).read_text().splitlines():
        line = line.split("#")[0].strip()
        if line and not line.startswith("-r"):
            package, version = line.split("==")
            pins[package.lower()] = version
    return pins


def _declared(requirements: list[str]) -> dict[str, str]:
    return {r.split("==")[0].lower(): r.split("==")[1] for r in requirements}


def test_every_pin_of_the_package_is_that_of_the_requirement_files():
    extras = {name: _declared(reqs) for name, reqs in PROJECT["optional-dependencies"].items()}
    runtime = _declared(PROJECT["dependencies"])
    # requirements.txt = rlcore's dependencies + the app's extra, one to one
    assert {**runtime, **extras["app"]} == _pins("requirements.txt")
    assert not set(runtime) & set(extras["app"])
    assert extras["deep"] == _pins("requirements-deep.txt")
    assert extras["test"] == _pins("requirements-test.txt")
    assert extras["cluster"].items() <= extras["test"].items() and set(extras["cluster"]) == {"dask", "distributed"}
    assert all(re.fullmatch(r"[A-Za-z0-9_.-]+==[0-9][0-9A-Za-z.]*", r)
               for r in PROJECT["dependencies"] + sum(PROJECT["optional-dependencies"].values(), []))


def test_the_app_is_not_in_the_wheel_and_the_console_script_is_the_cli():
    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["hatch"]["build"]["targets"]["wheel"]
    assert wheel["packages"] == ["rlcore"]
    assert PROJECT["scripts"] == {"rlcore": "rlcore.cli:main"}


def test_the_package_data_is_inside_the_package():
    """Every data file rlcore opens at run time lives under rlcore/ (so the wheel carries it)."""
    from rlcore import environments
    from rlcore.budgets import studies as budgets
    from rlcore.studies import ch6_deep

    package = ROOT / "rlcore"
    for folder in (environments.MAZE_DIR, ch6_deep.DATA_DIR, budgets.COSTS_FILE.parent):
        assert folder.is_relative_to(package) and folder.exists(), folder
    assert {p.stem for p in environments.MAZE_DIR.glob("*.txt")} <= set(environments.PRESETS)


def _hook():
    sys.path.insert(0, str(ROOT / "packaging"))
    try:
        import rlcore_gymnasium
    finally:
        sys.path.pop(0)
    return rlcore_gymnasium


def test_the_start_up_hook_registers_what_rlcore_gym_registers():
    hook = _hook()
    spec = gymnasium.spec(rlcore.gym.ENV_ID)
    assert (hook.ENV_ID, hook.ENTRY_POINT, hook.MAX_EPISODE_STEPS) == \
        (rlcore.gym.ENV_ID, spec.entry_point, rlcore.gym.MAX_EPISODE_STEPS)
    assert spec.max_episode_steps == hook.MAX_EPISODE_STEPS
    assert (ROOT / "packaging" / "rlcore-gymnasium.pth").read_text().strip() == \
        "import rlcore_gymnasium; rlcore_gymnasium.install()"


def test_gymnasium_makes_the_maze_after_the_hook_without_importing_rlcore_first(tmp_path):
    """As Python runs the installed .pth at start-up: the hook, then a script that imports only
    Gymnasium.  rlcore is not imported until the environment is made."""
    script = ("import sys, rlcore_gymnasium; rlcore_gymnasium.install()\n"
              "import gymnasium\n"
              "assert 'rlcore' not in sys.modules, 'registering imported rlcore'\n"
              "env = gymnasium.make('rlcore/Maze-v0', maze='two-room')\n"
              "obs, info = env.reset(seed=0)\n"
              "print(type(env.unwrapped).__module__, env.unwrapped.mdp.n_states, env.spec.max_episode_steps)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "packaging"), str(ROOT)]))
    proc = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    n_states = rlcore.maze_to_mdp(rlcore.gym.as_maze("two-room")).n_states
    assert proc.stdout.split() == ["rlcore.gym", str(n_states), "100"]

