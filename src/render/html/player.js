// linemorph animation player: the SVG's SMIL animations, driven by a clock
// of our own so that speed, scrubbing and the repeat mode can change at will.
// The animations run A → B → A over two legs; the mode decides which part
// of that is shown.
(function () {
  "use strict";
  const svg = document.querySelector("#view svg");
  const leg = parseFloat(svg.dataset.leg || "2");
  svg.pauseAnimations();
  let playing = true, speed = 1, clock = 0, last = performance.now();
  const mode = document.getElementById("repeat");
  const scrub = document.getElementById("scrub");
  // The position in the A → B → A cycle for a clock value.
  function position(t) {
    switch (mode.value) {
      case "once": return Math.min(t, leg);
      // The end of a leg shows B, not the start of the next leg.
      case "loop": return t > 0 && t % leg === 0 ? leg : t % leg;
      default: return t % (2 * leg);
    }
  }
  function show(t) {
    const p = position(t);
    svg.setCurrentTime(p);
    scrub.value = String(p <= leg ? p / leg : 2 - p / leg);
    document.getElementById("time").textContent = `${(p <= leg ? p : 2 * leg - p).toFixed(2)} s of ${leg.toFixed(2)} s`;
  }
  function tick(now) {
    if (playing) { clock += (now - last) / 1000 * speed; show(clock); }
    last = now;
    requestAnimationFrame(tick);
  }
  document.getElementById("play").onclick = (e) => { playing = !playing; e.target.textContent = playing ? "pause" : "play"; };
  scrub.oninput = () => { playing = false; document.getElementById("play").textContent = "play"; clock = parseFloat(scrub.value) * leg; show(clock); };
  document.getElementById("speed").oninput = (e) => { speed = parseFloat(e.target.value); document.getElementById("sval").textContent = `×${speed.toFixed(2)}`; };
  mode.onchange = () => { clock = 0; show(clock); };
  // For tests and scripts: show the frame at t ∈ [0, 1] (A at 0, B at 1).
  window.linemorph = { seek(t) { playing = false; clock = t * leg; show(clock); document.getElementById("play").textContent = "play"; } };
  // A link can open a paused frame: page.html#t=0.5 (0 is A, 1 is B).
  const m = /t=([\d.]+)/.exec(location.hash);
  if (m) window.linemorph.seek(Math.min(1, Math.max(0, +m[1])));
  requestAnimationFrame(tick);
})();
