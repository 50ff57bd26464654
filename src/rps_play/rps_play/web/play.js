// The play page: live state over a WebSocket, touches from buttons and arrow keys, teaching.
"use strict";

const params = new URLSearchParams(location.search);
const TEACH_COUNTDOWN = Number(params.get("countdown") || 5);  // s to get ready for each move
const TEACH_SECONDS = Number(params.get("collect") || 2);  // s of frames kept of each move
const WEBCAM_FPS = 15;
const MOUTHS = { happy: "M11 24 Q20 33 29 24", sad: "M11 30 Q20 21 29 30", neutral: "M12 27 L28 27" };
const $ = (id) => document.getElementById(id);

let ws = null;
let rules = null;
let lastState = null;
let cameraUrl = null;
const held = { left: false, right: false };
const waiters = [];  // [type, resolve]: teaching waits for the server's replies

function connect() {
  ws = new WebSocket(`ws://${location.host}/ws`);
  ws.binaryType = "blob";
  ws.onopen = () => { $("link").textContent = "connected"; $("link").className = "link up"; };
  ws.onclose = () => {
    $("link").textContent = "reconnecting"; $("link").className = "link down";
    held.left = held.right = false;
    setTimeout(connect, 1000);
  };
  ws.onmessage = (event) => {
    if (event.data instanceof Blob) { showCamera(event.data); return; }
    const msg = JSON.parse(event.data);
    for (let i = waiters.length - 1; i >= 0; i--) {
      if (waiters[i][0] === msg.type) { waiters[i][1](msg); waiters.splice(i, 1); }
    }
    if (msg.type === "state") render(msg);
    else if (msg.type === "rules") { rules = msg; if (lastState) renderPathways(lastState); }
    else if (msg.type === "taught") showTaught(msg);
    else if (msg.type === "error") console.warn("play page:", msg.error);
  };
}

function send(message) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(message));
}

function waitFor(type, ms) {
  return new Promise((resolve) => {
    const entry = [type, resolve];
    waiters.push(entry);
    setTimeout(() => { const k = waiters.indexOf(entry); if (k >= 0) { waiters.splice(k, 1); resolve(null); } }, ms);
  });
}

let lastFrameAt = 0;
setInterval(() => {  // a camera unplugged, or a webcam not lent yet: say so over the view
  const quiet = lastFrameAt ? (Date.now() - lastFrameAt) / 1000 : null;
  $("camera-status").textContent = quiet === null ? "waiting for the camera's first frame"
    : quiet > 3 ? `no frames from the camera for ${quiet.toFixed(0)} s` : "";
}, 1000);

function showCamera(blob) {
  lastFrameAt = Date.now();
  const url = URL.createObjectURL(blob);
  $("camera").onload = () => { if (cameraUrl && cameraUrl !== url) URL.revokeObjectURL(cameraUrl); cameraUrl = url; };
  $("camera").src = url;
}

function render(s) {
  lastState = s;
  $("trial-count").textContent = s.trial_count;
  $("error-count").textContent = s.errors;
  $("count").textContent = s.count ? (s.count === "go" ? "GO!" : s.count) : "\u00a0";
  $("robot-move").textContent = s.robot_move || "-";
  const hand = $("robot-hand");
  if (s.robot_move) { hand.src = `/robot_hand/${encodeURIComponent(s.robot_move)}.png`; hand.alt = s.robot_move; hand.hidden = false; }
  else hand.hidden = true;
  $("answer").textContent = s.sentence || "\u00a0";
  $("face").dataset.face = s.face;
  $("mouth").setAttribute("d", MOUTHS[s.face] || MOUTHS.neutral);
  $("tutor-move").textContent = s.tutor_move || "-";
  $("webcam-row").hidden = !s.browser_camera;
  renderPathways(s);
  renderErrors(s.errors_per_minute);
  renderTrials(s.trials);
}

// A cell's shade: blue for a positive value (mean weights, of every network rule), red for a
// negative one (the td rule's values go below 0), deeper as |value| nears the table's largest.
function pathwayColour(value, scale) {
  const shade = Math.round(255 - 200 * Math.min(1, Math.abs(value) / scale));
  return value >= 0 ? `rgb(${shade}, ${shade}, 255)` : `rgb(255, ${shade}, ${shade})`;
}

function renderPathways(s) {
  if (!rules) return;
  const table = $("pathways");
  const scale = Math.max(1e-6, ...s.pathways.flat().map(Math.abs));
  const show = $("show-rules").checked;
  let html = "<tr><th>robot / you</th>" + rules.answers.map((a) => `<th>${a}</th>`).join("") + "</tr>";
  s.pathways.forEach((row, i) => {
    html += `<tr><th>${esc(rules.stimuli[i])}</th>`;
    row.forEach((v, j) => {
      const cls = show && rules.correct[i][j] ? ' class="rule"' : "";
      html += `<td${cls} style="background: ${pathwayColour(v, scale)}">${v.toFixed(3)}</td>`;
    });
    html += "</tr>";
  });
  table.innerHTML = html;
}

function renderErrors(perMinute) {
  const max = Math.max(1, ...perMinute);
  $("errors-per-minute").innerHTML = perMinute
    .map((n, m) => `<div title="minute ${m + 1}: ${n}" style="height: ${(100 * n) / max}%"></div>`).join("");
}

const esc = (text) => String(text).replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);

function renderTrials(trials) {
  const rows = trials.slice().reverse().map((t) => {
    const verdict = t.correct === null ? "" : t.correct ? '<td class="right">right</td>' : '<td class="wrong">wrong</td>';
    return `<tr><td>${t.trial}</td><td>${t.t_go.toFixed(1)}</td><td>${esc(t.robot_move)}</td>`
      + `<td>${esc(t.tutor_move || "-")}</td><td>${esc(t.answer || "-")}</td>${verdict || "<td></td>"}`
      + `<td>${t.feedback.toFixed(2)}</td></tr>`;
  });
  $("trials").querySelector("tbody").innerHTML = rows.join("");
}

// ---- the touch: held down is pressed
function strength() { return Number($("strength").value) / 100; }

function press(arm, down) {
  if (held[arm] === down) return;
  held[arm] = down;
  $(`touch-${arm}`).classList.toggle("held", down);
  send({ type: "touch", arm, down, strength: strength() });
}

for (const arm of ["left", "right"]) {
  const button = $(`touch-${arm}`);
  button.addEventListener("pointerdown", (e) => { e.preventDefault(); press(arm, true); });
  for (const up of ["pointerup", "pointerleave", "pointercancel"]) button.addEventListener(up, () => press(arm, false));
}
document.addEventListener("keydown", (e) => {
  if (e.key === "ArrowLeft") { e.preventDefault(); press("left", true); }
  if (e.key === "ArrowRight") { e.preventDefault(); press("right", true); }
});
document.addEventListener("keyup", (e) => {
  if (e.key === "ArrowLeft") press("left", false);
  if (e.key === "ArrowRight") press("right", false);
});
window.addEventListener("blur", () => { press("left", false); press("right", false); });
$("strength").addEventListener("input", () => { $("strength-value").textContent = strength().toFixed(2); });
$("show-rules").addEventListener("change", () => { if (lastState) renderPathways(lastState); });

// ---- teach me your hand: each move in turn, a countdown, the frames; then the model
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function teach() {
  $("teach").disabled = true;
  $("teach-result").textContent = "";
  for (const [k, label] of rules.teach_classes.entries()) {  // the server's list, in its order
    const what = label === "none" ? "no hand" : label.toUpperCase();
    for (let s = TEACH_COUNTDOWN; s > 0; s--) { $("teach-prompt").textContent = `show ${what} in ${s}`; await sleep(1000); }
    $("teach-prompt").textContent = `hold ${what}`;
    const done = waitFor("collected", (TEACH_SECONDS + 3) * 1000);
    send({ type: "teach", action: "collect", label, seconds: TEACH_SECONDS, first: k === 0 });
    await done;
  }
  $("teach-prompt").textContent = "learning your hand...";
  const taught = waitFor("taught", 60000);
  send({ type: "teach", action: "train" });
  const result = await taught;
  if (!result) showTaught({ error: "no answer from the robot" });
  $("teach").disabled = false;
}

function showTaught(msg) {
  $("teach-prompt").textContent = msg.error ? "could not learn" : (msg.in_use ? "now using your hand" : "learnt (not in use)");
  if (msg.error) { $("teach-result").textContent = msg.error; return; }
  const rows = Object.entries(msg.per_class || {}).map(([c, v]) => `<tr><td>${c}</td><td>${(100 * v).toFixed(0)} %</td></tr>`);
  $("teach-result").innerHTML = `<p>held-out accuracy ${msg.accuracy === null ? "-" : (100 * msg.accuracy).toFixed(0) + " %"}`
    + ` from ${msg.frames} frames, in ${msg.seconds} s</p><table id="teach-accuracy">${rows.join("")}</table>`
    + `<p class="model">${msg.model}</p>`;
}
$("teach").addEventListener("click", teach);

// ---- the laptop's own webcam as the robot's eye
async function startWebcam() {
  try {
    const stream = await navigator.mediaDevices.getUserMedia({ video: { width: 320, height: 240 }, audio: false });
    const video = document.createElement("video");
    video.srcObject = stream; video.muted = true; await video.play();
    const canvas = document.createElement("canvas");
    canvas.width = 320; canvas.height = 240;
    const ctx = canvas.getContext("2d");
    $("webcam-status").textContent = "your webcam is the robot's eye";
    setInterval(() => {
      if (!ws || ws.readyState !== WebSocket.OPEN || ws.bufferedAmount > 500000) return;
      ctx.drawImage(video, 0, 0, 320, 240);
      canvas.toBlob((blob) => { if (blob) ws.send(blob); }, "image/jpeg", 0.8);
    }, 1000 / WEBCAM_FPS);
    $("webcam").disabled = true;
  } catch (err) {
    $("webcam-status").textContent = `no webcam: ${err.message}`;
  }
}
$("webcam").addEventListener("click", startWebcam);
if (params.get("webcam") === "1") startWebcam();

connect();
