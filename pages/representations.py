"""Representations: features of the chosen environment and how well they fit its values."""

import numpy as np
import streamlit as st
from sklearn.decomposition import PCA

import rlcore
from pages import _ui
from rlcore import FeatureSpec, InputError, plots
from rlcore.maze import room_labels

GALLERY = 8
CURVE_POINTS = 10
#: Largest dimension offered by the slider and the curves: keeps a rerun interactive
#: on the largest mazes (README, "Size limits").
MAX_APP_DIM = 200

choice, mdp = _ui.current_env()
st.title(f"Representations — {choice.label}")
methods = sorted(rlcore.REGISTRY)

# A shared link (?env=...&method=...&dim=...) opens the page on the same features.
linked_method, linked_dim = st.query_params.get("method"), st.query_params.get("dim")
if linked_method in methods and "rep0_method" not in st.session_state:
    st.session_state["rep0_method"] = linked_method
    if linked_dim and linked_dim.isdigit():
        st.session_state[f"rep0_{linked_method}_dim"] = int(linked_dim)


def method_controls(key: str, default: str) -> FeatureSpec | None:
    """Widgets for one representation; the spec, or None after showing an error."""
    name = st.selectbox("Representation", methods, index=methods.index(default), key=f"{key}_method",
                        format_func=lambda n: rlcore.REGISTRY[n].label)
    method = rlcore.REGISTRY[name]
    st.caption(method.description)
    with st.expander("Hyperparameters", expanded=False):
        params = _ui.param_widgets(method, key)
        seed = int(st.number_input("seed", min_value=0, value=0, step=1, key=f"{key}_{name}_seed",
                                   help="Seed of the method's random generator: same seed, same features."))
    try:
        top = min(method.max_dim(mdp, params), MAX_APP_DIM)
    except InputError as err:
        st.error(str(err))
        return None
    if name == "onehot":
        dim = mdp.n_states
        st.caption(f"One-hot features have {dim} dimensions, one per state.")
    else:
        dim = st.slider("Dimension d", min_value=method.min_dim, max_value=max(top, method.min_dim),
                        value=min(10, top), step=method.dim_step, key=f"{key}_{name}_dim",
                        help=f"At most {top} here.")
    try:
        return FeatureSpec.of(name, dim, seed, **params)
    except InputError as err:
        st.error(str(err))
        return None


def build(spec: FeatureSpec) -> np.ndarray | None:
    try:
        with st.spinner(f"Computing {spec.method} features…"):
            return _ui.features(choice, spec)
    except InputError as err:
        st.error(str(err))
        return None


target = st.radio("Fit the values of", ["random", "optimal"], horizontal=True, key="rep_policy",
                  help="Least squares (eq. 4.10) against the exact value function of this policy.")
compare = st.toggle("Compare two representations side by side", key="rep_compare")
V = _ui.values(choice, target)
kinds = _ui.kinds(choice)

if compare:  # the target once, above the two representations
    st.plotly_chart(plots.state_map(mdp, V, f"true V ({target} policy)", kinds=kinds, height=330), key="rep_true")
columns = st.columns(2) if compare else [st.container()]
specs = []
for k, col in enumerate(columns):
    with col:
        spec = method_controls(f"rep{k}", "pvf" if k == 0 else "random")
        specs.append(spec)
        phi = None if spec is None else build(spec)
        if phi is None:
            continue
        fit = rlcore.least_squares_fit(phi, V)
        st.metric("MSE of the least-squares fit", f"{fit.mse:.4g}")
        error = fit.fitted - V
        span = float(np.max(np.abs(error))) or 1.0
        vrange = (float(min(V.min(), fit.fitted.min())), float(max(V.max(), fit.fitted.max())))
        panels = [("fitted V", dict(per_state=fit.fitted, zrange=vrange)),
                  ("error (fitted − true)", dict(per_state=error, colourscale=plots.DIVERGING, zmid=0.0,
                                                 zrange=(-span, span)))]
        if not compare:
            panels.insert(0, ("true V", dict(per_state=V, zrange=vrange)))
        for j, (sub, (title, kw)) in enumerate(zip(st.columns(len(panels)), panels)):
            with sub:
                st.plotly_chart(plots.state_map(mdp, title=title, kinds=kinds, height=330, **kw),
                                key=f"rep_fit_{k}_{j}")

spec = specs[0]
phi = None if spec is None else build(spec)
if phi is None:
    st.stop()
st.query_params.update(method=spec.method, dim=str(spec.dim))

curve_tab, pca_tab, gallery_tab = st.tabs(["MSE vs dimension", "2-D PCA of the features", "Basis functions"])

with curve_tab:
    chosen = st.multiselect("Representations on the plot", [m for m in methods if m != "onehot"],
                            default=[spec.method] if spec.method != "onehot" else ["pvf"],
                            format_func=lambda n: rlcore.REGISTRY[n].label, key="curve_methods",
                            help="Each at its default hyperparameters (the one chosen above with its settings).")
    top = min([rlcore.REGISTRY[m].max_dim(mdp, rlcore.REGISTRY[m].defaults()) for m in chosen] + [MAX_APP_DIM // 2])
    step = max(rlcore.REGISTRY[m].dim_step for m in chosen) if chosen else 1
    dims = np.unique(np.linspace(step, top, min(CURVE_POINTS, top)) // step * step).astype(int)
    bases = [spec if name == spec.method else FeatureSpec.of(name, rlcore.REGISTRY[name].min_dim) for name in chosen]
    # Nested bases (PVFs) need one build for the whole curve and are drawn at once; the
    # others train once per dimension, so they wait for the button.
    slow = [b for b in bases if not rlcore.REGISTRY[b.method].nested]
    curve_key = (choice, target, tuple(bases), tuple(dims))
    asked = st.session_state.setdefault("curves_asked", set())
    if slow and curve_key not in asked:
        if st.button(f"Compute the curves ({len(slow) * len(dims)} trainings)", key="curve_go"):
            asked.add(curve_key)
    series, skipped = {}, []
    progress = st.progress(0.0, text="Computing curves…")
    for i, base in enumerate(bases):
        method = rlcore.REGISTRY[base.method]
        if not method.nested and curve_key not in asked:
            continue
        if method.nested:
            try:
                full = _ui.features(choice, FeatureSpec(base.method, int(dims[-1]), base.seed, base.params))
                series[method.label] = rlcore.mse_by_dimension(full, V, dims)
            except InputError as err:
                skipped.append(f"{base.method}: {err}")
            continue
        mses = []
        for j, d in enumerate(dims):
            progress.progress((i + j / len(dims)) / len(bases), text=f"{base.method}: d = {d}")
            try:
                phi = _ui.features(choice, FeatureSpec(base.method, int(d), base.seed, base.params))
                mses.append(rlcore.least_squares_fit(phi, V).mse)
            except InputError as err:  # e.g. a Krylov space shorter than d: a gap in the curve
                mses.append(np.nan)
                skipped.append(f"{base.method} at d = {d}: {err}")
        series[method.label] = np.array(mses)
    progress.empty()
    for note in skipped:
        st.caption(note)
    if series:
        st.plotly_chart(plots.curves(dims, series, "MSE of the least-squares fit", "dimension d", "MSE",
                                     log_y=True), key="rep_curve")

with pca_tab:
    if phi.shape[1] < 2:
        st.info("PCA needs at least two dimensions.")
    else:
        points = PCA(n_components=2).fit_transform(phi)
        maze = _ui.load(choice)[1]
        colour_by = st.radio("Colour by", ["value", "room"] if maze is not None else ["value"], horizontal=True,
                             key="pca_colour")
        colour = room_labels(maze) if colour_by == "room" else V
        picked = st.session_state.get("pca_pick")
        highlight = []
        if picked and picked.get("selection", {}).get("points"):
            highlight = [int(p["customdata"]) for p in picked["selection"]["points"] if "customdata" in p]
        left, right = st.columns(2)
        with left:
            fig = plots.embedding_scatter(points, colour, mdp.state_names(), f"PCA of {spec.method} (d = {spec.dim})",
                                          categorical=colour_by == "room", highlight=highlight)
            st.plotly_chart(fig, key="pca_pick", on_select="rerun", selection_mode=("points", "box", "lasso"))
            st.caption("Click or box-select points to highlight their cells on the map.")
        with right:
            st.plotly_chart(plots.state_map(mdp, V, "selected states", kinds=kinds, highlight=highlight),
                            key="pca_map")

with gallery_tab:
    k = min(GALLERY, phi.shape[1])
    panels = [(f"feature {j + 1}", phi[:, j]) for j in range(k)]
    st.plotly_chart(plots.state_maps(mdp, panels, cols=4, colourscale=plots.DIVERGING, kinds=kinds),
                    key="rep_gallery")
    if spec.method == "pvf":
        st.caption("Feature 1 is constant (eigenvalue 0): the Laplacian's rows sum to zero (Fig 4.4).")
