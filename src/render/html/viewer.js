// linemorph portrait viewer: pan and zoom, with zoom-dependent level of
// detail. A stroke is shown when data-length × zoom ≥ threshold(window).
(function () {
  "use strict";
  const svg = document.querySelector("#view svg");
  const W = svg.viewBox.baseVal.width, H = svg.viewBox.baseVal.height;
  const windows = ["LE", "RE", "LC", "RC", "FH"];
  const base = {};
  // data-lod-le and friends; the dataset key of data-lod-le is lodLe.
  for (const w of windows) base[w] = parseFloat(svg.dataset["lod" + w[0] + w[1].toLowerCase()] || "0");
  // One list, read once: visibility updates are one pass over it.
  const strokes = Array.from(svg.querySelectorAll("[data-length]")).map((el) => ({
    el, w: el.dataset.window, len: parseFloat(el.dataset.length),
  }));
  const dots = Array.from(svg.querySelectorAll("[data-window]:not([data-length])"));
  const on = {}; for (const w of windows) on[w] = true;
  let view = { x: 0, y: 0, w: W, h: H };
  let factor = 1;
  const zoom = () => W / view.w;

  function apply() {
    svg.setAttribute("viewBox", `${view.x} ${view.y} ${view.w} ${view.h}`);
    const z = zoom();
    let shown = 0;
    for (const s of strokes) {
      const vis = on[s.w] && s.len * z >= base[s.w] * factor;
      if (vis) shown++;
      const d = vis ? "" : "none";
      if (s.el.style.display !== d) s.el.style.display = d;
    }
    for (const el of dots) {
      const d = on[el.dataset.window] ? "" : "none";
      if (el.style.display !== d) el.style.display = d;
    }
    document.getElementById("status").textContent =
      `zoom ×${z.toFixed(2)} · ${shown} of ${strokes.length} strokes`;
    svg.dataset.visible = String(shown);
    svg.dataset.zoom = String(z);
  }

  // Zooms by `k` keeping the point (px, py), in SVG units, where it is.
  function zoomAt(k, px, py) {
    const nw = Math.min(W * 4, Math.max(W / 64, view.w / k));
    const s = nw / view.w;
    view = { x: px - (px - view.x) * s, y: py - (py - view.y) * s, w: nw, h: view.h * s };
    apply();
  }
  function toSvg(cx, cy) {
    const r = svg.getBoundingClientRect();
    return [view.x + (cx - r.left) / r.width * view.w, view.y + (cy - r.top) / r.height * view.h];
  }
  const centre = () => [view.x + view.w / 2, view.y + view.h / 2];

  svg.addEventListener("wheel", (e) => {
    e.preventDefault();
    const [px, py] = toSvg(e.clientX, e.clientY);
    zoomAt(Math.exp(-e.deltaY * 0.002), px, py);
  }, { passive: false });

  const pointers = new Map();
  let pinch = 0;
  svg.addEventListener("pointerdown", (e) => { svg.setPointerCapture(e.pointerId); pointers.set(e.pointerId, [e.clientX, e.clientY]); });
  svg.addEventListener("pointermove", (e) => {
    if (!pointers.has(e.pointerId)) return;
    const prev = pointers.get(e.pointerId);
    pointers.set(e.pointerId, [e.clientX, e.clientY]);
    const r = svg.getBoundingClientRect();
    if (pointers.size === 1) {
      view.x -= (e.clientX - prev[0]) / r.width * view.w;
      view.y -= (e.clientY - prev[1]) / r.height * view.h;
      apply();
    } else if (pointers.size === 2) {
      const [a, b] = Array.from(pointers.values());
      const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
      if (pinch > 0) {
        const [px, py] = toSvg((a[0] + b[0]) / 2, (a[1] + b[1]) / 2);
        zoomAt(d / pinch, px, py);
      }
      pinch = d;
    }
  });
  const release = (e) => { pointers.delete(e.pointerId); if (pointers.size < 2) pinch = 0; };
  svg.addEventListener("pointerup", release);
  svg.addEventListener("pointercancel", release);

  document.getElementById("zin").onclick = () => zoomAt(1.5, ...centre());
  document.getElementById("zout").onclick = () => zoomAt(1 / 1.5, ...centre());
  document.getElementById("reset").onclick = () => { view = { x: 0, y: 0, w: W, h: H }; apply(); };
  const slider = document.getElementById("threshold");
  slider.oninput = () => { factor = parseFloat(slider.value); document.getElementById("tval").textContent = `×${factor.toFixed(2)}`; apply(); };
  for (const w of windows) {
    const box = document.getElementById("win-" + w);
    box.onchange = () => { on[w] = box.checked; apply(); };
  }
  document.getElementById("download").onclick = () => {
    const copy = svg.cloneNode(true);
    copy.querySelectorAll("[style]").forEach((el) => { if (el.style.display === "none") el.remove(); else el.removeAttribute("style"); });
    for (const k of Object.keys(copy.dataset)) delete copy.dataset[k];
    copy.setAttribute("width", Math.round(view.w * zoom()));
    copy.setAttribute("height", Math.round(view.h * zoom()));
    const blob = new Blob([new XMLSerializer().serializeToString(copy)], { type: "image/svg+xml" });
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = "linemorph-view.svg";
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  };
  // For tests and scripts: zoom into a rectangle in photo pixels.
  window.linemorph = { zoomTo(x, y, w, h) { view = { x, y, w, h: w * H / W }; apply(); }, apply };
  // A link can open a view: page.html#view=X,Y,W (photo pixels).
  const m = /view=([-\d.]+),([-\d.]+),([\d.]+)/.exec(location.hash);
  if (m) window.linemorph.zoomTo(+m[1], +m[2], +m[3]); else apply();
})();
