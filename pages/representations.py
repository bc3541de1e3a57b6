"""Representations: features of the chosen environment and how well they fit its values.

The page draws the view's widgets (rlcore.views.REPRESENTATIONS; a representation's own from its
method's Params), computes through the view's pipeline (rlcore.views.representations) in the app's
cache and draws its figures; the MSE curves wait for a button where they train once per dimension.
"""

import numpy as np
import streamlit as st

import rlcore
from appkit import chart, downloads, tour_banner, ui, widgets
from rlcore import FeatureSpec, InputError, budgets, plots
from rlcore import views
from rlcore.views import MAX_APP_DIM, REPRESENTATIONS
from rlcore.views import representations as repr_view
from rlcore.text import markdown_literal

ui.require_app()
tour_banner.show("pages/representations.py")

choice, mdp = ui.current_env()
env = ui.load(choice)
st.title(f"Representations — {markdown_literal(choice.label)}")


def label(name: str) -> str:
    return rlcore.REGISTRY[name].label


def method_controls(k: int) -> bool:
    """Widgets for the k-th representation; False after showing an error in them."""
    key = f"repr_{k}"
    name = widgets.setting(REPRESENTATIONS, f"{key}_method", format_func=label)
    method = rlcore.REGISTRY[name]
    st.caption(method.description)
    with st.expander("Hyperparameters", expanded=False):
        params = ui.param_widgets(method, key)
        st.number_input("seed", min_value=0, value=0, step=1, key=views.method_key(key, name, "seed"),
                        help="Seed of the method's random generator: same seed, same features.")
    try:
        top = views.dimension_top(mdp, method, params)
    except InputError as err:
        st.error(str(err))
        return False
    if name == "onehot":
        dim = mdp.n_states
        st.caption(f"One-hot features have {dim} dimensions, one per state.")
    elif top <= method.min_dim:  # a slider needs two ends: one dimension fits here
        dim = method.min_dim
        st.caption(f"Dimension d = {dim}: the only one {label(name)} offers on this environment.")
    else:
        dim = st.slider("Dimension d", min_value=method.min_dim, max_value=top,
                        value=views.default_dim(method, top, 10), step=method.dim_step,
                        key=views.method_key(key, name, "dim"),
                        help=f"At most {top} here.")
    widgets.note("representation" if k == 0 else "and", label(name))
    widgets.note("d" if k == 0 else "its d", dim)
    return True


def cached(spec: FeatureSpec) -> bool:
    """True when the features of ``spec`` on this environment are in the app's cache: they cost nothing."""
    return ui.features.key(choice, spec) in ui.features.cache


policy_col, scale_col, compare_col = st.columns([1, 1.3, 1.2])
with policy_col:
    target = widgets.setting(REPRESENTATIONS, "repr_policy")
with scale_col:
    widgets.setting(REPRESENTATIONS, "repr_value_scale")
with compare_col:
    compare = widgets.setting(REPRESENTATIONS, "repr_compare")
true_slot = st.container()      # the target once, above the two representations' columns
columns = st.columns(2) if compare else [st.container()]
usable = []
for k, col in enumerate(columns):
    with col:
        usable.append(method_controls(k))
settings = ui.session_settings(REPRESENTATIONS)
with st.spinner("Computing features…"):
    data = ui.view_data(REPRESENTATIONS, choice, settings, budget_seconds=budgets.BUDGET_SECONDS)
V = data["V"]
shown = repr_view.built(data)
if compare:
    with true_slot, st.columns([1, 2, 1])[1]:
        true_map = ui.view_figures(REPRESENTATIONS, choice, env, settings, data, ["repr_chart_true"])["repr_chart_true"]
        downloads.chart(true_map, key="repr_chart_true")
for item, col, ok in zip(data["shown"], columns, usable):
    with col:
        if isinstance(item, repr_view.Refused):
            if ok:
                st.error(item.message)
            continue
        st.metric(f"MSE of the least-squares fit ({label(item.spec.method)}, d = {item.spec.dim})",
                  f"{item.fit.mse:.4g}")
        n_maps = 2 if compare else 3
        maps = ui.view_figures(REPRESENTATIONS, choice, env, settings, data,
                               [f"repr_chart_fit_{item.k}_{j}" for j in range(n_maps)])
        for j, sub in enumerate(st.columns(n_maps)):
            with sub:
                downloads.chart(maps[f"repr_chart_fit_{item.k}_{j}"], key=f"repr_chart_fit_{item.k}_{j}")

if not shown:
    st.stop()
st.query_params.update(method=shown[0].spec.method, dim=str(shown[0].spec.dim))
names_shown = list(dict.fromkeys(s.spec.method for s in shown))


def curve_view() -> None:
    """Fig 4.6-style MSE against d of the representations shown and any added ones."""
    others = widgets.setting(REPRESENTATIONS, "repr_curve_methods", format_func=label)
    chosen = list(dict.fromkeys([m for m in names_shown if m != "onehot"] + others))
    if not chosen:
        st.info("One-hot features fit every value function exactly: add representations to see their curves.")
    above = {s.spec.method: s.spec for s in reversed(shown)}  # the left one wins a tie
    dims, bases, nested_builds, slow_builds = repr_view.curve_plan(mdp, chosen, above)
    # Nested bases (PVFs) need one build for the whole curve and are drawn at once; the
    # others train once per dimension, so they wait for the button.
    slow = [b for b in bases if not rlcore.REGISTRY[b.method].nested]
    curve_key = (choice, target, tuple(bases), tuple(dims))
    asked = st.session_state.setdefault("curves_asked", set())
    # The work is estimated before any of it is done (rlcore.budgets), on the builds not yet cached.
    _, refused = repr_view.share_budget(mdp, [b for b in nested_builds if not cached(b)], budgets.BUDGET_SECONDS)
    slow_seconds, refused_slow = repr_view.share_budget(mdp, [b for b in slow_builds if not cached(b)],
                                                        budgets.BUDGET_SECONDS)
    refused.update(refused_slow)
    if refused:
        st.warning(f"Left out of the curves: {', '.join(f'{label(m)} (about {s:,.0f} s)' for m, s in refused.items())} "
                   f"of computation here would take the curves past the {budgets.BUDGET_SECONDS:.0f} s one request "
                   "may take: choose fewer representations or a smaller maze, or fit single dimensions from the "
                   "command line (python -m rlcore fit --help).", icon=":material/hourglass_disabled:")
    slow = [b for b in slow if b.method not in refused]
    if slow and curve_key not in asked:
        st.button(f"Compute the curves ({len(slow) * len(dims)} trainings, about {slow_seconds:.0f} s)"
                  if slow_seconds >= 1 else f"Compute the curves ({len(slow) * len(dims)} trainings)",
                  key="repr_curve_go", on_click=asked.add, args=(curve_key,))
    series, skipped = {}, []
    progress = st.progress(0.0, text="Computing curves…")
    for i, base in enumerate(bases):
        method = rlcore.REGISTRY[base.method]
        if (not method.nested and curve_key not in asked) or base.method in refused:
            continue
        if method.nested:
            try:
                full = ui.features(choice, FeatureSpec(base.method, int(dims[-1]), base.seed, base.params))
                series[method.label] = rlcore.mse_by_dimension(full, V, dims)
            except InputError as err:
                skipped.append(f"{base.method}: {err}")
            continue
        mses = []
        for j, d in enumerate(dims):
            progress.progress((i + j / len(dims)) / len(bases), text=f"{base.method}: d = {d}")
            try:
                feats = ui.features(choice, FeatureSpec(base.method, int(d), base.seed, base.params))
                mses.append(rlcore.least_squares_fit(feats, V).mse)
            except InputError as err:  # e.g. a Krylov space shorter than d: a gap in the curve
                mses.append(np.nan)
                skipped.append(f"{base.method} at d = {d}: {err}")
        series[method.label] = np.array(mses)
    progress.empty()
    for note in skipped:
        st.caption(note)
    if series:
        colours = {label(name): plots.method_colour(name) for name in chosen}
        current = [(label(s.spec.method), s.spec.dim, s.fit.mse) for s in shown if label(s.spec.method) in series]
        fig = ui.cached_figure(plots.mse_curves, dims, series, mdp.n_states, colours=colours, current=current)
        downloads.chart(fig, key="repr_chart_curve")
        notes = ["Diamonds and dotted lines: the representations and dimensions chosen above."]
        if any(trace.name.endswith(": exact fit") for trace in fig.data):
            notes.append("An open triangle on the bottom of the axis is an exact fit (MSE at round-off, as at "
                         "d = |S|).")
        if dims[-1] < mdp.n_states:
            notes.append(f"The curves stop at d = {dims[-1]} to keep this page quick: fit a larger d "
                         + ("with the slider above or " if dims[-1] < MAX_APP_DIM else "")
                         + "from the command line (python -m rlcore fit).")
        st.caption(" ".join(notes))


def pca_view() -> None:
    """Fig 5.2-style 2-D PCA of each representation's features, linked to a map of the picked states."""
    if env[1] is None:                 # rooms are a maze's: a graph's points are coloured by value
        st.session_state["repr_pca_colour"] = "value"
    widgets.setting(REPRESENTATIONS, "repr_pca_colour", disabled=env[1] is None)
    highlight = sorted({int(p["customdata"]) for s in shown
                        for p in chart.selection(f"repr_pca_pick_{s.k}")["points"] if "customdata" in p})
    scatter_cols = st.columns(len(shown) + (0 if compare else 1))
    drawable = [s for s in shown if s.phi.shape[1] >= 2]
    figs = ui.view_figures(REPRESENTATIONS, choice, env, ui.session_settings(REPRESENTATIONS), data,
                           highlight=highlight, keys=[f"repr_pca_pick_{s.k}" for s in drawable] + ["repr_chart_pca_map"])
    for col, s in zip(scatter_cols, shown):
        with col:
            if s not in drawable:
                st.info(f"PCA of {label(s.spec.method)} needs at least two dimensions.")
                continue
            downloads.chart(figs[f"repr_pca_pick_{s.k}"], key=f"repr_pca_pick_{s.k}", on_select="rerun",
                            selection_mode=("points", "box", "lasso"))
    st.caption("Click or box-select points to highlight their cells on the map.")
    with st.columns([1, 2, 1])[1] if compare else scatter_cols[-1]:
        downloads.chart(figs["repr_chart_pca_map"], key="repr_chart_pca_map")


def gallery_view() -> None:
    """Fig 4.4-style basis functions of each representation, one map per feature."""
    figs = ui.view_figures(REPRESENTATIONS, choice, env, settings, data, [f"repr_chart_gallery_{s.k}" for s in shown])
    for s in shown:
        downloads.chart(figs[f"repr_chart_gallery_{s.k}"], key=f"repr_chart_gallery_{s.k}")
    st.caption("Each feature on its own diverging scale: red positive, blue negative, white 0; "
               "a constant feature is one colour.")
    if "pvf" in names_shown:
        st.caption("PVF feature 1 is constant (eigenvalue 0): the Laplacian's rows sum to zero (Fig 4.4).")


# Only the open tab runs (a tab change reruns): the other two tabs' figures would cost every
# rerun of this page, on the server and in the browser, for nothing on screen.
for tab, view in zip(widgets.tabs(REPRESENTATIONS, "repr_tab"),
                     (curve_view, pca_view, gallery_view)):
    with tab:
        if tab.open:
            view()
