// A plotly chart drawn with the cartesian bundle of plotly.js (static/, 1.5 MB) instead of
// Streamlit's own full bundle (4.7 MB): a new browser compiles it in a third of the time.
// Python side and the reasons: appkit/chart.py.  `data`: JSON bytes of {figure, figure_id (its
// digest), themes: {light, dark}, config, select: the selection modes ([] for none), height}.
const BUNDLE = "app/static/plotly-cartesian-4.1.1.min.js";

function loadPlotly() {
  if (!window.__rlcorePlotly) {
    window.__rlcorePlotly = new Promise((resolve, reject) => {
      const script = document.createElement("script");
      script.src = new URL(BUNDLE, document.baseURI).href;
      const failed = () => {
        window.__rlcorePlotly = null;   // a later chart tries again
        reject(new Error("plotly.js could not be loaded from " + script.src));
      };
      // Without static serving the server answers with its HTML page, which loads but defines nothing.
      script.onload = () => (window.Plotly ? resolve(window.Plotly) : failed());
      script.onerror = failed;
      document.head.appendChild(script);
    });
  }
  return window.__rlcorePlotly;
}

// The page's Streamlit theme, light or dark, from its background colour (a custom property
// Streamlit sets around each component).
function themeBase(node) {
  const host = node instanceof ShadowRoot ? node.host : node;
  const probe = document.createElement("span");
  probe.style.color = getComputedStyle(host).getPropertyValue("--st-background-color").trim() || "white";
  document.body.appendChild(probe);
  const [r, g, b] = getComputedStyle(probe).color.match(/[\d.]+/g).map(Number);
  probe.remove();
  return 0.299 * r + 0.587 * g + 0.114 * b < 128 ? "dark" : "light";
}

// Streamlit's placeholder template (colours #000001...) becomes the template Streamlit's own
// charts resolve it to in the page's theme, and the title is bold as Streamlit makes it (also
// each animation frame's title); a figure with a template of its own keeps its look.
function themed(figure, themes, base) {
  const layout = figure.layout || {};
  const colorway = ((layout.template || {}).layout || {}).colorway || [];
  if (layout.template && colorway[0] !== "#000001") return layout;
  layout.template = themes[base];
  for (const l of [layout, ...(figure.frames || []).map((f) => f.layout || {})]) {
    if (typeof l.title === "string") l.title = {text: l.title};
    if (l.title && l.title.text && !l.title.text.startsWith("<b>")) l.title.text = "<b>" + l.title.text + "</b>";
  }
  return layout;
}

// As st.plotly_chart: with a selection asked for, hover on the closest point, clicks select
// points unless the figure drags a box or a lasso, and drag pans unless only areas are asked for;
// a figure's own settings stay.
function selectionLayout(layout, modes) {
  if (layout.hovermode === undefined) layout.hovermode = "closest";
  if (layout.dragmode === undefined) {
    layout.dragmode = modes.includes("points") ? "pan" : modes.includes("box") ? "select" : "lasso";
  }
  if (layout.clickmode === undefined) {
    layout.clickmode = ["select", "lasso"].includes(layout.dragmode) ? "event" : "event+select";
  }
}

// Streamlit's selection event (st.plotly_chart's on_select): points with snake_case keys, and
// the figure they were selected on (appkit/chart.py's selection drops a selection on another).
function selection(event, modes, figureId) {
  const points = ((event && event.points) || []).map((p) => {
    const point = {curve_number: p.curveNumber, point_number: p.pointNumber, point_index: p.pointIndex,
                   x: p.x, y: p.y};
    if (p.z !== undefined) point.z = p.z;
    if (p.customdata !== undefined) point.customdata = p.customdata;
    if (p.data && p.data.legendgroup !== undefined) point.legendgroup = p.data.legendgroup;
    return point;
  });
  const box = [], lasso = [];
  if (event && event.range && modes.includes("box")) {
    box.push({xref: "x", yref: "y", x: event.range.x, y: event.range.y});
  }
  if (event && event.lassoPoints && modes.includes("lasso")) {
    lasso.push({xref: "x", yref: "y", x: event.lassoPoints.x, y: event.lassoPoints.y});
  }
  return {points, point_indices: points.map((p) => p.point_index), box, lasso, figure: figureId};
}

// st.plotly_chart's "fullscreen" control, for a projector: the chart fills the screen.
const FULLSCREEN = {
  name: "fullscreen", title: "Full screen (Esc leaves)",
  icon: {width: 1000, height: 1000,
         path: "M0 0h350v100H100v250H0zM650 0h350v350H900V100H650z" +   // four corners
               "M0 650h100v250h250v100H0zM900 650h100v350H650V900h250z"},
  click: (gd) => (document.fullscreenElement ? document.exitFullscreen() : gd.requestFullscreen()),
};

function onFullscreenChange(Plotly, el) {
  const full = document.fullscreenElement === el;
  el.style.background = full ? el._fullLayout.paper_bgcolor : "";
  Plotly.relayout(el, full ? {width: window.screen.width, height: window.screen.height} : el.__rlcoreSize);
}

// The animation player (appkit/chart.py): reset, step, play / pause, speed and a slider, in the browser.
// Playing shows the frame due at the chosen speed since play was pressed, skipping frames when drawing
// falls behind, so the rate follows the speed; one frame is drawn at a time (the latest asked for).
const SPEEDS = [1, 2, 4, 8, 16, 32];

function button(text, title, onClick) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  b.title = title;
  b.style.cssText = "color:inherit;background:transparent;border:1px solid rgba(128,128,128,.5);" +
    "border-radius:4px;padding:1px 8px;font:inherit;cursor:pointer;";
  b.addEventListener("click", onClick);
  return b;
}

function makePlayer(Plotly, el) {
  const p = {frame: 0, shown: 0, target: 0, n: 1, labels: [], playing: false, fps: 8, serverFps: null,
             busy: false, timer: null, t0: 0, f0: 0, drawn: 0};
  const bar = document.createElement("div");
  bar.className = "rlcore-player";
  bar.style.cssText = "display:flex;flex-wrap:wrap;align-items:center;gap:6px;margin-top:4px;font-size:14px;";
  const label = document.createElement("span");
  label.className = "rlcore-player-label";
  label.style.cssText = "flex-basis:100%;font-weight:600;";
  const slider = document.createElement("input");
  slider.type = "range";
  slider.min = "0";
  slider.className = "rlcore-player-slider";
  slider.style.cssText = "flex:1 1 200px;";
  const speed = document.createElement("select");
  speed.className = "rlcore-player-speed";
  speed.title = "frames per second";
  speed.style.cssText = "color:inherit;background:transparent;font:inherit;";
  for (const s of SPEEDS) speed.add(new Option(s + " frames/s", String(s)));
  const play = button("▶ play", "play from this frame", () => (p.playing ? stop() : start()));
  play.className = "rlcore-player-play";

  function setLabel() {
    label.textContent = "frame " + (p.frame + 1) + " of " + p.n + ": " + (p.labels[p.frame] || "");
    slider.value = String(p.frame);
    play.textContent = p.playing ? "❚❚ pause" : "▶ play";
  }
  function pump() {        // draw the latest frame asked for, one at a time
    if (p.busy || p.target === p.shown || !el.isConnected) return;
    const f = p.target;
    p.busy = true;
    Promise.resolve(Plotly.animate(el, [String(f)], {mode: "immediate", frame: {duration: 0, redraw: true},
                                                     transition: {duration: 0}}))
      .catch(() => null)
      .then(() => { p.busy = false; p.shown = f; p.drawn += 1; pump(); });
  }
  function show(f) {
    p.frame = Math.max(0, Math.min(p.n - 1, f));
    p.target = p.frame;
    setLabel();
    pump();
  }
  function tick() {
    p.timer = null;
    if (!p.playing) return;
    const due = p.f0 + Math.floor((performance.now() - p.t0) * p.fps / 1000);
    if (due >= p.n - 1) { show(p.n - 1); stop(); return; }
    if (due !== p.frame) show(due);
    p.timer = setTimeout(tick, Math.max(4, Math.min(50, 250 / p.fps)));
  }
  function start() {
    if (p.frame >= p.n - 1) show(0);
    p.playing = true;
    p.t0 = performance.now();
    p.f0 = p.frame;
    setLabel();
    tick();
  }
  function stop() {
    p.playing = false;
    if (p.timer) clearTimeout(p.timer);
    p.timer = null;
    setLabel();
  }
  function setSpeed(fps) {
    p.fps = fps;
    speed.value = String(fps);
    if (p.playing) { p.t0 = performance.now(); p.f0 = p.frame; }
  }
  speed.addEventListener("change", () => setSpeed(Number(speed.value)));
  slider.addEventListener("input", () => { stop(); show(Number(slider.value)); });
  bar.append(label, button("|◀ reset", "the first frame", () => { stop(); show(0); }),
             button("◀ step", "one frame back", () => { stop(); show(p.frame - 1); }), play,
             button("step ▶", "one frame on", () => { stop(); show(p.frame + 1); }), speed, slider);
  el.after(bar);
  Object.assign(p, {bar, show, stop, setSpeed, setLabel,
    load(meta) {              // a new figure: its frames, opening on meta.start
      stop();
      p.n = meta.n;
      p.labels = meta.labels;
      slider.max = String(meta.n - 1);
      p.frame = p.shown = p.target = meta.start;
      setLabel();
    }});
  return p;
}

function updatePlayer(Plotly, el, figure, player) {
  const meta = ((figure.layout || {}).meta || {}).player;
  if (!meta) return;
  const p = el.__rlcorePlayer || (el.__rlcorePlayer = makePlayer(Plotly, el));
  if (p.figure !== el.__rlcoreFigure) {
    p.figure = el.__rlcoreFigure;
    p.load(meta);
    if (meta.fps && !player.fps) p.setSpeed(meta.fps);   // the figure's own speed (rlcore.plots.player_meta)
  }
  if (player.fps && player.fps !== p.serverFps) {   // the page's speed setting changed (or is new)
    p.serverFps = player.fps;
    p.setSpeed(player.fps);
  }
}

export default function (component) {
  const {parentElement, setStateValue} = component;
  const data = JSON.parse(new TextDecoder().decode(component.data));   // appkit/chart.py's _payload
  let el = parentElement.querySelector(".rlcore-chart");
  if (!el) {
    el = document.createElement("div");
    el.className = "rlcore-chart";
    parentElement.appendChild(el);
  }
  const figure = data.figure;
  const base = themeBase(parentElement);
  const layout = themed(figure, data.themes, base);
  const modes = data.select || [];
  if (modes.length) selectionLayout(layout, modes);
  el.style.height = (layout.height || data.height) + "px";
  el.style.width = layout.width ? layout.width + "px" : "100%";
  const remove = ["sendChartToCloud"];
  if (!modes.includes("box")) remove.push("select2d");
  if (!modes.includes("lasso")) remove.push("lasso2d");
  const given = data.config || {};   // a page's buttons add to these, as with st.plotly_chart
  const config = Object.assign({displaylogo: false, responsive: true}, given, {
    modeBarButtonsToRemove: [...remove, ...(given.modeBarButtonsToRemove || [])],
    modeBarButtonsToAdd: [FULLSCREEN, ...(given.modeBarButtonsToAdd || [])],
  });
  el.__rlcoreSize = {width: layout.width || null, height: layout.height || null};
  loadPlotly().then((Plotly) => {
    if (!el.isConnected) return null;   // unmounted while plotly.js loaded: nothing to draw, nothing to leak
    // The figure drawn already (a rerun that changed something else): drawing it again would only
    // reset an animation's frame.
    const same = el.__rlcoreFigure === data.figure_id && data.figure_id && el.__rlcoreDrawn &&
      el.__rlcoreTheme === base;
    const drawn = same ? null : Promise.resolve(
      Plotly.react(el, {data: figure.data || [], layout, frames: figure.frames || [], config}));
    if (!el.__rlcoreListening) {
      el.__rlcoreListening = true;
      const report = (event) => {   // a selection the page already has would only rerun it
        if (!el.__rlcoreModes.length) return;
        const chosen = selection(event, el.__rlcoreModes, el.__rlcoreFigure);
        const text = JSON.stringify(chosen);
        if (text === el.__rlcoreSent) return;
        el.__rlcoreSent = text;
        setStateValue("selection", chosen);
      };
      el.on("plotly_selected", report);
      el.on("plotly_deselect", () => report(null));
      // A column that changes width without the window (the sidebar folding) resizes the chart.
      el.__rlcoreResize = new ResizeObserver(() => Plotly.Plots.resize(el).catch(() => {}));   // hidden: no size
      el.__rlcoreResize.observe(el);
      el.addEventListener("fullscreenchange", () => onFullscreenChange(Plotly, el));
    }
    el.__rlcoreModes = modes;
    el.__rlcoreFigure = data.figure_id;
    el.__rlcoreDrawn = true;
    el.__rlcoreTheme = base;
    updatePlayer(Plotly, el, figure, data.player || {});
    return drawn;
  }, (err) => {
    el.textContent = "This chart could not be drawn (" + err.message + "). Start the app from its folder " +
      "(streamlit run app.py), whose .streamlit/config.toml serves the static/ folder.";
  }).catch((err) => {
    el.textContent = "This chart could not be drawn: " + err.message;
  });
  return () => {   // unmounted: plotly's listeners, the observer and the player go with the chart
    if (el.__rlcoreResize) el.__rlcoreResize.disconnect();
    if (el.__rlcorePlayer) { el.__rlcorePlayer.stop(); el.__rlcorePlayer.bar.remove(); el.__rlcorePlayer = null; }
    el.__rlcoreDrawn = false;
    el.__rlcoreFigure = null;
    if (window.Plotly) window.Plotly.purge(el);
    el.__rlcoreListening = false;
  };
}
