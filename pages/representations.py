"""Representations: features of the chosen environment and how well they fit its values.

Every widget's key starts with ``repr_`` (``repr_<k>_...`` for the k-th representation),
so the app's session-state and link mechanism keeps this page's settings.
"""

import numpy as np
import streamlit as st

import rlcore
from appkit import chart, downloads, tour_banner, ui, widgets
from rlcore import FeatureSpec, InputError, budgets, plots
from rlcore import views
from rlcore.views import GALLERY, MAX_APP_DIM, REPRESENTATIONS
from rlcore.views import representations as repr_view
from rlcore.maze import room_labels
from rlcore.representations.pvf import DENSE_LIMIT as PVF_DENSE_LIMIT
from rlcore.text import markdown_literal

ui.require_app()
tour_banner.show("pages/representations.py")

CURVE_POINTS = 10

choice, mdp = ui.current_env()
st.title(f"Representations — {markdown_literal(choice.label)}")
methods = sorted(rlcore.REGISTRY)


def label(name: str) -> str:
    return rlcore.REGISTRY[name].label


def method_controls(k: int) -> FeatureSpec | None:
    """Widgets for the k-th representation; the spec, or None after showing an error."""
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
        return None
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
    try:           # the features of these settings as a link or a settings file names them (export's too)
        return repr_view.feature_spec(mdp, ui.session_settings(REPRESENTATIONS), k)
    except InputError as err:
        st.error(str(err))
        return None


def cached(spec: FeatureSpec) -> bool:
    """True when the features of ``spec`` on this environment are in the app's cache: they cost nothing."""
    return ui.features.key(choice, spec) in ui.features.cache


def build(spec: FeatureSpec) -> np.ndarray | None:
    """The features of ``spec``, or None after an error: also when their estimated work
    (rlcore.budgets, before any of it) is over the budget of one request and not cached."""
    seconds = budgets.feature_seconds(spec.method, mdp.n_states, spec.dim, spec.kwargs)
    if seconds > budgets.BUDGET_SECONDS and not cached(spec):
        st.error(f"{label(spec.method)} at d = {spec.dim} with these settings would take about {seconds:,.0f} s "
                 f"here, over the {budgets.BUDGET_SECONDS:.0f} s one request may take: lower d or the "
                 "hyperparameters that multiply the work (walks, steps, epochs), or compute the features "
                 "from the command line (python -m rlcore features --help).")
        return None
    try:
        with st.spinner(f"Computing {spec.method} features…"):
            return ui.features(choice, spec)
    except InputError as err:
        st.error(str(err))
        return None


policy_col, scale_col, compare_col = st.columns([1, 1.3, 1.2])
with policy_col:
    target = widgets.setting(REPRESENTATIONS, "repr_policy")
with scale_col:
    value_scale = widgets.setting(REPRESENTATIONS, "repr_value_scale")
with compare_col:
    compare = widgets.setting(REPRESENTATIONS, "repr_compare")
V = ui.values(choice, target)
kinds = ui.kinds(choice)
n_columns = 2 if compare else 1

if compare:  # the target once, above the two representations
    _, mid, _ = st.columns([1, 2, 1])
    with mid:
        downloads.chart(plots.state_map(mdp, V, f"true V ({target} policy)", kinds=kinds, height=330,
                                      scale=value_scale), key="repr_chart_true")

shown = []  # (column index, spec, features, fit) of each representation that could be built
for k, col in enumerate(st.columns(n_columns) if compare else [st.container()]):
    with col:
        spec = method_controls(k)
        phi = None if spec is None else build(spec)
        if phi is None:
            continue
        fit = rlcore.least_squares_fit(phi, V)
        shown.append((k, spec, phi, fit))
        st.metric(f"MSE of the least-squares fit ({label(spec.method)}, d = {spec.dim})", f"{fit.mse:.4g}")
        maps = plots.fit_maps(mdp, V, fit.fitted, value_scale, kinds=kinds, compare=compare)
        for j, (sub, fig) in enumerate(zip(st.columns(len(maps)), maps)):
            with sub:
                downloads.chart(fig, key=f"repr_chart_fit_{k}_{j}")

if not shown:
    st.stop()
st.query_params.update(method=shown[0][1].method, dim=str(shown[0][1].dim))
names_shown = list(dict.fromkeys(spec.method for _, spec, _, _ in shown))


def curve_builds(bases: list[FeatureSpec], dims: np.ndarray) -> tuple[list[FeatureSpec], list[FeatureSpec]]:
    """The feature builds of the MSE curves: one at the largest dimension per nested basis,
    one per dimension for the others (which wait for the button)."""
    nested = [FeatureSpec(b.method, int(dims[-1]), b.seed, b.params) for b in bases if rlcore.REGISTRY[b.method].nested]
    others = [FeatureSpec(b.method, int(d), b.seed, b.params) for b in bases if not rlcore.REGISTRY[b.method].nested
              for d in dims]
    return nested, others


def budget_share(specs: list[FeatureSpec]) -> tuple[float, dict[str, float]]:
    """Methods join in the plot's order while their estimated work fits the budget:
    ``(seconds of those kept, {refused method: its seconds})``; cached builds cost nothing."""
    work = budgets.work_seconds(mdp.n_states, [(s.method, s.dim, s.kwargs) for s in specs if not cached(s)])
    kept, refused = 0.0, {}
    for name, seconds in work.by_method:
        if kept + seconds > budgets.BUDGET_SECONDS:
            refused[name] = seconds
        else:
            kept += seconds
    return kept, refused


def curve_view() -> None:
    """Fig 4.6-style MSE against d of the representations shown and any added ones."""
    others = widgets.setting(REPRESENTATIONS, "repr_curve_methods", format_func=label)
    chosen = list(dict.fromkeys([m for m in names_shown if m != "onehot"] + others))
    if not chosen:
        st.info("One-hot features fit every value function exactly: add representations to see their curves.")
    # Nested bases are one build for the whole curve, and on graphs within PVFs' dense limit one
    # decomposition gives every d at once (NetMF, the other nested basis, factorises a dense
    # matrix anyway): those curves go as far as the slider.
    cheap = all(rlcore.REGISTRY[m].nested for m in chosen) and mdp.n_states <= PVF_DENSE_LIMIT
    cap = MAX_APP_DIM if cheap else MAX_APP_DIM // 2
    top = min([rlcore.REGISTRY[m].max_dim(mdp, rlcore.REGISTRY[m].defaults()) for m in chosen] + [cap])
    step = max(rlcore.REGISTRY[m].dim_step for m in chosen) if chosen else 1
    dims = np.unique(np.linspace(step, top, min(CURVE_POINTS, top)) // step * step).astype(int)
    above = {spec.method: spec for _, spec, _, _ in reversed(shown)}  # the left one wins a tie
    bases = [above.get(name, FeatureSpec.of(name, rlcore.REGISTRY[name].min_dim)) for name in chosen]
    # Nested bases (PVFs) need one build for the whole curve and are drawn at once; the
    # others train once per dimension, so they wait for the button.
    slow = [b for b in bases if not rlcore.REGISTRY[b.method].nested]
    curve_key = (choice, target, tuple(bases), tuple(dims))
    asked = st.session_state.setdefault("curves_asked", set())
    # The work is estimated before any of it is done (rlcore.budgets), on the builds not yet cached.
    nested_builds, slow_builds = curve_builds(bases, dims)
    _, refused = budget_share(nested_builds)
    slow_seconds, refused_slow = budget_share(slow_builds)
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
        current = [(label(spec.method), spec.dim, fit.mse) for _, spec, _, fit in shown
                   if label(spec.method) in series]
        fig = plots.mse_curves(dims, series, mdp.n_states, colours=colours, current=current)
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
    from sklearn.decomposition import PCA

    maze = ui.load(choice)[1]
    if maze is None:                   # rooms are a maze's: a graph's points are coloured by value
        st.session_state["repr_pca_colour"] = "value"
    colour_by = widgets.setting(REPRESENTATIONS, "repr_pca_colour", disabled=maze is None)
    colour = room_labels(maze) if colour_by == "room" else V
    highlight = sorted({int(p["customdata"]) for k, *_ in shown
                        for p in chart.selection(f"repr_pca_pick_{k}")["points"] if "customdata" in p})
    scatter_cols = st.columns(len(shown) + (0 if compare else 1))
    for col, (k, spec, phi, _) in zip(scatter_cols, shown):
        with col:
            if phi.shape[1] < 2:
                st.info(f"PCA of {label(spec.method)} needs at least two dimensions.")
                continue
            points = PCA(n_components=2).fit_transform(phi)
            fig = plots.embedding_scatter(points, colour, mdp.state_names(),
                                          f"PCA of {label(spec.method)} (d = {spec.dim})",
                                          categorical=colour_by == "room", highlight=highlight, scale=value_scale,
                                          height=400)
            downloads.chart(fig, key=f"repr_pca_pick_{k}", on_select="rerun", selection_mode=("points", "box", "lasso"))
    st.caption("Click or box-select points to highlight their cells on the map.")
    map_col = st.columns([1, 2, 1])[1] if compare else scatter_cols[-1]
    with map_col:
        downloads.chart(plots.state_map(mdp, V, "selected states", kinds=kinds, highlight=highlight,
                                      scale=value_scale, height=400 if not compare else 330),
                      key="repr_chart_pca_map")


def gallery_view() -> None:
    """Fig 4.4-style basis functions of each representation, one map per feature."""
    for k, spec, phi, _ in shown:
        downloads.chart(plots.basis_gallery(mdp, phi, label(spec.method), kinds=kinds, n_shown=GALLERY),
                      key=f"repr_chart_gallery_{k}")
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
