"""Control: GRPI (thesis Alg. 1, §4.3) learns a policy from samples and a learned representation.

Three tabs, of which only the open one runs: one GRPI run on the sidebar's maze (policy,
values, steps to the goal, sample coverage, a rollout from a clicked cell); Fig 4.8's
steps-to-goal against d (a small sweep through rlcore.run_sweep, in chunks a rerun can
stop, going on while its tab is open); and §5.4's several tasks sharing one representation.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import streamlit as st

import rlcore
from appkit import control_cache as cc
from appkit import chart, downloads, tour_banner, ui, widgets
from rlcore import GRPIConfig, InputError
from rlcore.control import HORIZON
from rlcore.control.grpi import grpi_method   # the method's widgets, with GRPI's defaults (Alg. 1's text)
from rlcore.budgets.grpi import grpi_seconds, solve_seconds
from rlcore.control.multitask import (
    Task, neutral_layout, section54_config,
)
from rlcore import views
from rlcore.views import CONTROL
from rlcore.views import control as control_view
from rlcore.text import markdown_literal
ui.require_app()
tour_banner.show("pages/control.py")

DEFAULT = GRPIConfig()

choice, mdp = ui.current_env()
st.title(f"Control with GRPI — {markdown_literal(choice.label)}")
st.markdown(
    "**GRPI** (Alg. 1 of the thesis, §4.3) learns to reach the goal without knowing the maze: it "
    "**collects** N random walks of T steps, **learns a representation** φ of dimension d from them, "
    "runs **LSPI** to fit Q(s, a) = φ(s, a)·θ, and acts greedily. The learned policy is then compared "
    "with the optimal one, computed from the true model."
)
problem = control_view.unusable(mdp)
if problem is None and 2 * solve_seconds(mdp) > cc.BUDGET_SECONDS:
    problem = (f"{markdown_literal(choice.label)} has {mdp.n_states:,} states: the exact optimal policy this page "
               "compares against "
               f"would take about {2 * solve_seconds(mdp):.0f} s to compute here, over the page's "
               f"{cc.BUDGET_SECONDS:.0f} s limit. The Control page takes mazes up to about 1,600 cells; run larger "
               "ones from the command line (python -m rlcore grpi --maze ...).")
if problem:
    st.error(problem)
    st.stop()
kinds = ui.kinds(choice)
methods = sorted(rlcore.REGISTRY)
live = np.flatnonzero(~mdp.terminal)
names = mdp.state_names()


def dimension_widget(name: str, key: str, default: int, params: dict) -> int:
    method = rlcore.REGISTRY[name]
    if name == "onehot":
        st.caption(f"One-hot features have d = {mdp.n_states}, one per state (tabular LSPI).")
        return mdp.n_states
    try:
        top = views.dimension_top(mdp, method, params)
    except InputError:
        top = max(views.MAX_APP_DIM, method.min_dim)
    value = views.default_dim(method, top, default)
    return int(st.slider("Dimension d", min_value=method.min_dim, max_value=top, value=value,
                         step=method.dim_step, key=views.method_key(key, name, "dim"),
                         help="Features per state (state2vec: per state-action pair). LSPI fits 4 d weights."))


def samples_widgets(key: str) -> tuple[int, int]:
    return widgets.setting(CONTROL, f"{key}_walks"), widgets.setting(CONTROL, f"{key}_length")


def selected_state(chart_key: str, last_key: str, allowed) -> int | None:
    """The state of a new click on a clickable map (None if nothing new was clicked)."""
    points = chart.selection(chart_key)["points"]
    clicked = [int(p["customdata"]) for p in points if p.get("customdata") is not None]
    if not clicked:
        st.session_state[last_key] = None
        return None
    if clicked == st.session_state.get(last_key):
        return None
    st.session_state[last_key] = clicked
    return clicked[0] if clicked[0] in allowed else None


# §5.4's tasks: edited in the session state, one dict per task (views.control.default_tasks).
TOOLS = views.CONTROL_TOOLS


def multitask_tab(maze) -> None:
    layout = neutral_layout(maze)
    edit = st.session_state.get("control_tasks")
    if edit is None or edit["layout"] != layout:
        edit = {"layout": layout, "tasks": control_view.default_tasks(mdp, maze)}
        st.session_state["control_tasks"] = edit
    tasks = edit["tasks"]
    st.markdown(
        "§5.4: the agent learns the maze's geometry **once**, from reward-free exploration (walks that ignore "
        "every goal and danger cell), as a state2vec representation; each **task** (its own goal and danger "
        "cells on the same maze) then only runs LSPI on a few episodes of its own, reusing those features.")
    left, right = st.columns([1, 1.3])
    with left:
        st.markdown("**Tasks** — pick a task and a tool, then click cells of the map.")
        decl = CONTROL.setting("ctl_mt_task")          # declared; its options are the tasks there are
        if not 0 <= st.session_state.setdefault(decl.name, decl.default) < len(tasks):
            st.session_state[decl.name] = decl.default
        k = st.radio(decl.label, list(range(len(tasks))), format_func=lambda i: f"task {tasks[i]['name']}",
                     horizontal=True, key=decl.name, help=decl.help)
        tool = widgets.setting(CONTROL, "ctl_mt_tool")
        b1, b2, b3 = st.columns(3)
        if b1.button("Add task", key="ctl_mt_add_go", use_container_width=True, disabled=len(tasks) >= views.MAX_TASKS):
            used = {t["name"] for t in tasks}
            tasks.append(dict(name=next(c for c in "abcdefgh" if c not in used), goals=[], dangers=[]))
            st.rerun()
        if b2.button("Remove task", key="ctl_mt_remove_go", use_container_width=True, disabled=len(tasks) <= 1):
            tasks.pop(k)
            st.rerun()
        if b3.button("Reset tasks", key="ctl_mt_reset_go", use_container_width=True):
            edit["tasks"] = control_view.default_tasks(mdp, maze)
            st.rerun()
        new = selected_state("ctl_mt_map", "control_mt_last_click", set(range(mdp.n_states)))
        task = tasks[k]
        if new is not None:
            cell = tuple(int(x) for x in mdp.coords[new])
            was_goal, was_danger = cell in task["goals"], cell in task["dangers"]
            task["goals"] = [c for c in task["goals"] if c != cell]
            task["dangers"] = [c for c in task["dangers"] if c != cell]
            if tool == TOOLS[0] and not was_goal:
                task["goals"].append(cell)
            elif tool == TOOLS[1] and not was_danger:
                task["dangers"].append(cell)
        downloads.chart(control_view.task_map(mdp, task), key="ctl_mt_map", page="control", on_select="rerun",
                        selection_mode="points")
        st.caption("Clicking a cell with the tool it already has clears it. " + " · ".join(
            f"task {t['name']}: {len(t['goals'])} goal(s), {len(t['dangers'])} danger cell(s)" for t in tasks))
    with right:
        st.markdown("**Representation and samples**")
        r1, r2 = st.columns(2)
        with r1:
            mt_name = widgets.setting(CONTROL, "ctl_mt_method", format_func=lambda n: rlcore.REGISTRY[n].label)
            with st.popover("Hyperparameters", use_container_width=True):
                mt_params = ui.param_widgets(grpi_method(mt_name), "ctl_mt")
            mt_dim = dimension_widget(mt_name, "ctl_mt", 100, mt_params)
            mt_seed = widgets.setting(CONTROL, "ctl_mt_seed")
        with r2:
            explore_walks = widgets.setting(CONTROL, "ctl_mt_explore_walks")
            explore_length = widgets.setting(CONTROL, "ctl_mt_explore_length")
            task_walks, task_length = samples_widgets("ctl_mt")
        widgets.control_caption("Per task: N episodes of the random policy of at most T steps, ending at the goal "
                                "(§5.4: 50 × 200).")
        mt_clicked = st.button("Learn every task", type="primary", key="ctl_mt_learn_go", use_container_width=True)
    if mt_clicked:
        try:
            frozen = tuple(Task(t["name"], tuple(t["goals"]), tuple(t["dangers"])) for t in tasks)
            config = section54_config(mt_name, mt_dim, mt_params, num_walks=task_walks, walk_length=task_length)
            explore = replace(config, num_walks=explore_walks, walk_length=explore_length)
            cc.check_budget(grpi_seconds(mdp, explore), "representation")
            # each task's optimal policy is solved once, beside its run
            cc.check_budget(len(frozen) * (grpi_seconds(mdp, config, embedding=False) + solve_seconds(mdp)),
                            "set of tasks")
            st.session_state["control_mt_learned"] = (layout, frozen, config, explore_walks, explore_length, mt_seed)
        except InputError as err:
            st.error(str(err))
    learned_tasks = st.session_state.get("control_mt_learned")
    if learned_tasks is None or learned_tasks[0] != layout:
        widgets.control_caption("Place the goals and dangers, then press **Learn every task**.", info=True)
        return
    try:
        result = cc.run_tasks(*learned_tasks)
    except InputError as err:
        st.session_state.pop("control_mt_learned", None)
        st.error(str(err))
        return
    shown = learned_tasks[2]
    st.markdown(f"**{rlcore.REGISTRY[shown.method].label}, d = {shown.dim}**, learned once from "
                f"{learned_tasks[3]} × {learned_tasks[4]} exploration steps and shared by the "
                f"{len(result.outcomes)} tasks; each task's LSPI saw its own {shown.num_walks} episodes.")
    outcomes = result.outcomes
    task_figures = control_view.task_figures(layout, outcomes)
    downloads.chart(task_figures["control_mt_returns"], key="control_mt_returns", page="control")
    st.caption("Average cumulative reward: the expected sum of rewards of the greedy policy over at most "
               f"{HORIZON} steps from a random start cell, computed exactly from the task's model.")
    never = [o.task.name for o in outcomes if not o.mdp.terminal[o.result.data.s_next].any()]
    if never:
        st.warning(f"No episode of task(s) {', '.join(never)} reached a goal: LSPI had no reward to learn from "
                   "there; collect more episodes (N, T).")
    columns = st.columns(2)
    for j, o in enumerate(outcomes):
        with columns[j % 2]:
            downloads.chart(task_figures[f"control_mt_policy_{j}"], key=f"control_mt_policy_{j}", page="control")


def draw_sweep(job: dict, chart_slot, note_slot) -> None:
    """The Fig 4.8 figure of the runs finished so far (:func:`rlcore.plots_control.sweep_figure`);
    once every run is finished, with the export menu (its settings file makes the same figure:
    ``python -m rlcore export --figure control_sweep_chart``), in ``chart_slot``; its notes in ``note_slot``."""
    done = sum(v is not None for v in job["results"])
    fig = control_view.sweep_chart(job["spec"][1:4], job["results"], job["optimal_steps"], job["spec"][0].label)
    if done == len(job["results"]):
        with chart_slot.container():
            downloads.chart(fig, key="control_sweep_chart", page="control")
    else:  # a key per progress step: the placeholder is redrawn several times in one run
        with chart_slot.container():
            chart.plotly_chart(fig, key=f"control_sweep_partial_{done}")
    failed = [f"{rlcore.REGISTRY[c['config'].method].label} d = {c['config'].dim}"
              for c, v in zip(job["configs"], job["results"]) if v is not None and np.isnan(v)]
    notes = []
    if failed:
        notes.append("Not learnable (gaps): " + ", ".join(sorted(set(failed))) +
                     " — d above the states the samples visited, or no sample reached the goal.")
    if job["stopped"] and done < len(job["results"]):
        notes.append(f"Cancelled after {done} of {len(job['results'])} runs: press **Run sweep** to start again "
                     "(finished runs come back at once from the cache).")
    note_slot.caption(" ".join(notes))


def learn_view() -> None:
    """The first tab: one GRPI run (Alg. 1) and its figures (:func:`plots_control.grpi_figures`)."""
    c1, c2, c3, c4 = st.columns([1.3, 1.2, 1, 1])
    with c1:
        name = widgets.setting(CONTROL, "ctl_method", format_func=lambda n: rlcore.REGISTRY[n].label)
        st.caption(rlcore.REGISTRY[name].description)
    with c4:
        with st.popover("More settings", use_container_width=True):
            widgets.setting(CONTROL, "ctl_graph")
            widgets.setting(CONTROL, "ctl_on_goal")
            widgets.setting(CONTROL, "ctl_lspi_start")
            if name == "pvf":                 # a tie is a PVF basis's (grpi_config reads it for PVFs only)
                widgets.setting(CONTROL, "ctl_ties")
            st.markdown(f"**{rlcore.REGISTRY[name].label} hyperparameters**")
            params = ui.param_widgets(grpi_method(name), "ctl")
    with c2:
        dim = dimension_widget(name, "ctl", DEFAULT.dim, params)
        widgets.note("representation", rlcore.REGISTRY[name].label)
        widgets.note("d", dim)
        seed = widgets.setting(CONTROL, "ctl_seed")
    with c3:
        n_walks, length = samples_widgets("ctl")
    with c4:
        learn_clicked = st.button("Learn", type="primary", key="ctl_learn_go", use_container_width=True)
    # A link of a view that showed a run (ctl_shown) learns on arrival, as its author pressed Learn:
    # the same settings give the same run, from the server's cache (the lecture view has no button).
    if st.session_state.get("ctl_shown") and st.session_state.get("control_learned") is None:
        learn_clicked = True

    # The tab's data before a run: V* and its policy, the run these settings name, what its samples
    # see of the goal (the view's compute, in the app's cache under the tab's own settings).
    env = ui.load(choice)
    settings = control_view.learn_settings(ui.session_settings(CONTROL))
    data = ui.view_data(CONTROL, choice, settings)
    config = data["config"]
    if data["problem"]:
        st.error(data["problem"])
        if learn_clicked:
            st.session_state.pop("control_learned", None)
    else:
        estimate = grpi_seconds(mdp, config)
        with c4:
            widgets.control_caption(f"{n_walks * length:,} samples · about {estimate:.1f} s")
        try:
            if learn_clicked:
                cc.check_budget(estimate, "GRPI run")
                st.session_state["control_learned"] = (choice, config, seed)
        except InputError as err:
            st.error(str(err))
            st.session_state.pop("control_learned", None)

    learned_key = st.session_state.get("control_learned")
    if learned_key is not None and learned_key[0] != choice:  # the sidebar's maze changed
        learned_key = None
    current = config is not None and learned_key is not None and learned_key[1:] == (config, seed)
    if config is not None and not current:       # before a run, or the settings changed since
        sample_notice(data)
    learned = None
    st.session_state["ctl_shown"] = False
    if learned_key is None:
        widgets.control_caption("Choose a representation, d and the sample budget, then press **Learn**. Below: what "
                                "the learner should find, the optimal policy and its values V*.", info=True)
        downloads.chart(control_view.figures(env, settings, data)["control_preview"], key="control_preview",
                        page="control")
    else:
        try:
            learned = cc.learn(*learned_key)
        except InputError as err:
            st.session_state.pop("control_learned", None)
            st.error(str(err))
    if learned is not None:
        shown = learned_key[1]
        if not current and config is not None:
            st.info("The settings above changed since the last **Learn**: the results below are still those of "
                    f"{rlcore.REGISTRY[shown.method].label}, d = {shown.dim}, {shown.num_walks} × "
                    f"{shown.walk_length} samples, seed {learned_key[2]}.")
        report = learned.report
        m1, m2, m3, m4 = st.columns(4)
        m1.metric("Learned policy: exact steps", f"{report.exact_avg_steps:.1f}",
                  delta=f"{report.exact_avg_steps - report.optimal_avg_steps:+.1f} vs optimal", delta_color="inverse")
        m2.metric("Optimal policy: exact steps", f"{report.optimal_avg_steps:.1f}")
        m3.metric("Learned: sampled steps", f"{report.avg_steps:.1f}",
                  help="One rollout from every non-goal cell, averaged (the thesis's figure).")
        m4.metric("Rollouts that arrived", f"{100 * report.success:.0f} %")
        st.caption(
            f"**Steps to the goal** are averaged over every non-goal start cell, each walk cut at {HORIZON} steps "
            f"(a policy that never arrives counts {HORIZON}): *exact* is the expected figure computed from the "
            "true model, *sampled* is one actual rollout from each cell, so it scatters around the exact one. "
            f"LSPI: {learned.iterations} iterations, "
            f"{ {'converged': 'converged', 'cycle': 'cycling', 'cap': 'stopped at the cap'}[learned.ending]}."
        )
        st.caption(control_view.goal_entries_text(learned.goal_entries, learned.n_samples))
        for note in learned.notes():
            st.warning(note)
        st.session_state.setdefault("ctl_start", control_view.default_start(mdp, learned))
        new = selected_state("ctl_policy_map", "control_last_click", set(live.tolist()))
        if new is not None:
            st.session_state["ctl_start"] = new
        if st.session_state["ctl_start"] not in set(live.tolist()):
            st.session_state["ctl_start"] = control_view.default_start(mdp, learned)
        start = st.session_state["ctl_start"]
        run = dict(data, learned=learned, learned_config=shown, start=start, path=cc.rollout_path(*learned_key, start))
        figures = control_view.figures(env, settings, run)
        st.session_state["ctl_shown"] = current

        def draw(key: str, **kwargs) -> None:
            """A figure of the run, with the export menu while the widgets are the run's settings
            (the menu's settings file then makes the same figure: ``python -m rlcore export``)."""
            if current:
                downloads.chart(figures[key], key=key, page="control", **kwargs)
            else:
                chart.plotly_chart(figures[key], key=key, **kwargs)

        left, right = st.columns(2)
        with left:
            draw("ctl_policy_map", on_select="rerun", selection_mode="points")
        with right:
            draw("control_optimal_map")
        st.caption("Click a cell of the left map to start the rollout below there. The colours are on their own "
                   "scales: LSPI's Q fits the samples, not V*, so compare the shapes, not the numbers.")
        left, right = st.columns(2)
        with left:
            draw("control_steps_bars")
        with right:
            draw("control_steps_map")
        left, right = st.columns(2)
        with left:
            draw("control_coverage")
            st.caption(f"{learned.n_samples:,} transitions (N × T = {shown.num_walks} × {shown.walk_length}); "
                       f"the goal was entered {learned.goal_entries} times. Colour: how often a cell occurs in the "
                       "samples (as s or s′). LSPI knows nothing about cells crossed out.")
        with right:
            draw("control_rollout")
            st.caption(f"Press ▶ play. The optimal policy needs {learned.optimal_expected[start]:.1f} steps from "
                       f"{names[start]} on average; a move fails (the agent stays) with probability 0.1."
                       + (" The rollout starts at the maze's start S until you click another cell."
                          if mdp.start is not None else ""))


def use_samples(n: int, t: int) -> None:
    st.session_state["ctl_walks"], st.session_state["ctl_length"] = n, t


def sample_notice(data: dict) -> None:
    """Before a run: what these settings' samples see of the goal (:func:`views.control.sample_diagnosis_text`),
    and the smallest N × T that reaches it to use."""
    level, text = control_view.sample_diagnosis_text(data, mdp.start is not None)
    if level == "caption":
        widgets.control_caption(text)
        return
    st.warning(text)
    smallest = data["smallest"]
    if smallest is not None:
        st.button(f"Use N × T = {smallest.num_walks} × {smallest.walk_length}", key="ctl_use_samples_go",
                  on_click=use_samples, args=(smallest.num_walks, smallest.walk_length))


def sweep_view() -> None:
    """The second tab: Fig 4.8, GRPI's steps to the goal against d, computed here while the tab is open."""
    st.markdown("Fig 4.8 of the thesis: the average steps to the goal of GRPI's policy as d grows, for several "
                "representations (mean ± standard error over runs; run r uses seed + r for every method and d, "
                "so the curves are paired). Each run is the **exact** expected figure of §4.3.1's evaluation.")
    f1, f2, f3 = st.columns([2, 2, 1])
    with f1:
        fig_methods = widgets.setting(CONTROL, "ctl_fig_methods", format_func=lambda n: rlcore.REGISTRY[n].label)
        fig_dims = widgets.setting(CONTROL, "ctl_fig_dims")
    with f2:
        fig_runs = widgets.setting(CONTROL, "ctl_fig_runs")
        fig_walks, fig_length = samples_widgets("ctl_fig")
    with f3:
        fig_seed = widgets.setting(CONTROL, "ctl_fig_seed")
        run_sweep_clicked = st.button("Run sweep", type="primary", key="ctl_fig_run", use_container_width=True)
        stop_clicked = st.button("Cancel sweep", key="ctl_fig_stop_go", use_container_width=True,
                                 help="Cancels after the current run; the finished points stay.")
    sweep_spec = (choice, tuple(fig_methods), tuple(sorted(fig_dims)), fig_runs, fig_walks, fig_length, fig_seed)
    job = st.session_state.get("control_sweep")
    # A link of a view that showed a finished sweep (ctl_fig_shown) runs it on arrival (cached runs
    # come back at once), as its author pressed Run sweep.
    if st.session_state.get("ctl_fig_shown") and job is None:
        run_sweep_clicked = True
    if run_sweep_clicked:
        try:             # the sweep of these settings as a link or a settings file names it (export's too)
            configs = control_view.sweep_configs(mdp, ui.session_settings(CONTROL))
            job = {"spec": sweep_spec, "configs": configs, "results": [None] * len(configs), "stopped": False,
                   "optimal_steps": ui.view_data(CONTROL, choice, control_view.learn_settings(
                       ui.session_settings(CONTROL)))["optimal_steps"]}
            st.session_state["control_sweep"] = job
        except InputError as err:
            st.error(str(err))
    if stop_clicked and job is not None:
        job["stopped"] = True
    ours = job is not None and job["spec"] == sweep_spec      # the sweep of the settings shown
    sweep_bar = st.empty()
    sweep_chart = st.empty()
    sweep_note = st.empty()
    if ours:
        draw_sweep(job, sweep_chart, sweep_note)
    elif job is not None:
        widgets.control_caption("The settings changed since the last sweep: press **Run sweep** to compute these.",
                                info=True)
    else:
        widgets.control_caption("Choose representations and dimensions and press **Run sweep**; each run takes well "
                                "under a second for PVFs on the small mazes, a few seconds for node2vec.", info=True)

    # Last, after the tab's figures, so the page is usable while it runs: a rerun (any click,
    # Cancel included) interrupts it at the next progress update, the finished runs stay, and
    # it goes on whenever this tab is open again.
    if ours and not job["stopped"] and None in job["results"]:
        pending = [i for i, v in enumerate(job["results"]) if v is None]
        total = len(job["results"])
        for chunk_start in range(0, len(pending), fig_runs):
            chunk = pending[chunk_start:chunk_start + fig_runs]
            done_before = total - len(pending) + chunk_start
            sweep_bar.progress(done_before / total, text=f"Run {done_before + 1} of {total}")
            results = rlcore.run_sweep(
                cc.sweep_point, [dict(choice=choice, **job["configs"][i]) for i in chunk],
                progress=lambda k, n, b=done_before: sweep_bar.progress((b + k) / total,
                                                                        text=f"Run {b + k} of {total}"))
            for i, value in zip(chunk, results):
                job["results"][i] = value
            draw_sweep(job, sweep_chart, sweep_note)
        sweep_bar.empty()
    st.session_state["ctl_fig_shown"] = ours and None not in job["results"]


def tasks_view() -> None:
    """The third tab: §5.4's tasks sharing one representation (:func:`multitask_tab`)."""
    maze = ui.load(choice)[1]
    if maze is None:
        st.info("The multi-task tab places goals and danger cells on a maze: pick a maze preset or draw one.")
    else:
        multitask_tab(maze)


# Only the open tab runs (a tab change reruns): the others' widgets and figures would cost
# every rerun of this page, on the server and in the browser (a new browser's first visit
# also fetched the code of their widgets), for nothing on screen.
for tab, view in zip(widgets.tabs(CONTROL, "ctl_tab"),
                     (learn_view, sweep_view, tasks_view)):
    with tab:
        if tab.open:
            view()
