// The Tentacle dashboard: one WebSocket to tentacle-web (the Foxglove protocol), subscribed to
// the JSON channel tentacle/web/dashboard, whose frames (25 per second, decimated by the server:
// docs/web.md) feed the plots (uPlot), the tentacle's shape, the tactors, the calibration and the
// health table. Read-only: the page sends subscribe messages, and with a recording the playback
// controls (POST /api/playback); nothing it sends can command the tentacle.
"use strict";

const WINDOW_S = 10;  // seconds of signal on every plot
const DASHBOARD_TOPIC = "tentacle/web/dashboard";
const COLORS = ["#58a6ff", "#f0883e", "#3fb950", "#d2a8ff", "#ff7b72", "#e3b341"];

// What the page has received: read by the browser test (tests/integration/web).
const stats = {
  frames: 0, firstFrameAt: 0, lastFrameAt: 0, connected: false, mode: "",
  points: {},    // plot id -> points received
  series: {},    // series name -> points received
  renders: 0,    // redraws of the page with new data
  health: {},    // process -> state
  goneShownAt: {},  // process -> Date.now() when its row was first drawn GONE
  contacts: 0, errors: [],
  frameMs: 0,    // time a redraw takes, ms (moving average; uPlot's own drawing follows)
};
window.tentacle = stats;

// ---------------------------------------------------------------------------------------------
// A plot of several series over the last WINDOW_S seconds. The series come at their own times
// (min/max points of the server's buckets); rows hold the union of their times, sorted, with
// null where a series has no point, and lines span the gaps.
class Plot {
  constructor(parent, id, title, defs, axes) {
    this.id = id;
    this.defs = defs;  // [{key, label, color, scale, width, dash}]
    this.xs = [];
    this.ys = defs.map(() => []);
    this.markers = [];  // contact times
    stats.points[id] = 0;
    const panel = document.createElement("div");
    panel.className = "panel";
    panel.dataset.plot = id;
    const h = document.createElement("h2");
    h.textContent = title;
    panel.appendChild(h);
    parent.appendChild(panel);
    const self = this;
    const scales = { x: { time: true } };
    const axisList = [{ stroke: "#8b96a3", grid: { stroke: "#2a313b" }, ticks: { stroke: "#2a313b" } }];
    for (const a of axes) {
      scales[a.scale] = a.range ? { range: a.range } : { auto: true };
      axisList.push({
        scale: a.scale, label: a.label, side: a.side || 3, stroke: "#8b96a3", size: 56,
        grid: { show: a.side !== 1, stroke: "#2a313b" }, ticks: { stroke: "#2a313b" },
      });
    }
    this.u = new uPlot({
      width: Math.max(300, panel.clientWidth - 16), height: 150,
      scales, axes: axisList, legend: { live: false },
      cursor: { show: false },
      series: [{}].concat(defs.map((d) => ({
        label: d.label, stroke: d.color, width: d.width || 1.25, scale: d.scale,
        spanGaps: true, points: { show: false }, dash: d.dash,
      }))),
      hooks: {
        draw: [(u) => {
          const ctx = u.ctx;
          if (self.level && self.level.value !== null) {
            const y = u.valToPos(self.level.value, axes[0].scale, true);
            ctx.save();
            ctx.strokeStyle = self.level.color;
            ctx.lineWidth = 1.5 * devicePixelRatio;
            ctx.setLineDash([6, 4]);
            ctx.beginPath();
            ctx.moveTo(u.bbox.left, y);
            ctx.lineTo(u.bbox.left + u.bbox.width, y);
            ctx.stroke();
            ctx.restore();
          }
          if (!self.markers.length) return;
          ctx.save();
          ctx.strokeStyle = "#ff7b72";
          ctx.lineWidth = 2 * devicePixelRatio;
          ctx.setLineDash([6, 4]);
          for (const t of self.markers) {
            const x = u.valToPos(t, "x", true);
            if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
            ctx.beginPath();
            ctx.moveTo(x, u.bbox.top);
            ctx.lineTo(x, u.bbox.top + u.bbox.height);
            ctx.stroke();
          }
          ctx.restore();
        }],
      },
    }, [[], ...defs.map(() => [])], panel);
    new ResizeObserver(() => this.u.setSize({ width: Math.max(300, panel.clientWidth - 16), height: 150 }))
      .observe(panel);
  }

  // Inserts (t, v) of series k, keeping the rows sorted by time.
  insert(k, t, v) {
    const xs = this.xs;
    let i = xs.length - 1;
    while (i >= 0 && xs[i] > t) i--;
    if (i >= 0 && xs[i] === t) { this.ys[k][i] = v; return; }
    xs.splice(i + 1, 0, t);
    this.ys.forEach((y, j) => y.splice(i + 1, 0, j === k ? v : null));
  }

  add(series) {
    let added = 0;
    this.defs.forEach((d, k) => {
      const s = series[d.key];
      if (!s) return;
      for (let i = 0; i < s.t.length; i++) this.insert(k, s.t[i], s.v[i]);
      added += s.t.length;
      stats.series[d.key] = (stats.series[d.key] || 0) + s.t.length;
    });
    stats.points[this.id] += added;
  }

  mark(t) { this.markers.push(t); }

  redraw(now) {
    const from = now - WINDOW_S;
    let cut = 0;
    while (cut < this.xs.length && this.xs[cut] < from) cut++;
    if (cut) { this.xs.splice(0, cut); this.ys.forEach((y) => y.splice(0, cut)); }
    this.markers = this.markers.filter((t) => t >= from);
    this.u.batch(() => {
      this.u.setData([this.xs, ...this.ys], false);
      this.u.setScale("x", { min: from, max: now });
    });
  }

  clear() {
    this.xs = [];
    this.ys = this.defs.map(() => []);
    this.markers = [];
  }
}

// ---------------------------------------------------------------------------------------------
const plots = {};
let emgChannels = 0;
const motorIds = new Set();

// Per channel one plot: the raw signal (left axis) and its envelope (right axis).
function ensureEmgPlots(channels) {
  const parent = document.getElementById("emg-plots");
  for (; emgChannels < channels; emgChannels++) {
    const c = emgChannels;
    plots["emg" + c] = new Plot(parent, "emg" + c, `EMG channel ${c}: raw signal and envelope`,
      [{ key: `emg.raw.${c}`, label: "raw", color: COLORS[c % COLORS.length], scale: "raw" },
       { key: `emg.envelope.${c}`, label: "envelope", color: "#3fb950", scale: "env", width: 2 }],
      [{ scale: "raw", label: "raw, ADC counts" }, { scale: "env", label: "envelope", side: 1 }]);
  }
}

function ensureControlPlots() {
  if (plots.activation) return;
  const parent = document.getElementById("control-plots");
  const defs = [];
  for (let c = 0; c < Math.max(1, emgChannels); c++) {
    defs.push({ key: `activation.${c}`, label: `activation ${c}`, color: COLORS[c % COLORS.length], scale: "a", width: 1.5 });
  }
  defs.push({ key: "intention", label: "intention", color: "#3fb950", scale: "a", width: 1 });
  plots.activation = new Plot(parent, "activation", "Activation, threshold (dashed) and intention", defs,
    [{ scale: "a", label: "activation", range: [0, 1.05] }]);
  plots.activation.level = { color: "#e3b341", value: null };  // the threshold in use
  plots.velocity = new Plot(parent, "velocity", "Velocity command",
    [{ key: "velocity", label: "velocity", color: "#d2a8ff", scale: "v", width: 1.5 }],
    [{ scale: "v", label: "rad/s" }]);
}

// Per servo its current, and for the servos the detector watches its slope and threshold.
function ensureMotorPlot(id, watched) {
  if (motorIds.has(id)) return;
  motorIds.add(id);
  const parent = document.getElementById("motor-plots");
  const current = { key: `motor.${id}.current`, label: "current", color: "#58a6ff", scale: "mA", width: 1.5 };
  if (!watched) {
    plots["motor" + id] = new Plot(parent, "motor" + id,
      `Servo ${id}: current (not watched by the contact detector)`, [current],
      [{ scale: "mA", label: "mA" }]);
    return;
  }
  plots["motor" + id] = new Plot(parent, "motor" + id,
    `Servo ${id}: current, the detector's slope and threshold (right), contacts`,
    [current,
     { key: `motor.${id}.slope`, label: "slope", color: "#f0883e", scale: "s", width: 1.25 },
     { key: `motor.${id}.threshold`, label: "threshold μ+kσ", color: "#ff7b72", scale: "s", dash: [5, 5] }],
    [{ scale: "mA", label: "mA" }, { scale: "s", label: "mA/s", side: 1 }]);
}

// ---------------------------------------------------------------------------------------------
let lastShape = "";

function drawShape(shape) {
  const key = `${shape.rotation_deg}|${shape.at_max_coiling}`;
  if (key === lastShape) return;
  lastShape = key;
  const canvas = document.getElementById("shape");
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const xs = shape.x_mm || [], ys = shape.y_mm || [];
  if (xs.length < 2) return;
  // The straight tentacle's length fixes the scale, so the drawing does not jump as it coils.
  let length = 0;
  for (let i = 1; i < xs.length; i++) length += Math.hypot(xs[i] - xs[i - 1], ys[i] - ys[i - 1]);
  const scale = (canvas.width - 40) / Math.max(length, 1);
  const ox = 20, oy = canvas.height / 2;
  ctx.lineCap = "round";
  ctx.strokeStyle = shape.at_max_coiling ? "#ff7b72" : "#58a6ff";
  ctx.lineWidth = 6;
  ctx.beginPath();
  for (let i = 0; i < xs.length; i++) {
    const x = ox + xs[i] * scale, y = oy - ys[i] * scale;
    if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  }
  ctx.stroke();
  ctx.fillStyle = "#8b96a3";
  ctx.fillRect(ox - 12, oy - 14, 12, 28);  // the base
  const tx = ox + xs[xs.length - 1] * scale, ty = oy - ys[ys.length - 1] * scale;
  ctx.fillStyle = "#e3b341";
  ctx.beginPath();
  ctx.arc(tx, ty, 4, 0, 2 * Math.PI);
  ctx.fill();
}

// Sets an element's text only when it changed: a change costs the browser a layout.
function setText(id, text) {
  const el = typeof id === "string" ? document.getElementById(id) : id;
  if (el.textContent !== text) el.textContent = text;
}

function fmt(v, digits = 1) {
  return v === null || v === undefined || Number.isNaN(v) ? "–" : Number(v).toFixed(digits);
}

function showState(state) {
  const shape = state.shape;
  if (shape) {
    drawShape(shape);
    setText("shape-text",
      `motor rotation ${fmt(shape.rotation_deg)}°, cable pull ${fmt(shape.cable_pull_mm)} mm` +
      (shape.at_max_coiling ? " — at maximum coiling (stop)" : "") +
      (shape.at_full_extension ? " — fully extended" : ""));
  }
  const t = state.tactors;
  if (t && t.count) {
    const box = document.getElementById("tactors");
    while (box.children.length < t.count) {
      const d = document.createElement("div");
      d.className = "tactor";
      box.appendChild(d);
    }
    for (let i = 0; i < t.count; i++) {
      const on = (t.intensity && t.intensity[i]) || 0;
      const d = box.children[i];
      const background = `rgba(240, 136, 62, ${(0.1 + 0.9 * on).toFixed(2)})`;
      if (d.dataset.bg !== background) {
        d.dataset.bg = background;
        d.style.background = background;
      }
      setText(d, `T${i + 1} ${Math.round(on * 100)}%`);
      d.classList.toggle("zone", t.zone === i + 1);
    }
    setText("tactor-text",
      `zone ${t.zone ?? "–"} of ${t.zone_count ?? t.count}` +
      (t.connected === false ? " — band not connected" : "") + (t.contact_cue ? " — contact cue" : ""));
  }
  const c = state.calibration;
  if (c) {
    setText("calibration",
      `${c.method} of "${c.user}", channel ${c.channel}: ${c.phase}` +
      (c.phase === "rest" || c.phase === "contraction" ? ` (${fmt(c.remaining_s)} s left)` : "") +
      ` — rest ${fmt(c.rest_level)}, reference ${fmt(c.reference_level)} counts — ` +
      (c.ready ? "ready: EMG moves the tentacle" : "not ready") + (c.reason ? ` — ${c.reason}` : ""));
  }
}

function showContacts(contacts) {
  const list = document.getElementById("contacts");
  for (const c of contacts) {
    const li = document.createElement("li");
    li.textContent = `${new Date(c.t * 1000).toISOString().substr(11, 12)} servo ${c.motor}: ${c.kind}` +
      (c.kind === "detected" ? ` at ${fmt(c.rotation_deg)}°, slope ${fmt(c.slope_ma_s, 0)} > ${fmt(c.threshold_ma_s, 0)} mA/s` : "");
    list.prepend(li);
    if (c.kind === "detected") {
      stats.contacts++;
      for (const id of motorIds) plots["motor" + id].mark(c.t);
    }
  }
}

// ---------------------------------------------------------------------------------------------
const previousMisses = {};  // "process topic role" -> deadline misses at the last update

let lastHealth = "";

function showHealth(health) {
  // The table is rebuilt only when a figure in it changed.
  const ages = new Set(["last_report_age_s", "gone_for_s", "uptime_s"]);
  const text = JSON.stringify(health.processes || [], (k, v) => (ages.has(k) ? undefined : v));
  if (text === lastHealth) return;
  lastHealth = text;
  const body = document.querySelector("#health tbody");
  const rows = [];
  let alive = 0;
  const procs = health.processes || [];
  stats.health = {};
  for (const p of procs) {
    stats.health[p.process] = p.state;
    if (p.state === "gone" && !stats.goneShownAt[p.process]) stats.goneShownAt[p.process] = Date.now();
    if (p.state !== "gone") delete stats.goneShownAt[p.process];
    if (p.state === "alive") alive++;
    const eps = p.endpoints || [];
    const first = document.createElement("tr");
    first.className = "process";
    first.dataset.process = p.process;
    const cell = (tr, text, cls) => {
      const td = document.createElement("td");
      td.textContent = text;
      if (cls) td.className = cls;
      tr.appendChild(td);
      return td;
    };
    cell(first, p.process);
    cell(first, p.state.toUpperCase(), "state-" + p.state);
    cell(first, p.lifecycle || "");
    cell(first, `${p.host} pid ${p.pid}`, "muted").colSpan = 8;
    rows.push(first);
    for (const e of eps) {
      const tr = document.createElement("tr");
      tr.dataset.process = p.process;
      cell(tr, ""); cell(tr, ""); cell(tr, "");
      cell(tr, e.topic);
      cell(tr, e.role);
      cell(tr, fmt(e.rate_hz, 0));
      const reader = e.role === "reader";
      cell(tr, reader ? fmt(e.latency_us.p50 / 1000, 2) : "");
      cell(tr, reader ? fmt(e.latency_us.p99 / 1000, 2) : "");
      cell(tr, reader ? fmt(e.chain_latency_us.p99 / 1000, 2) : "");
      const key = `${p.process} ${e.topic} ${e.role}`;
      const rising = previousMisses[key] !== undefined && e.deadline_missed_total > previousMisses[key];
      previousMisses[key] = e.deadline_missed_total;
      cell(tr, String(e.deadline_missed_total), rising ? "rising" : "");
      cell(tr, reader ? String(e.samples_lost_total) : "", e.samples_lost_total > 0 ? "lost" : "");
      rows.push(tr);
    }
    for (const m of p.metrics || []) {
      const tr = document.createElement("tr");
      cell(tr, ""); cell(tr, ""); cell(tr, "");
      cell(tr, m.name, "muted");
      cell(tr, "metric", "muted");
      cell(tr, "");
      cell(tr, fmt(m.latency_us.p50 / 1000, 2));
      cell(tr, fmt(m.latency_us.p99 / 1000, 2));
      cell(tr, ""); cell(tr, ""); cell(tr, "");
      rows.push(tr);
    }
  }
  body.replaceChildren(...rows);
  document.getElementById("health-summary").textContent =
    `— ${procs.length} process(es), ${alive} alive` + (health.domain >= 0 ? `, domain ${health.domain}` : "");
}

// ---------------------------------------------------------------------------------------------
let lastPlayback = null;
let seeking = false;

function showPlayback(p) {
  lastPlayback = p;
  const box = document.getElementById("playback");
  box.hidden = false;
  document.getElementById("mode").textContent = `recording ${p.file.split("/").pop()}`;
  document.getElementById("play").textContent = p.playing ? "Pause" : "Play";
  const seek = document.getElementById("seek");
  seek.max = String(p.duration_s);
  if (!seeking) seek.value = String(p.position_s);
  document.getElementById("position").textContent = `${fmt(p.position_s)} / ${fmt(p.duration_s)} s`;
}

async function control(body) {
  try {
    const reply = await fetch("api/playback", { method: "POST", body: JSON.stringify(body) });
    if (!reply.ok) stats.errors.push(`playback: ${reply.status} ${await reply.text()}`);
  } catch (e) {
    stats.errors.push(`playback: ${e}`);
  }
}

document.getElementById("play").addEventListener("click", () =>
  control({ play: !(lastPlayback && lastPlayback.playing) }));
const seekInput = document.getElementById("seek");
seekInput.addEventListener("input", () => { seeking = true; });
seekInput.addEventListener("change", () => {
  seeking = false;
  for (const p of Object.values(plots)) p.clear();
  control({ seek_s: Number(seekInput.value) });
});
document.getElementById("speed").addEventListener("change", (e) => control({ rate: Number(e.target.value) }));

// ---------------------------------------------------------------------------------------------
// A frame's data goes in at once; the page is redrawn from the newest data as soon as the
// browser is free (a task after the frames waiting now): a browser that draws slower than the
// frames come never falls behind the rig, it only draws less often. The browser puts the
// redrawn canvases on the screen at its own pace.
let renderTimes = [];
let latest = null;        // the newest frame not drawn yet
let latestHealth = null;  // the newest health table not drawn yet
let scheduled = false;

function onFrame(frame) {
  const now = performance.now();
  stats.frames++;
  if (!stats.firstFrameAt) stats.firstFrameAt = now;
  stats.lastFrameAt = now;
  const state = frame.state || {};
  if (state.emg && state.emg.channels) ensureEmgPlots(state.emg.channels);
  if (state.activation || state.velocity) ensureControlPlots();
  for (const [id, m] of Object.entries(state.motors || {})) ensureMotorPlot(Number(id), !!m.detector);
  for (const p of Object.values(plots)) p.add(frame.series || {});
  showContacts(frame.contacts || []);
  latest = frame;
  if (frame.health) latestHealth = frame.health;
  if (!scheduled) {
    scheduled = true;
    setTimeout(render, 0);
  }
}

function render() {
  scheduled = false;
  const frame = latest;
  if (!frame) return;
  latest = null;
  const t0 = performance.now();
  const state = frame.state || {};
  if (plots.activation && state.activation) plots.activation.level.value = state.activation.threshold;
  for (const p of Object.values(plots)) p.redraw(frame.time);
  const t1 = performance.now();
  showState(state);
  const t2 = performance.now();
  if (latestHealth) {
    showHealth(latestHealth);
    latestHealth = null;
  }
  const t3 = performance.now();
  stats.plotsMs = 0.9 * (stats.plotsMs || 0) + 0.1 * (t1 - t0);
  stats.stateMs = 0.9 * (stats.stateMs || 0) + 0.1 * (t2 - t1);
  stats.healthMs = 0.9 * (stats.healthMs || 0) + 0.1 * (t3 - t2);
  if (frame.playback) {
    showPlayback(frame.playback);
    stats.mode = "recording";
  } else if (stats.mode !== "live") {
    stats.mode = "live";
    document.getElementById("mode").textContent = "live";
  }
  stats.renders++;
  renderTimes.push(t0);
  while (renderTimes.length && renderTimes[0] < t0 - 2000) renderTimes.shift();
  setText("rate", `${(renderTimes.length / 2).toFixed(0)} updates/s`);
  stats.frameMs = 0.9 * stats.frameMs + 0.1 * (performance.now() - t0);
}

function connect() {
  const link = document.getElementById("link");
  const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/";
  const ws = new WebSocket(url, "foxglove.websocket.v1");
  ws.binaryType = "arraybuffer";
  let subscription = null;
  const decoder = new TextDecoder();
  ws.onopen = () => {
    stats.connected = true;
    link.textContent = "connected";
    link.classList.add("live");
  };
  ws.onmessage = (event) => {
    if (typeof event.data === "string") {
      const m = JSON.parse(event.data);
      if (m.op === "advertise" && subscription === null) {
        const ch = m.channels.find((c) => c.topic === DASHBOARD_TOPIC);
        if (ch) {
          subscription = 1;
          ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: subscription, channelId: ch.id }] }));
        }
      } else if (m.op === "status" && m.level >= 1) {
        stats.errors.push(m.message);
      }
      return;
    }
    const view = new DataView(event.data);
    if (view.getUint8(0) !== 1 || view.getUint32(1, true) !== subscription) return;
    onFrame(JSON.parse(decoder.decode(new Uint8Array(event.data, 13))));
  };
  ws.onclose = () => {
    stats.connected = false;
    link.textContent = "offline";
    link.classList.remove("live");
    setTimeout(connect, 1000);
  };
}

connect();
