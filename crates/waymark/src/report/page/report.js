// The report's animation: one frame of the run drawn on a canvas, chosen by the slider, the
// play button or the URL (report.html#t=12.3). The frame shown is the one nearest the time
// asked for; #state holds its figures, as data attributes and as text.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("waymark-data").textContent);
  const anim = data.animation;
  if (!anim || anim.frames.length === 0) return;
  const frames = anim.frames;
  const scene = anim.scene;
  const canvas = document.getElementById("scene");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("time");
  const label = document.getElementById("time-label");
  const state = document.getElementById("state");
  const play = document.getElementById("play");
  slider.max = String(frames.length - 1);
  const rad = (d) => (d * Math.PI) / 180;

  // World to canvas: every drawn thing fits, one metre the same length across as up.
  const xs = [], ys = [];
  const add = (p) => { if (p[0] !== null && p[1] !== null) { xs.push(p[0]); ys.push(p[1]); } };
  scene.route.forEach(add);
  scene.obstacles.forEach((o) => o.forEach(add));
  scene.magnets.forEach((m) => add([m.x_m, m.y_m]));
  frames.forEach((f) => add(f.truth));
  const pad = 0.5;
  const x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad;
  const y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const scale = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
  const ox = (canvas.width - scale * (x1 - x0)) / 2, oy = (canvas.height - scale * (y1 - y0)) / 2;
  const px = (x, y) => [ox + (x - x0) * scale, canvas.height - oy - (y - y0) * scale];

  function path(points, close) {
    ctx.beginPath();
    points.forEach((p, k) => { const [u, v] = px(p[0], p[1]); if (k === 0) ctx.moveTo(u, v); else ctx.lineTo(u, v); });
    if (close) ctx.closePath();
  }

  function arrow(x, y, angleDeg, length, colour, dashed) {
    const a = rad(angleDeg);
    ctx.strokeStyle = colour; ctx.lineWidth = 2.5; ctx.setLineDash(dashed ? [6, 4] : []);
    path([[x, y], [x + length * Math.cos(a), y + length * Math.sin(a)]]);
    ctx.stroke(); ctx.setLineDash([]);
  }

  function drawGrid(f) {
    let highest = 1;
    for (let k = 2; k < f.grid.length; k += 3) highest = Math.max(highest, f.grid[k]);
    const c = scene.cell_m;
    for (let k = 0; k + 2 < f.grid.length; k += 3) {
      const [u, v] = px(f.grid[k] * c, (f.grid[k + 1] + 1) * c);
      ctx.fillStyle = "rgba(204,121,167," + (0.15 + 0.75 * f.grid[k + 2] / highest).toFixed(3) + ")";
      ctx.fillRect(u, v, c * scale, c * scale);
    }
  }

  function drawSonars(f) {
    const [x, y, h] = f.truth;
    const half = rad(scene.beam_width_deg) / 2;
    f.ranges_m.forEach((r, k) => {
      if (r === null || k >= scene.sonar_angles_deg.length) return;
      const a = rad(h + scene.sonar_angles_deg[k]);
      const ax = x + scene.sonar_mount_radius_m * Math.cos(a), ay = y + scene.sonar_mount_radius_m * Math.sin(a);
      const reach = r === "inf" ? scene.max_range_m : r === "-inf" ? scene.min_range_m : Math.min(r, scene.max_range_m);
      const [u, v] = px(ax, ay);
      ctx.beginPath(); ctx.moveTo(u, v);
      ctx.arc(u, v, reach * scale, -(a + half), -(a - half), false); ctx.closePath();
      if (r === "-inf") { ctx.fillStyle = "rgba(170,0,0,0.45)"; ctx.fill(); }
      else if (r === "inf") { ctx.strokeStyle = "rgba(86,180,233,0.2)"; ctx.lineWidth = 1; ctx.stroke(); }
      else { ctx.fillStyle = "rgba(86,180,233,0.22)"; ctx.fill(); ctx.strokeStyle = "rgba(0,114,178,0.6)"; ctx.lineWidth = 1; ctx.stroke(); }
    });
  }

  function drawRobot(pose, colour, dashed) {
    const [x, y, h] = pose;
    const [u, v] = px(x, y);
    ctx.strokeStyle = colour; ctx.lineWidth = 2; ctx.setLineDash(dashed ? [5, 4] : []);
    ctx.beginPath(); ctx.arc(u, v, scene.robot_radius_m * scale, 0, 2 * Math.PI); ctx.stroke();
    path([[x, y], [x + scene.robot_radius_m * Math.cos(rad(h)), y + scene.robot_radius_m * Math.sin(rad(h))]]);
    ctx.stroke(); ctx.setLineDash([]);
  }

  function draw(index) {
    const f = frames[index];
    const t = f.t_us / 1e6;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    drawGrid(f);
    ctx.fillStyle = "rgba(120,120,120,0.55)";
    scene.obstacles.forEach((o) => { path(o, true); ctx.fill(); });
    ctx.strokeStyle = "#000"; ctx.lineWidth = 2; path(scene.route); ctx.stroke();
    const fixed = new Set(data.crossings.filter((c) => c.accepted && c.t_s <= t + 1e-9).map((c) => c.magnet));
    scene.magnets.forEach((m) => {
      const [u, v] = px(m.x_m, m.y_m);
      ctx.fillStyle = "#e69f00"; ctx.beginPath(); ctx.arc(u, v, 5, 0, 2 * Math.PI); ctx.fill();
      if (fixed.has(m.name)) { ctx.strokeStyle = "#009e73"; ctx.lineWidth = 3; ctx.beginPath(); ctx.arc(u, v, 9, 0, 2 * Math.PI); ctx.stroke(); }
      ctx.fillStyle = "#000"; ctx.font = "13px sans-serif"; ctx.fillText(m.name, u + 8, v - 8);
    });
    const upto = frames.slice(0, index + 1);
    ctx.strokeStyle = "#0072b2"; ctx.lineWidth = 2; path(upto.map((g) => g.truth)); ctx.stroke();
    ctx.strokeStyle = "#d55e00"; ctx.setLineDash([6, 4]); path(upto.map((g) => g.estimate)); ctx.stroke(); ctx.setLineDash([]);
    drawSonars(f);
    drawRobot(f.truth, "#0072b2", false);
    drawRobot(f.estimate, "#d55e00", true);
    if (f.target_deg !== null) arrow(f.truth[0], f.truth[1], f.target_deg, 0.8, "#cc79a7", true);
    if (f.chosen_deg !== null) arrow(f.truth[0], f.truth[1], f.chosen_deg, 0.8, "#0072b2", false);
    show(f);
  }

  function show(f) {
    const t = (f.t_us / 1e6).toFixed(3);
    const fields = {
      t: t, mode: f.mode,
      "truth-x": f.truth[0], "truth-y": f.truth[1], "truth-heading": f.truth[2],
      "est-x": f.estimate[0], "est-y": f.estimate[1], "est-heading": f.estimate[2],
      chosen: f.chosen_deg === null ? "" : f.chosen_deg, target: f.target_deg === null ? "" : f.target_deg,
      "grid-cells": f.grid.length / 3,
      ranges: f.ranges_m.map((r) => (r === null ? "-" : r)).join(" "),
    };
    for (const [k, v] of Object.entries(fields)) state.setAttribute("data-" + k, String(v));
    state.textContent =
      "t " + t + " s   mode " + f.mode + "\n" +
      "truth     x " + f.truth[0] + " m  y " + f.truth[1] + " m  heading " + f.truth[2] + "°\n" +
      "estimate  x " + f.estimate[0] + " m  y " + f.estimate[1] + " m  heading " + f.estimate[2] + "°\n" +
      "VFH+      target " + (f.target_deg ?? "-") + "°  chosen " + (f.chosen_deg ?? "-") + "°  grid cells " + f.grid.length / 3 + "\n" +
      "sonars    " + fields.ranges;
    label.textContent = t + " s";
  }

  // The frame nearest t seconds (the earlier of two as near).
  function nearest(t) {
    const us = t * 1e6;
    let lo = 0, hi = frames.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (frames[mid].t_us <= us) lo = mid; else hi = mid - 1; }
    if (lo + 1 < frames.length && frames[lo + 1].t_us - us < us - frames[lo].t_us) return lo + 1;
    return lo;
  }

  function fromHash() {
    const m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(location.hash);
    const t = m ? parseFloat(m[1]) : NaN;
    return Number.isFinite(t) ? nearest(t) : 0;
  }

  let timer = null;
  function goTo(index) { slider.value = String(index); draw(index); }
  slider.addEventListener("input", () => draw(Number(slider.value)));
  window.addEventListener("hashchange", () => goTo(fromHash()));
  play.addEventListener("click", () => {
    if (timer !== null) { clearInterval(timer); timer = null; play.textContent = "play"; return; }
    play.textContent = "pause";
    timer = setInterval(() => {
      const next = Number(slider.value) + 1;
      if (next >= frames.length) { clearInterval(timer); timer = null; play.textContent = "play"; return; }
      goTo(next);
    }, anim.frame_period_s * 1000);
  });
  goTo(fromHash());
})();
