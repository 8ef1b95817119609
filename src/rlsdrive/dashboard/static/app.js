// The dashboard page: draws what the WebSocket sends, sends the operator's commands and a heartbeat.
"use strict";

const HEARTBEAT_MS = 200; // well within the server's 1 s window
const $ = (id) => document.getElementById(id);
const state = { references: [], measured: [], trueTrack: [], live: [], liveTrue: [], running: false, halted: null };
let socket = null;

function fixed(value, digits) { return value === null || value === undefined ? "–" : value.toFixed(digits); }
function degrees(rad) { return rad * 180 / Math.PI; }

function send(message) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
}

function say(text, refused) {
  const line = $("message");
  line.textContent = text;
  line.className = refused ? "refused" : "";
}

function fill(select, values) {
  const chosen = select.value;
  select.replaceChildren(...values.map((v) => new Option(v, v)));
  if (values.includes(chosen)) select.value = chosen;
}

function showState(s) {
  $("target").textContent = s.target;
  fill($("method"), s.methods);
  fill($("floor"), s.floors);
  state.running = s.running;
  state.halted = s.halted;
  const status = $("status");
  status.textContent = s.halted ? `HALTED: ${s.halted}` : s.running ? `running (run ${s.run})` : "ready";
  status.className = s.halted ? "status halted" : "status";
  $("start").disabled = s.running || Boolean(s.halted);
  $("rearm").disabled = !s.halted || s.running;
}

function showPose(p) {
  $("t").textContent = fixed(p.t, 2);
  for (const [prefix, pose] of [["m", p.measured], ["t", p.true]]) {
    $(prefix + "x").textContent = pose ? fixed(pose.x, 3) : "–";
    $(prefix + "y").textContent = pose ? fixed(pose.y, 3) : "–";
    $(prefix + "h").textContent = pose ? fixed(degrees(pose.theta), 2) : "–";
  }
  if (p.measured) state.live.push(p.measured);
  if (p.true) state.liveTrue.push(p.true);
  draw();
}

function showWaypoint(w) {
  const line = w.line;
  state.measured.push(line.measured);
  if (line.true) state.trueTrack.push(line.true);
  if (line.index >= 1) {
    const row = document.createElement("tr");
    const e = w.errors;
    row.innerHTML = `<td>${line.index}</td><td>${fixed(e.measured_position_m, 3)}</td>` +
      `<td>${fixed(e.true_position_m, 3)}</td><td>${fixed(degrees(e.measured_heading_rad), 2)}</td>`;
    $("errors").tBodies[0].append(row);
  }
  draw();
}

function showSegment(s) {
  const p = s.line.estimate;
  if (p) for (const name of ["alpha", "beta", "gamma", "psi"]) $(name).textContent = p[name].toFixed(4);
}

function showEnd(e) {
  $("result").hidden = false;
  const m = e.metrics;
  $("metrics").textContent = m
    ? `mean position error ${m.measured.mean_position_error_m.toFixed(4)} m measured` +
      (m.true ? `, ${m.true.mean_position_error_m.toFixed(4)} m true` : "") +
      `; mean heading error ${m.measured.mean_orientation_error_deg.toFixed(2)} deg; ` +
      `motor energy ${m.measured.motor_energy_j.toFixed(1)} J`
    : `the run ended: ${e.reason}`;
  $("files").replaceChildren(...e.files.map((href) => {
    const item = document.createElement("li");
    const link = document.createElement("a");
    link.href = href;
    link.textContent = href.split("/").pop();
    link.setAttribute("download", "");
    item.append(link);
    return item;
  }));
  say(`run ${e.run} ended: ${e.reason}`, e.reason !== "completed");
}

function startRun(header) {
  Object.assign(state, { references: header.references, measured: [], trueTrack: [], live: [], liveTrue: [] });
  $("errors").tBodies[0].replaceChildren();
  for (const name of ["alpha", "beta", "gamma", "psi"]) $(name).textContent = "–";
  $("result").hidden = true;
  say(`run of ${header.line.method} on ${header.line.surface}, seed ${header.line.seed}`, false);
  draw();
}

const HANDLERS = {
  state: showState,
  header: startRun,
  pose: showPose,
  waypoint: showWaypoint,
  segment: showSegment,
  end: showEnd,
  refused: (r) => say(`refused: ${r.reason}`, true),
};

function draw() {
  const canvas = $("map");
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  const all = [...state.references, ...state.measured, ...state.live];
  if (!all.length) return;
  const xs = all.map((p) => p.x), ys = all.map((p) => p.y);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const span = Math.max(x1 - x0, y1 - y0, 0.5) * 1.15;
  const scale = canvas.width / span;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const at = (p) => [canvas.width / 2 + (p.x - cx) * scale, canvas.height / 2 - (p.y - cy) * scale];
  const polyline = (points, color, width, dots) => {
    g.strokeStyle = color; g.fillStyle = color; g.lineWidth = width;
    g.beginPath();
    points.forEach((p, i) => { const [u, v] = at(p); if (i) g.lineTo(u, v); else g.moveTo(u, v); });
    g.stroke();
    if (dots) for (const p of points) { const [u, v] = at(p); g.fillRect(u - 2, v - 2, 4, 4); }
  };
  polyline(state.references, "#999", 1.5, true);
  polyline(state.liveTrue, "rgba(214,39,40,0.6)", 1, false);
  polyline(state.live, "rgba(31,119,180,0.5)", 1, false);
  polyline(state.measured, "#1f77b4", 2, true);
  const robot = state.live[state.live.length - 1] || state.measured[state.measured.length - 1];
  if (robot) {
    const [u, v] = at(robot);
    g.fillStyle = "#1f77b4";
    g.beginPath(); g.arc(u, v, 7, 0, 2 * Math.PI); g.fill();
    g.strokeStyle = "#000"; g.lineWidth = 2; g.beginPath(); g.moveTo(u, v);
    g.lineTo(u + 16 * Math.cos(robot.theta), v - 16 * Math.sin(robot.theta)); g.stroke();
  }
}

function connect() {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  socket = new WebSocket(`${scheme}://${location.host}/ws`);
  socket.onopen = () => $("status").textContent = "connected";
  socket.onmessage = (event) => {
    const message = JSON.parse(event.data);
    const handler = HANDLERS[message.type];
    if (handler) handler(message);
  };
  socket.onclose = () => {
    $("status").textContent = "disconnected: reload the page";
    $("status").className = "status halted";
    $("start").disabled = true;
  };
}

$("start").onclick = () => send({
  type: "start",
  method: $("method").value,
  floor: $("floor").value,
  path: $("path").value,
  seed: Number($("seed").value),
});
$("stop").onclick = () => send({ type: "stop" });
$("rearm").onclick = () => send({ type: "rearm" });
$("upload").onchange = async () => {
  const file = $("upload").files[0];
  if (!file) return;
  const reply = await fetch(`/api/path?name=${encodeURIComponent(file.name)}`, { method: "POST", body: file });
  const answer = await reply.json();
  if (!reply.ok) { say(`refused: ${answer.error}`, true); return; }
  const option = new Option(`${answer.name} (${answer.waypoints} waypoints)`, answer.key);
  $("path").append(option);
  $("path").value = answer.key;
  say(`uploaded ${answer.name}: ${answer.waypoints} waypoints`, false);
};

connect();
setInterval(() => send({ type: "heartbeat" }), HEARTBEAT_MS);
