// The browser half of web_dashboard_test and web_recording_test: Debian's chromium, headless,
// driven by playwright-core, opens tentacle-web's dashboard, watches it for SECONDS and reports
// what the page received (its window.tentacle, dashboard.js) as one JSON line:
//   frames taken and redraws per second, the points each plot and series gained, the health table's processes and states,
//   with --watch NAME how long after the time written to --killed-file NAME turned GONE, with
//   --recording that play/pause/seek work, and a screenshot.
// Exit 1 with the reasons when a check fails (every reason in "failures").
//   NODE_PATH=build/npm/node_modules node dashboard_check.cjs --url URL --seconds S
//     [--min-rate 20] [--min-redraws 20] [--plots emg0,activation,...] [--series motor.1.slope,...]
//     [--processes a,b,...]
//     [--watch NAME --killed-file PATH --gone-within-ms 1000] [--recording]
//     [--screenshot FILE] [--chromium /usr/bin/chromium]
"use strict";
const fs = require("fs");
const { chromium } = require("playwright-core");

function parseArgs(argv) {
  const o = { seconds: 5, minRate: 20, minRedraws: 20, plots: [], series: [], processes: [], goneWithinMs: 1000,
              chromium: "/usr/bin/chromium", recording: false };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i], next = () => argv[++i];
    if (a === "--url") o.url = next();
    else if (a === "--seconds") o.seconds = Number(next());
    else if (a === "--min-rate") o.minRate = Number(next());
    else if (a === "--min-redraws") o.minRedraws = Number(next());
    else if (a === "--plots") o.plots = next().split(",").filter(Boolean);
    else if (a === "--processes") o.processes = next().split(",").filter(Boolean);
    else if (a === "--series") o.series = next().split(",").filter(Boolean);
    else if (a === "--watch") o.watch = next();
    else if (a === "--killed-file") o.killedFile = next();
    else if (a === "--gone-within-ms") o.goneWithinMs = Number(next());
    else if (a === "--until-contact-s") o.untilContactS = Number(next());
    else if (a === "--recording") o.recording = true;
    else if (a === "--screenshot") o.screenshot = next();
    else if (a === "--chromium") o.chromium = next();
    else throw new Error(`unknown argument ${a}`);
  }
  if (!o.url) throw new Error("--url is needed");
  return o;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const failures = [];
  const report = { url: o.url };
  // --no-sandbox: the tests run as root, where chromium's sandbox refuses to start.
  const browser = await chromium.launch({ executablePath: o.chromium, headless: true,
                                          args: ["--no-sandbox", "--disable-gpu"] });
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 1250 } });
    const consoleErrors = [];
    page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
    page.on("pageerror", (e) => consoleErrors.push(String(e)));
    await page.goto(o.url, { waitUntil: "load" });
    const snap = () => page.evaluate(() => JSON.parse(JSON.stringify(window.tentacle)));
    // The first frame within 10 s (the server creates its readers when the page subscribes).
    const firstBy = Date.now() + 10000;
    while ((await snap()).frames === 0 && Date.now() < firstBy) await sleep(100);
    const start = await snap();
    if (start.frames === 0) failures.push("no dashboard frame within 10 s");
    // A second for the plots to appear, then the measured window.
    await sleep(1000);
    const a = await snap();
    const t0 = Date.now();
    let gone = null;
    let killedAt = null;
    while (Date.now() - t0 < o.seconds * 1000) {
      await sleep(50);
      if (o.watch) {
        if (killedAt === null && o.killedFile && fs.existsSync(o.killedFile)) {
          const text = fs.readFileSync(o.killedFile, "utf8").trim();
          if (text) killedAt = Number(text);
        }
        if (killedAt !== null && gone === null) {
          const s = await snap();
          if (s.health[o.watch] === "gone") {
            // When the page drew the row GONE (its own clock, the same host's): not when this
            // poll, delayed by a busy page, came to see it.
            gone = (s.goneShownAt[o.watch] || Date.now()) - killedAt;
            // The row on the page itself, as the user sees it (the launcher may restart it).
            report.watched_row = await page.evaluate((name) => {
              const row = document.querySelector(`#health tr.process[data-process="${name}"]`);
              return row ? row.children[1].textContent : null;
            }, o.watch);
          }
        }
      }
    }
    const b = await snap();
    const seconds = (Date.now() - t0) / 1000;
    // Updates the user sees: redraws of the page with new data (dashboard.js draws once per
    // animation frame from the newest frame); frames_per_s is what arrived.
    report.updates_per_s = (b.renders - a.renders) / seconds;
    report.frames_per_s = (b.frames - a.frames) / seconds;
    report.series_gained = {};
    for (const [key, n] of Object.entries(b.series)) report.series_gained[key] = n - (a.series[key] || 0);
    report.series_total = b.series;
    report.frames = b.frames;
    report.page_ms_per_frame = b.frameMs;
    report.page_ms = { plots: b.plotsMs, state: b.stateMs, health: b.healthMs };
    report.points_gained = {};
    for (const [id, n] of Object.entries(b.points)) report.points_gained[id] = n - (a.points[id] || 0);
    report.points_total = b.points;
    report.health = b.health;
    report.contacts = b.contacts;
    // The contact comes when the scenario's grasp does, which may be after the measured window
    // (the browser's start delays the window's start, not the grasp): wait for it, up to
    // --until-contact-s from the window's start.
    if (o.untilContactS) {
      while (report.contacts < 1 && Date.now() - t0 < o.untilContactS * 1000) {
        await sleep(100);
        report.contacts = (await snap()).contacts;
      }
      if (report.contacts >= 1) report.contact_seen_after_s = (Date.now() - t0) / 1000;
    }
    report.mode = b.mode;
    if (report.updates_per_s < o.minRedraws) {
      failures.push(`${report.updates_per_s.toFixed(1)} redraws/s, fewer than ${o.minRedraws}`);
    }
    // The page keeps up: every frame the server sends (25/s) arrives and goes into the plots at
    // once, with no backlog, however often the machine lets the page redraw.
    if (report.frames_per_s < o.minRate) {
      failures.push(`${report.frames_per_s.toFixed(1)} frames/s taken, fewer than ${o.minRate}`);
    }
    for (const id of o.plots) {
      if (!(id in b.points)) failures.push(`no plot ${id} on the page`);
      else if (report.points_gained[id] <= 0) failures.push(`plot ${id} received no new point`);
    }
    for (const key of o.series) {
      if (!b.series[key]) failures.push(`series ${key} never received a point`);
    }
    for (const p of o.processes) {
      if (!(p in b.health)) failures.push(`process ${p} is not in the health table`);
      else if (!o.watch || p !== o.watch) {
        if (b.health[p] !== "alive") failures.push(`process ${p} is ${b.health[p]}, not alive`);
      }
    }
    if (o.watch) {
      report.killed_at_ms = killedAt;
      report.gone_after_ms = gone;
      if (killedAt === null) failures.push(`${o.killedFile} never said when ${o.watch} was killed`);
      else if (gone === null) failures.push(`${o.watch} never turned GONE on the page`);
      else if (gone > o.goneWithinMs) failures.push(`${o.watch} turned GONE after ${gone} ms`);
      if (gone !== null && report.watched_row !== "GONE") {
        failures.push(`${o.watch}'s row reads ${report.watched_row}`);
      }
    }
    if (o.recording) {
      if (b.mode !== "recording") failures.push(`mode ${b.mode}, not recording`);
      const status = () => page.evaluate(async () => (await fetch("api/playback")).json());
      await page.click("#play");  // pause
      await sleep(400);
      const p1 = await status();
      await sleep(600);
      const p2 = await status();
      report.paused = { playing: p2.playing, moved_s: p2.position_s - p1.position_s };
      if (p2.playing || Math.abs(p2.position_s - p1.position_s) > 1e-6) {
        failures.push(`pause did not hold the position (${JSON.stringify(report.paused)})`);
      }
      // Seek to 2 s with the slider, then play.
      await page.evaluate(() => {
        const s = document.getElementById("seek");
        s.value = "2";
        s.dispatchEvent(new Event("change"));
      });
      await sleep(300);
      const p3 = await status();
      report.seeked_to_s = p3.position_s;
      if (Math.abs(p3.position_s - 2) > 0.05) failures.push(`seek to 2 s gave ${p3.position_s} s`);
      await page.click("#play");
      const framesBefore = (await snap()).frames;
      await sleep(1000);
      const p4 = await status();
      report.played_from_seek_s = p4.position_s - p3.position_s;
      if (!p4.playing || p4.position_s - p3.position_s < 0.5) {
        failures.push(`play after the seek moved ${report.played_from_seek_s} s in 1 s`);
      }
      if ((await snap()).frames <= framesBefore) failures.push("no frame after play");
    }
    report.page_errors = consoleErrors.concat(b.errors);
    if (consoleErrors.length) failures.push(`page errors: ${consoleErrors.join("; ")}`);
    if (o.recording) {
      // After the errors are counted: the browser logs the refusal it is asked for.
      const bad = await page.evaluate(async () =>
        (await fetch("api/playback", { method: "POST", body: "{\"rate\": 1000}" })).status);
      if (bad !== 400) failures.push(`a rate of 1000 answered ${bad}, not 400`);
    }
    if (o.screenshot) {
      await page.screenshot({ path: o.screenshot, fullPage: true });
      report.screenshot = o.screenshot;
    }
  } finally {
    await browser.close();
  }
  report.failures = failures;
  console.log(JSON.stringify(report));
  process.exit(failures.length ? 1 : 0);
}

main().catch((e) => {
  console.log(JSON.stringify({ failures: [`dashboard_check: ${e && e.stack ? e.stack : e}`] }));
  process.exit(1);
});
