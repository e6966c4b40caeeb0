#pragma once

// The page `ralc view` serves: one self-contained HTML file (no external script or font: it works offline
// and in headless Chromium). It follows /events (Server-Sent Events, a JSON snapshot per change; polling
// /state when EventSource is missing; one /state with ?once) and draws the map, regions by phase, the pose graph (keyframes, loop
// closures, anchors), the robot and its path, the frontier cells and the frontier target, the ALC target,
// the PGS hull tour, the navigation goal, and a panel with the planner state.

namespace ralc::cli {

inline constexpr const char* kViewPage = R"ralcpage(<!doctype html>
<html><head><meta charset="utf-8"><title>ralc view</title>
<style>
body{margin:0;font:13px/1.35 sans-serif;background:#1e1e1e;color:#ddd;display:flex}
#c{background:#3a3a3a;display:block}
#panel{padding:10px 14px;width:300px}
h1{font-size:16px;margin:4px 0 10px}
table{border-collapse:collapse}td{padding:1px 6px 1px 0;vertical-align:top}td.k{color:#999}
.sw{display:inline-block;width:11px;height:11px;margin-right:5px;vertical-align:-1px}
#legend div{margin:2px 0}
</style></head><body>
<canvas id="c" width="960" height="760"></canvas>
<div id="panel"><h1>ralc view</h1><table id="info"><tr><td>waiting for data&hellip;</td></tr></table>
<h1>legend</h1><div id="legend"></div></div>
<script>
"use strict";
const COLORS = {discovery:"#2f80ff", refinement:"#ff9800", completed:"#00c853", path:"#00e5ff", node:"#e040fb",
  anchor:"#ffd600", loop:"#ff1744", robot:"#ff3d00", frontier:"#18ffff", alc:"#ff40ff", pgs:"#ffab40", goal:"#ffff00",
  frontier_cell:"#c6ff00"};
const LEGEND = [["region: discovery","discovery"],["region: refinement","refinement"],["region: completed","completed"],
  ["frontier cells (free next to unknown)","frontier_cell"],["path","path"],["keyframe","node"],["anchor","anchor"],
  ["loop closure","loop"],["robot","robot"],
  ["frontier target","frontier"],["ALC target","alc"],["PGS hull tour","pgs"],["navigation goal","goal"]];
document.getElementById("legend").innerHTML = LEGEND.map(([t,k]) =>
  `<div><span class="sw" style="background:${COLORS[k]}"></span>${t}</div>`).join("");
let state = null, map = null, mapImage = null;
function onSnapshot(s) {
  if (s.topics["mapping/global_map"]) { map = s.topics["mapping/global_map"]; mapImage = null; }
  state = s; draw();
}
function connect() {
  // ?once: one snapshot and no stream (screenshots, e.g. headless Chromium, which waits for open requests).
  if (new URLSearchParams(location.search).has("once")) {
    fetch("/state").then(r => r.json()).then(onSnapshot);
  } else if (window.EventSource) {
    const es = new EventSource("/events");
    es.onmessage = e => onSnapshot(JSON.parse(e.data));
  } else {
    setInterval(() => fetch("/state").then(r => r.json()).then(onSnapshot), 500);
  }
}
function buildMapImage() {
  const w = map.width, h = map.height, off = document.createElement("canvas");
  off.width = w; off.height = h;
  const ctx = off.getContext("2d"), img = ctx.createImageData(w, h), d = map.data;
  for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) {
    const v = d[r * w + c], i = ((h - 1 - r) * w + c) * 4;
    const g = v < 0 ? 128 : (v >= 65 ? 0 : (v <= 20 ? 250 : 190));
    img.data[i] = img.data[i + 1] = img.data[i + 2] = g; img.data[i + 3] = 255;
    // A frontier cell: free with an unknown 4-neighbour (the raw definition; the frontier planner also
    // drops enclosed pockets and clusters under its minimum size, and draws its chosen target).
    if (v >= 0 && v <= 20 && ((c > 0 && d[r * w + c - 1] < 0) || (c + 1 < w && d[r * w + c + 1] < 0) ||
        (r > 0 && d[(r - 1) * w + c] < 0) || (r + 1 < h && d[(r + 1) * w + c] < 0))) {
      img.data[i] = 0xc6; img.data[i + 1] = 0xff; img.data[i + 2] = 0x00;
    }
  }
  ctx.putImageData(img, 0, 0); mapImage = off;
}
function draw() {
  const cv = document.getElementById("c"), ctx = cv.getContext("2d");
  ctx.fillStyle = "#3a3a3a"; ctx.fillRect(0, 0, cv.width, cv.height);
  info();
  if (!map || !map.width) return;
  if (!mapImage) buildMapImage();
  const res = map.resolution_m, ox = map.origin.x, oy = map.origin.y, W = map.width * res, H = map.height * res;
  const scale = Math.min(cv.width / W, cv.height / H) * 0.98;
  const x0 = (cv.width - W * scale) / 2, y0 = (cv.height - H * scale) / 2;
  const X = x => x0 + (x - ox) * scale, Y = y => y0 + (oy + H - y) * scale;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(mapImage, X(ox), Y(oy + H), W * scale, H * scale);
  const t = state.topics;
  const regions = (t["exploration/regions"] || {}).regions || [];
  for (const r of regions) {
    const ph = r.phase.replace("REGION_", "").toLowerCase(), b = r.bounds;
    ctx.fillStyle = COLORS[ph] + "30"; ctx.strokeStyle = COLORS[ph]; ctx.lineWidth = 2;
    ctx.fillRect(X(b.min_x), Y(b.max_y), (b.max_x - b.min_x) * scale, (b.max_y - b.min_y) * scale);
    ctx.strokeRect(X(b.min_x), Y(b.max_y), (b.max_x - b.min_x) * scale, (b.max_y - b.min_y) * scale);
    ctx.fillStyle = COLORS[ph]; ctx.font = "bold 13px sans-serif"; ctx.fillText("R" + r.id, X(b.min_x) + 4, Y(b.max_y) + 15);
  }
  const path = state.path || [];
  if (path.length > 1) {
    ctx.strokeStyle = COLORS.path; ctx.lineWidth = 1.5; ctx.beginPath();
    path.forEach(([x, y], i) => i ? ctx.lineTo(X(x), Y(y)) : ctx.moveTo(X(x), Y(y))); ctx.stroke();
  }
  const graph = t["slam/pose_graph"];
  if (graph && Array.isArray(graph.nodes)) {
    const at = new Map(graph.nodes.map(n => [n.id, n.T_map_base]));
    ctx.strokeStyle = COLORS.loop; ctx.lineWidth = 1.2;
    for (const e of graph.edges || []) {
      if (e.kind !== "EDGE_LOOP_CLOSURE") continue;
      const a = at.get(e.from_id), b = at.get(e.to_id);
      if (!a || !b) continue;
      ctx.beginPath(); ctx.moveTo(X(a.x), Y(a.y)); ctx.lineTo(X(b.x), Y(b.y)); ctx.stroke();
    }
    for (const n of graph.nodes) {
      ctx.fillStyle = n.is_anchor ? COLORS.anchor : COLORS.node;
      const s = n.is_anchor ? 4 : 2;
      ctx.fillRect(X(n.T_map_base.x) - s, Y(n.T_map_base.y) - s, 2 * s, 2 * s);
    }
  }
  const pgs = t["exploration/proposals/pgs"];
  if (pgs && pgs.valid && Array.isArray(pgs.waypoints) && pgs.waypoints.length) {
    ctx.strokeStyle = COLORS.pgs; ctx.lineWidth = 2; ctx.setLineDash([6, 4]); ctx.beginPath();
    ctx.moveTo(X(pgs.target.x), Y(pgs.target.y));
    for (const w of pgs.waypoints) ctx.lineTo(X(w.x), Y(w.y));
    ctx.stroke(); ctx.setLineDash([]);
  }
  const mark = (p, color, r) => { if (!p) return; ctx.strokeStyle = color; ctx.lineWidth = 2.5;
    ctx.beginPath(); ctx.arc(X(p.x), Y(p.y), r, 0, 2 * Math.PI); ctx.stroke(); };
  const fr = t["exploration/proposals/frontier"];
  if (fr && fr.valid) { mark(fr.target, COLORS.frontier, 6); mark(fr.place, COLORS.frontier, 3); }
  const alc = t["exploration/proposals/alc"];
  if (alc && alc.valid) mark(alc.target, COLORS.alc, 8);
  const goal = t["exploration/goal"];
  if (goal && goal.target && !goal.cancel) mark(goal.target, COLORS.goal, 10);
  if (state.robot) {
    const r = state.robot, L = Math.max(8, 0.3 * scale);
    ctx.fillStyle = COLORS.robot; ctx.beginPath();
    ctx.moveTo(X(r.x) + L * Math.cos(r.yaw), Y(r.y) - L * Math.sin(r.yaw));
    ctx.lineTo(X(r.x) + 0.6 * L * Math.cos(r.yaw + 2.5), Y(r.y) - 0.6 * L * Math.sin(r.yaw + 2.5));
    ctx.lineTo(X(r.x) + 0.6 * L * Math.cos(r.yaw - 2.5), Y(r.y) - 0.6 * L * Math.sin(r.yaw - 2.5));
    ctx.closePath(); ctx.fill();
  }
}
function info() {
  const t = state.topics, s = t["exploration/state"] || {}, g = t["slam/pose_graph"] || {}, st = g.stats || {};
  const nav = t["navigation/status"] || {}, regs = t["exploration/regions"] || {};
  const fmt = (v, d) => typeof v === "number" ? v.toFixed(d) : (v === undefined ? "&ndash;" : v);
  const rows = [["phase", (s.phase || "").replace("EXPLORATION_", "").toLowerCase()],
    ["planner", (s.active_planner || "").replace("PLANNER_", "").toLowerCase()],
    ["region", s.active_region_id], ["regions completed", s.completed_regions],
    ["explored", fmt(s.explored_area_m2, 1) + " m&sup2;"], ["sim time", fmt(s.elapsed_s, 0) + " s"],
    ["distance", fmt(s.distance_travelled_m, 1) + " m"], ["keyframes", st.node_count],
    ["loop closures", st.loop_closure_count], ["marginalized", st.marginalized_count],
    ["PGO mean", fmt(st.mean_optimization_ms, 2) + " ms"],
    ["navigation", (nav.state || "").replace("NAV_", "").toLowerCase()],
    ["control", nav.estop ? "<b style=\"color:#c00\">E-STOP</b>" :
      (s.control || "CONTROL_MODE_AUTO").replace("CONTROL_MODE_", "").toLowerCase()],
    ["regions", (regs.regions || []).length], ["message", s.message || ""]];
  document.getElementById("info").innerHTML = rows.map(([k, v]) =>
    `<tr><td class="k">${k}</td><td>${v === undefined ? "&ndash;" : v}</td></tr>`).join("");
}
connect();
</script></body></html>
)ralcpage";

}  // namespace ralc::cli
