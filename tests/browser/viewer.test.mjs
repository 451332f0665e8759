// Browser test of the weldpath viewer in real headless Chromium.
//
// Drives Debian's /usr/bin/chromium with playwright-core (no downloaded
// browser). Reads the viewer's state through window.weldpathViewer hooks,
// never from pixels, and saves screenshots.
//
// Modes:
//   server  WELDPATH_URL=http://127.0.0.1:PORT [WELDPATH_JOB_ID=...]
//           against a running `weldpath serve`; without a job id it uses the
//           newest succeeded job, or submits a small one and waits for it.
//   static  WELDPATH_STATIC_DIR=../../src/http/viewer WELDPATH_SAMPLE_TRACE=FILE
//           serves the viewer directory and a mock /v1 API itself.
//
// Other environment: SCREENSHOT_DIR (default ../../target/browser),
// WELDPATH_BEST_TRACE (static mode: the trace of a deadlock-free plan, with its
// interlocks; server mode posts examples/trans-panel.best.plan.json instead),
// WELDPATH_API_TOKEN (server with auth), WELDPATH_FRAME_TRACE (trace file for
// the frame-time run; default the job's trace), FRAME_P95_LIMIT_MS (unset: frame times are only
// recorded and reported, since speed is a benchmark figure, not a test assertion),
// CHROMIUM_PATH (default /usr/bin/chromium).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { access, mkdir, mkdtemp, readFile, rm, writeFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startStaticServer, VIEWER_CSP } from './static-server.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const REPO = path.resolve(HERE, '../..');
const CHROMIUM = process.env.CHROMIUM_PATH || '/usr/bin/chromium';
const SHOTS = process.env.SCREENSHOT_DIR
  ? path.resolve(process.env.SCREENSHOT_DIR)
  : path.resolve(HERE, '../../target/browser');
const TOKEN = process.env.WELDPATH_API_TOKEN || null;
const FRAME_LIMIT = process.env.FRAME_P95_LIMIT_MS ? Number(process.env.FRAME_P95_LIMIT_MS) : null;
const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];
const VIEWPORT = { width: 1366, height: 768 };
const LIVE_GENERATIONS = 30;
const STATIC = Boolean(process.env.WELDPATH_STATIC_DIR);

let mode;
let base;
let jobId;
let trace;
/** The naive trans-panel plan's trace: the job's baseline (server) or the sample trace (static). */
let naive;
let frameTrace;
let server;
let context;
let userDataDir;

/** GET (or POST) JSON from the server under test, with the token when set. */
async function http(pathname, { method = 'GET', body } = {}) {
  const headers = { Accept: 'application/json' };
  if (TOKEN) headers.Authorization = `Bearer ${TOKEN}`;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const res = await fetch(`${base}${pathname}`, {
    method,
    headers,
    body: body === undefined ? undefined : typeof body === 'string' ? body : JSON.stringify(body),
  });
  const text = await res.text();
  if (!res.ok) throw new Error(`${method} ${pathname}: ${res.status} ${text.slice(0, 300)}`);
  return text ? JSON.parse(text) : null;
}

/** The newest succeeded job, or a small trans-panel job submitted and awaited. */
async function findOrRunJob() {
  const list = await http('/v1/jobs?status=succeeded&page_size=1');
  if (list?.items?.length) return list.items[0].id;
  const layout = await readFile(path.join(REPO, 'examples/trans-panel.json'), 'utf8');
  const created = await http('/v1/layouts', { method: 'POST', body: layout });
  const job = await http('/v1/jobs', {
    method: 'POST',
    body: { layout_id: created.id, parameters: { population: 16, generations: 5, seed: 7 } },
  });
  return waitSucceeded(job.id);
}

/** Waits for job `id` to succeed; returns its id. */
async function waitSucceeded(id) {
  for (const deadline = Date.now() + 180_000; Date.now() < deadline;) {
    const j = await http(`/v1/jobs/${encodeURIComponent(id)}`);
    if (j.status === 'succeeded') return j.id;
    if (j.status === 'failed' || j.status === 'cancelled')
      throw new Error(`job ${j.id} ended ${j.status}: ${j.error ?? ''}`);
    await new Promise((r) => setTimeout(r, 500));
  }
  throw new Error(`job ${id} did not finish in 180 s`);
}

/** A robot's position at time t, computed here from the trace (the documented rule). */
function expectedPositions(tr, t) {
  const out = {};
  for (const r of tr.cell.robots) {
    const ms = tr.motions.filter((m) => m.robot === r.id).sort((a, b) => a.start - b.start);
    let pos = r.home;
    for (const m of ms) {
      if (m.start > t) break;
      if (t < m.end) {
        const f = m.end > m.start ? (t - m.start) / (m.end - m.start) : 1;
        pos = [m.from[0] + (m.to[0] - m.from[0]) * f, m.from[1] + (m.to[1] - m.from[1]) * f];
        break;
      }
      pos = m.to;
    }
    out[r.id] = pos;
  }
  return out;
}

/** The largest distance between matching robots of two position maps. */
function maxDistance(a, b) {
  let d = 0;
  for (const id of Object.keys(a)) d = Math.max(d, Math.hypot(a[id][0] - b[id][0], a[id][1] - b[id][1]));
  return d;
}

/** Opens a page with console-error and page-error collection. */
async function open(url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.collectedErrors = errors;
  await page.goto(url);
  await page.waitForFunction(() => Boolean(window.weldpathViewer));
  return { page, errors };
}

/** page.waitForFunction that, on timeout, reports the page's errors too. */
async function waitFor(page, fn, arg, timeout = 30_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout });
  } catch (err) {
    const errors = page.collectedErrors?.length ? `; page errors: ${page.collectedErrors.join(' | ')}` : '';
    throw new Error(`${err.message.split('\n')[0]}${errors}`);
  }
}

/**
 * Plays a side-by-side page (compare or drift: both sides drawn per frame) at
 * 200× for 5 s and records its frame times in target/browser/{name}-frame-times.json:
 * a benchmark figure, reported, not asserted.
 */
async function sideBySideFrameTimes(page, name) {
  await page.evaluate(() => {
    document.getElementById('compare-speed').value = '200';
    document.getElementById('compare-speed').dispatchEvent(new Event('change'));
    document.getElementById('compare-play').click();
  });
  await page.waitForTimeout(5000);
  const times = await page.evaluate(() => {
    document.getElementById('compare-play').click();
    return window.weldpathViewer.frameTimes();
  });
  const sorted = [...times].sort((x, y) => x - y);
  const p95 = sorted[Math.max(0, Math.ceil(0.95 * sorted.length) - 1)];
  const p50 = sorted[Math.max(0, Math.ceil(0.5 * sorted.length) - 1)];
  const report = { page: name, mode, p95_ms: p95, p50_ms: p50, frames: sorted.length, viewport: VIEWPORT, speed: 200 };
  await writeFile(path.join(SHOTS, `${name}-frame-times.json`), `${JSON.stringify(report, null, 2)}\n`);
  console.log(`# ${name} frame times: p95 ${p95.toFixed(2)} ms, p50 ${p50.toFixed(2)} ms over ${sorted.length} frames`);
  assert.ok(sorted.length >= 100, `enough frames (${sorted.length})`);
}

/** Waits for two animation frames. */
function frames(page) {
  return page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

/** Sets the time slider like a user (value + input event) and returns the robot positions. */
async function slide(page, t) {
  await page.evaluate((v) => {
    const s = document.getElementById('time-slider');
    s.value = String(v);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
  await frames(page);
  return page.evaluate(() => ({
    t: window.weldpathViewer.currentTime(),
    positions: window.weldpathViewer.robotPositions(),
  }));
}

/** A screenshot of the whole scrolling page (the app scrolls inside a fixed body). */
async function shootFull(page, file) {
  const h = await page.evaluate(
    () => document.querySelector('.topbar').offsetHeight + document.getElementById('app').scrollHeight,
  );
  await page.setViewportSize({ width: VIEWPORT.width, height: Math.max(VIEWPORT.height, Math.min(4000, h)) });
  await frames(page);
  await page.waitForTimeout(150);
  await page.screenshot({ path: path.join(SHOTS, file) });
  await page.setViewportSize(VIEWPORT);
}

/** The checks shared by the job playback and file mode: table, slider, Gantt. */
async function checkPlayback(page, tr) {
  await waitFor(page, () => window.weldpathViewer.tableDrawn(), null, 30_000);
  const duration = await page.evaluate(() => window.weldpathViewer.duration());
  assert.ok(duration > 0, 'the trace has a duration');
  const a = await slide(page, duration * 0.05);
  const b = await slide(page, duration * 0.6);
  assert.ok(Math.abs(b.t - duration * 0.6) < 1e-6, `slider sets the time (${b.t})`);
  assert.ok(maxDistance(a.positions, b.positions) > 1, 'moving the slider moves the robots');
  assert.ok(maxDistance(b.positions, expectedPositions(tr, b.t)) < 1e-6, 'positions match the trace');
  const bars = await page.evaluate(() => window.weldpathViewer.ganttBarCount());
  assert.equal(bars, tr.occupancy.length, 'one Gantt bar per occupancy interval');
  return duration;
}

before(async () => {
  await access(CHROMIUM).catch(() => {
    throw new Error(
      `Chromium not found at ${CHROMIUM}; install it with: apt-get update && apt-get install -y chromium chromium-driver`,
    );
  });
  await mkdir(SHOTS, { recursive: true });
  if (process.env.WELDPATH_STATIC_DIR) {
    mode = 'static';
    const tracePath = path.resolve(
      process.env.WELDPATH_SAMPLE_TRACE || path.join(REPO, 'target/browser/trans-panel.trace.json'),
    );
    server = await startStaticServer({
      dir: path.resolve(process.env.WELDPATH_STATIC_DIR),
      tracePath,
      runningGenerations: LIVE_GENERATIONS,
      driftTracePath: process.env.WELDPATH_BEST_TRACE ? path.resolve(process.env.WELDPATH_BEST_TRACE) : null,
    });
    base = server.url;
    jobId = server.jobs.done;
  } else {
    mode = 'server';
    base = (process.env.WELDPATH_URL || '').replace(/\/$/, '');
    if (!base) throw new Error('Set WELDPATH_URL (server mode) or WELDPATH_STATIC_DIR (static mode); see README.md.');
    jobId = process.env.WELDPATH_JOB_ID || (await findOrRunJob());
  }
  // Static mode loads the sample trace the static server serves; server mode the job's trace.
  trace = await http(
    mode === 'static' ? '/sample.trace.json' : `/v1/jobs/${encodeURIComponent(jobId)}/trace?format=json`,
  );
  naive = mode === 'static' ? trace : await http(`/v1/jobs/${encodeURIComponent(jobId)}/baseline/trace?format=json`);
  frameTrace = process.env.WELDPATH_FRAME_TRACE
    ? JSON.parse(await readFile(path.resolve(process.env.WELDPATH_FRAME_TRACE), 'utf8'))
    : trace;
  userDataDir = await mkdtemp(path.join(tmpdir(), 'weldpath-chromium-'));
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: VIEWPORT,
  });
  if (TOKEN) await context.addInitScript((t) => sessionStorage.setItem('weldpath.apiToken', t), TOKEN);
  console.log(`# mode ${mode}, base ${base}, job ${jobId}, screenshots in ${SHOTS}`);
});

after(async () => {
  await context?.close();
  await server?.close();
  if (userDataDir) await rm(userDataDir, { recursive: true, force: true });
});

test('playback of the job trace: table drawn, slider moves robots, Gantt bars, no console errors', async () => {
  const { page, errors } = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}/play`);
  const duration = await checkPlayback(page, trace);
  // Jump buttons.
  const waits = trace.motions
    .filter((m) => m.wait_before > 0)
    .map((m) => m.start - m.wait_before)
    .sort((x, y) => x - y);
  if (waits.length) {
    await slide(page, 0);
    await page.click('#next-wait');
    const t = await page.evaluate(() => window.weldpathViewer.currentTime());
    assert.ok(Math.abs(t - waits[0]) < 0.01, `next wait jumps to ${waits[0]} (got ${t})`);
  }
  // A moment with activity for the screenshot: the first deadlock, else 40 %.
  await slide(page, trace.deadlocks?.length ? trace.deadlocks[0].time + 0.5 : duration * 0.4);
  await page.screenshot({ path: path.join(SHOTS, 'playback.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'a re-planned job plays from t0: the done welds drawn done, a down robot greyed until it comes back',
  { skip: STATIC && 'server mode only: it submits a re-planning job' },
  async () => {
    const layout = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.json'), 'utf8'));
    const plan = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.best.plan.json'), 'utf8'));
    // R5 down from 1 200 to 1 800 s, as in the README's re-planning figures.
    const state = await http('/v1/states', {
      method: 'POST',
      body: { layout, plan, at: 1200, down: [{ robot: 'R5', until: 1800 }] },
    });
    const job = await http('/v1/jobs', {
      method: 'POST',
      body: { layout, warm_start_plan: plan, start_state: state, parameters: { population: 16, generations: 5, seed: 3 } },
    });
    const id = await waitSucceeded(job.id);
    const tr = await http(`/v1/jobs/${encodeURIComponent(id)}/trace.json`);
    assert.equal(tr.start?.t0, 1200, 'the job trace carries its start');
    assert.deepEqual(new Set(tr.start.done.map((w) => w.id)), new Set(state.done));
    const { page, errors } = await open(`${base}/viewer#/jobs/${encodeURIComponent(id)}/play`);
    await waitFor(page, () => window.weldpathViewer.tableDrawn());
    // The clock and the slider start at t0, and cannot go before it.
    assert.equal(await page.evaluate(() => window.weldpathViewer.currentTime()), 1200);
    assert.deepEqual(await page.$eval('#time-slider', (e) => [e.min, e.value].map(Number)), [1200, 1200]);
    await slide(page, 0);
    assert.equal(await page.evaluate(() => window.weldpathViewer.currentTime()), 1200, 'the slider stops at t0');
    // Every done weld is drawn in the legend's "welded before t0" style.
    const start = await page.evaluate(() => window.weldpathViewer.replanStart());
    assert.equal(start.t0, 1200);
    assert.deepEqual(new Set(start.doneBefore.map((w) => w.id)), new Set(state.done));
    const chip = await page.$eval('#legend-done-before', (e) => {
      const b = /** @type {HTMLElement} */ (e.querySelector('b'));
      return { hidden: e.hidden, background: getComputedStyle(b).backgroundColor, opacity: Number(getComputedStyle(b).opacity) };
    });
    assert.equal(chip.hidden, false, 'the legend shows the done style');
    for (const w of start.doneBefore) {
      assert.equal(hexToRgb(w.color), chip.background, w.id);
      assert.equal(w.alpha, chip.opacity, w.id);
    }
    // R5 is greyed while down, with its label, and back once it is available.
    assert.deepEqual(start.down, ['R5']);
    assert.equal((await page.evaluate(() => window.weldpathViewer.robotStates())).R5.down, true);
    assert.equal(await page.$eval('#legend-down', (e) => e.hidden), false);
    assert.match(await page.$eval('#replan-info', (e) => e.textContent ?? ''), /t0 = 20:00: \d+ welds done before; down: R5 until 30:00/);
    await page.screenshot({ path: path.join(SHOTS, 'replan.png') });
    await slide(page, 1799);
    assert.deepEqual((await page.evaluate(() => window.weldpathViewer.replanStart())).down, ['R5']);
    await slide(page, 1801);
    assert.deepEqual((await page.evaluate(() => window.weldpathViewer.replanStart())).down, []);
    assert.equal((await page.evaluate(() => window.weldpathViewer.robotStates())).R5.down, false);
    // A trace from t = 0 shows none of it.
    await page.evaluate((t) => window.weldpathViewer.loadTrace(t), trace);
    await waitFor(page, () => window.weldpathViewer.tableDrawn());
    assert.equal(await page.evaluate(() => window.weldpathViewer.replanStart()), null);
    assert.equal(await page.$eval('#legend-down', (e) => e.hidden), true);
    assert.deepEqual(errors, []);
    await page.close();
  },
);

/** `#00e676` as getComputedStyle writes it: `rgb(0, 230, 118)`. */
function hexToRgb(hex) {
  const n = parseInt(hex.slice(1), 16);
  return `rgb(${(n >> 16) & 255}, ${(n >> 8) & 255}, ${n & 255})`;
}

test('file mode: loadTrace() shows playback and Gantt without a server job', async () => {
  const url = mode === 'static' ? `${base}/index.html#/file` : `${base}/viewer#/file`;
  const { page, errors } = await open(url);
  const summary = await page.evaluate((t) => window.weldpathViewer.loadTrace(t), trace);
  assert.equal(summary.motions, trace.motions.length);
  assert.equal(summary.occupancy, trace.occupancy.length);
  await checkPlayback(page, trace);
  if (trace.deadlocks?.length) {
    const first = [...trace.deadlocks].sort((x, y) => x.time - y.time)[0];
    await slide(page, 0);
    await page.click('#next-deadlock');
    await frames(page);
    const t = await page.evaluate(() => window.weldpathViewer.currentTime());
    assert.ok(Math.abs(t - first.time) < 0.01, `next deadlock jumps to ${first.time} (got ${t})`);
    const states = await page.evaluate(() => window.weldpathViewer.robotStates());
    assert.equal(states[first.robot].deadlock, true, 'the deadlocked robot is flagged');
  }
  await page.click('#play');
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.weldpathViewer.isPlaying()), true);
  await page.click('#play');
  await page.screenshot({ path: path.join(SHOTS, 'file-mode.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('jobs page lists jobs, each finished one with why it stopped', async () => {
  const { page, errors } = await open(`${base}/viewer#/jobs`);
  await waitFor(page, () => window.weldpathViewer.jobsListed() > 0, null, 20_000);
  // Static mode: the mock's job stopped by stagnation after 30 of 800 generations.
  // Server mode: the harness's job ran its generations.
  const row = STATIC ? 'job-done-0001' : jobId;
  const cell = await page.locator(`tr[data-job="${row}"] td:nth-child(2)`).innerText();
  assert.match(cell, STATIC ? /stopped: stagnation/ : /stopped: generation limit/);
  const progress = await page.locator(`tr[data-job="${row}"] td:nth-child(5)`).innerText();
  assert.match(progress, /^finished · gen /, 'stopped early, shown finished');
  await page.screenshot({ path: path.join(SHOTS, 'jobs.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('job page: convergence, ranked heat map and result', async () => {
  const { page, errors } = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}`);
  await waitFor(page, () => {
    const c = window.weldpathViewer.jobChart();
    return c && c.result && c.generations > 0;
  });
  const chart = await page.evaluate(() => window.weldpathViewer.jobChart());
  assert.ok(['succeeded', 'cancelled'].includes(chart.status), chart.status);
  await shootFull(page, 'job.png');
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'static mode: submit a layout and follow the job live over SSE',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const { page, errors } = await open(`${base}/viewer#/jobs`);
    await page.setInputFiles('#layout-file', path.join(REPO, 'examples/trans-panel.json'));
    await page.fill('input[name=population]', '40');
    await page.fill('input[name=seed]', '18446744073709551615');
    await page.click('#submit-job');
    await waitFor(page, () => /^#\/jobs\/job-new-/.test(location.hash), null, 10_000);
    await waitFor(
      page,
      () => window.weldpathViewer.jobChart()?.status === 'running' && window.weldpathViewer.jobChart().generations > 0,
      null,
      10_000,
    );
    await waitFor(page, () => window.weldpathViewer.jobChart()?.result === true, null, 20_000);
    const chart = await page.evaluate(() => window.weldpathViewer.jobChart());
    assert.equal(chart.status, 'succeeded');
    assert.equal(chart.generations, LIVE_GENERATIONS + 1);
    assert.equal(chart.heatmapColumns, LIVE_GENERATIONS + 1);
    // The mock dropped the first stream after 5 events: the viewer reconnected with Last-Event-ID.
    const id = decodeURIComponent((await page.evaluate(() => location.hash)).split('/')[2]);
    const conns = server.sseConnections.filter((c) => c.job === id);
    assert.ok(conns.length >= 2, `reconnected (${JSON.stringify(conns)})`);
    assert.match(String(conns[1].lastEventId), /^\d+$/, 'Last-Event-ID sent on reconnect');
    assert.deepEqual(errors, []);
    await page.close();
  },
);

test('static mode: cancel a running job from the job page', { skip: !STATIC && 'static mode only' }, async () => {
  const job = await http('/v1/jobs', { method: 'POST', body: { layout_id: 'lay-1', parameters: {} } });
  const { page, errors } = await open(`${base}/viewer#/jobs/${job.id}`);
  await waitFor(page, () => window.weldpathViewer.jobChart()?.status === 'running', null, 10_000);
  await page.click('#cancel-job');
  await waitFor(
    page,
    () => window.weldpathViewer.jobChart()?.status === 'cancelled' && window.weldpathViewer.jobChart().result,
    null,
    10_000,
  );
  assert.equal(await page.locator('#play-best').count(), 1, 'a cancelled job can still be played');
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'static mode: robust job Pareto scatter, click plays a schedule with gaps',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const { page, errors } = await open(`${base}/viewer#/jobs/${server.jobs.robust}`);
    await waitFor(page, () => window.weldpathViewer.jobChart()?.paretoPoints > 0, null, 20_000);
    const chart = await page.evaluate(() => window.weldpathViewer.jobChart());
    assert.ok(chart.fronts > 0, 'per-generation fronts');
    await page.evaluate(() => {
      const s = document.getElementById('front-slider');
      s.value = '5';
      s.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await frames(page);
    await shootFull(page, 'job-robust.png');
    // Click the third final point: its position comes from the hook, not from pixels.
    await page.locator('#pareto-canvas').scrollIntoViewIfNeeded();
    const points = await page.evaluate(() => window.weldpathViewer.paretoScreenPoints());
    const box = await page.locator('#pareto-canvas').boundingBox();
    assert.ok(box && points.length > 2, 'final front drawn');
    // The named schedules are marked in the table; the primary play button opens the knee.
    assert.equal(await page.locator('table.front tr[data-role="knee"]').getAttribute('data-schedule'), '2');
    assert.equal(await page.locator('table.front tr[data-role="fastest"]').getAttribute('data-schedule'), '0');
    assert.equal(await page.locator('table.front tr[data-role="most robust"]').getAttribute('data-schedule'), '5');
    assert.match(await page.locator('#play-best').innerText(), /knee \(#2\)/);
    assert.equal(
      await page.locator('table.front tr[data-schedule="5"] a.compare-link').getAttribute('href'),
      `#/jobs/${server.jobs.robust}/compare/2/5`,
      'two front schedules can be compared',
    );
    assert.match(await page.locator('table.front th', { hasText: 'added wait' }).getAttribute('title'), /wait less/);
    // Schedule 2 deadlocks in 18 % of the drift scenarios: playing it asks first. Declined, nothing happens.
    page.once('dialog', (d) => d.dismiss());
    await page.mouse.click(box.x + points[2].x, box.y + points[2].y);
    await frames(page);
    assert.doesNotMatch(await page.evaluate(() => location.hash), /schedules/);
    let asked = '';
    page.once('dialog', (d) => {
      asked = d.message();
      d.accept();
    });
    await page.mouse.click(box.x + points[2].x, box.y + points[2].y);
    await waitFor(page, () => /\/schedules\/2\/play$/.test(location.hash), null, 5_000);
    assert.match(asked, /18\.0 %/);
    await waitFor(page, () => window.weldpathViewer.tableDrawn(), null, 20_000);
    const gaps = await page.evaluate(() => window.weldpathViewer.ganttGaps());
    assert.equal(gaps.shown, true, 'gaps are shown for robust schedules');
    // Per-region view: the region of the smallest gap is in focus, its gaps as bars.
    assert.notEqual(gaps.focus, null);
    const regionGaps = trace.gaps.filter((g) => g.region === trace.gaps.reduce((m, g2) => (g2.gap < m.gap ? g2 : m)).region);
    assert.equal(gaps.bars, regionGaps.length, 'a bar per gap of the focused region');
    const other = await page.locator('#gap-region option').nth(1).getAttribute('value');
    await page.selectOption('#gap-region', other);
    assert.equal((await page.evaluate(() => window.weldpathViewer.ganttGaps())).focus, Number(other));
    await slide(page, trace.summary.makespan * 0.3);
    await page.screenshot({ path: path.join(SHOTS, 'playback-robust.png') });
    assert.deepEqual(errors, []);
    await page.close();
  },
);

test(
  'static mode: the API token is asked once and sent with every request, SSE included',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const tracePath = path.resolve(
      process.env.WELDPATH_SAMPLE_TRACE || path.join(REPO, 'target/browser/trans-panel.trace.json'),
    );
    const authed = await startStaticServer({
      dir: path.resolve(process.env.WELDPATH_STATIC_DIR),
      tracePath,
      token: 'sekret',
      runningGenerations: 10,
    });
    try {
      const page = await context.newPage();
      const errors = [];
      page.on('console', (m) => m.type() === 'error' && !/status of 401/.test(m.text()) && errors.push(m.text()));
      page.on('pageerror', (e) => errors.push(e.message));
      await page.goto(`${authed.url}/viewer#/jobs`);
      await page.waitForSelector('#token-dialog[open]');
      await page.fill('#token-input', 'sekret');
      await page.press('#token-input', 'Enter');
      await waitFor(page, () => window.weldpathViewer.jobsListed() > 0, null, 10_000);
      assert.equal(await page.evaluate(() => sessionStorage.getItem('weldpath.apiToken')), 'sekret');
      let unauthorized = 0;
      page.on('response', (r) => r.status() === 401 && unauthorized++);
      await page.evaluate((id) => {
        location.hash = `#/jobs/${id}`;
      }, authed.jobs.running);
      await waitFor(page, () => window.weldpathViewer.jobChart()?.result === true, null, 20_000);
      assert.equal(unauthorized, 0, 'no 401 once the token is known');
      assert.equal(await page.locator('#token-dialog[open]').count(), 0);
      assert.deepEqual(errors, []);
      await page.close();
    } finally {
      await authed.close();
    }
  },
);

test('frame times: trans-panel playback at 1366x768', async () => {
  const url = mode === 'static' ? `${base}/index.html#/file` : `${base}/viewer#/file`;
  const { page, errors } = await open(url);
  await page.setViewportSize(VIEWPORT);
  await page.evaluate((t) => window.weldpathViewer.loadTrace(t), frameTrace);
  await waitFor(page, () => window.weldpathViewer.tableDrawn());
  await page.evaluate(() => {
    // Count the browser's animation frames too: the draw times above only
    // cover the JS side, the frame rate shows that painting kept up.
    window.__frames = { n: 0, t0: performance.now(), on: true };
    const count = () => {
      if (!window.__frames.on) return;
      window.__frames.n++;
      requestAnimationFrame(count);
    };
    requestAnimationFrame(count);
    window.weldpathViewer.setSpeed(200);
    window.weldpathViewer.play();
  });
  await page.waitForTimeout(5000);
  const { times, fps } = await page.evaluate(() => {
    window.weldpathViewer.pause();
    window.__frames.on = false;
    return {
      times: window.weldpathViewer.frameTimes(),
      fps: (window.__frames.n * 1000) / (performance.now() - window.__frames.t0),
    };
  });
  const sorted = [...times].sort((x, y) => x - y);
  /** Nearest-rank quantile. */
  const rank = (q) => sorted[Math.max(0, Math.ceil(q * sorted.length) - 1)];
  const report = {
    p95_ms: rank(0.95),
    p50_ms: rank(0.5),
    max_ms: sorted[sorted.length - 1],
    mean_ms: sorted.reduce((s, v) => s + v, 0) / sorted.length,
    frames: sorted.length,
    fps: Math.round(fps * 10) / 10,
    trace: frameTrace.cell?.name,
    robots: frameTrace.cell?.robots?.length,
    welds: frameTrace.cell?.welds?.length,
    motions: frameTrace.motions?.length,
    viewport: VIEWPORT,
    speed: 200,
    mode,
    chromium: context.browser()?.version() ?? null,
    measured_at: new Date().toISOString(),
  };
  await writeFile(path.join(SHOTS, 'frame-times.json'), `${JSON.stringify(report, null, 2)}\n`);
  console.log(
    `# frame times: p95 ${report.p95_ms.toFixed(2)} ms, p50 ${report.p50_ms.toFixed(2)} ms, max ${report.max_ms.toFixed(2)} ms over ${report.frames} frames, ${report.fps} fps (${report.trace})`,
  );
  assert.ok(times.length >= 100, `enough frames recorded (${times.length})`);
  assert.ok(report.frames > 0, 'frames were recorded during playback');
  if (FRAME_LIMIT !== null) {
    assert.ok(report.p95_ms < FRAME_LIMIT, `p95 frame time ${report.p95_ms.toFixed(2)} ms < ${FRAME_LIMIT} ms`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

/** Opens the naive plan's playback: the job's baseline page (server) or file mode (static). */
async function openNaive() {
  if (mode === 'server') {
    const o = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}/baseline/play`);
    await waitFor(o.page, () => window.weldpathViewer.tableDrawn());
    return o;
  }
  const o = await open(`${base}/viewer#/file`);
  await o.page.evaluate((t) => window.weldpathViewer.loadTrace(t), naive);
  await waitFor(o.page, () => window.weldpathViewer.tableDrawn());
  return o;
}

test('the viewer is served under the strict CSP, every module with no-cache and an ETag', async () => {
  const res = await fetch(`${base}/viewer`);
  const csp = res.headers.get('content-security-policy');
  // The static mock sends the strictest policy the viewer must work under (so every other test
  // runs under it); the service, once its security middleware sends one, must allow no less than
  // the viewer needs and no inline or foreign script.
  if (mode === 'static') assert.equal(csp, VIEWER_CSP);
  else if (csp) {
    const directives = Object.fromEntries(
      csp
        .split(';')
        .map((d) => d.trim().split(/\s+/))
        .filter((d) => d[0])
        .map(([k, ...v]) => [k, v]),
    );
    assert.deepEqual(directives['script-src'] ?? directives['default-src'], ["'self'"], `script-src in ${csp}`);
    for (const src of ["'self'", 'data:', 'blob:']) assert.ok(directives['img-src']?.includes(src), `img-src ${src}`);
    assert.ok((directives['connect-src'] ?? directives['default-src']).includes("'self'"), 'connect-src');
  }
  const mod = await fetch(`${base}/viewer/views/events.js`);
  assert.equal(mod.status, 200);
  assert.match(mod.headers.get('content-type'), /^text\/javascript/);
  assert.equal(mod.headers.get('cache-control'), 'no-cache');
  if (mode === 'server') {
    const etag = mod.headers.get('etag');
    assert.ok(etag, 'an ETag');
    const again = await fetch(`${base}/viewer/views/events.js`, { headers: { 'If-None-Match': etag } });
    assert.equal(again.status, 304);
  }
});

test('events: the naive plan lists its 34 waits and 3 deadlocks; clicking the third deadlock seeks to it', async () => {
  const { page, errors } = await openNaive();
  const waits = naive.motions.filter((m) => m.wait_before > 0).length;
  assert.equal(waits, 34, 'the naive trans-panel plan waits 34 times');
  assert.equal(naive.deadlocks.length, 3);
  await page.click('#tab-events-button');
  assert.equal(await page.locator('#event-list .ev-wait').count(), 34);
  assert.equal(await page.locator('#event-list .ev-deadlock').count(), 3);
  assert.equal(await page.locator('.slider-marks .mark').count(), 37, 'a slider mark per event');
  const third = [...naive.deadlocks].sort((a, b) => a.time - b.time)[2];
  await page.locator('#event-list .ev-deadlock button').nth(2).click();
  await frames(page);
  const t = await page.evaluate(() => window.weldpathViewer.currentTime());
  assert.ok(Math.abs(t - third.time) < 0.01, `seeks to the third deadlock at ${third.time} (got ${t})`);
  const states = await page.evaluate(() => window.weldpathViewer.robotStates());
  assert.equal(states[third.robot].deadlock, true, `${third.robot} is shown deadlocked`);
  assert.equal(await page.locator('#event-list .ev.current.ev-deadlock').count(), 1, 'the list marks it');
  // Filter: deadlocks only.
  await page.click('.ev-filters button[data-filter=deadlock]');
  assert.equal(await page.locator('#event-list .ev').count(), 3);
  await page.screenshot({ path: path.join(SHOTS, 'events.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('bottleneck: the robot whose completion equals the makespan is marked on the panel and the state table', async () => {
  const { page, errors } = await openNaive();
  const last = naive.summary.robots.filter((r) => r.completion_time === naive.summary.makespan).map((r) => r.id);
  assert.equal(last.length, 1, 'one robot finishes at the makespan');
  assert.deepEqual((await page.evaluate(() => window.weldpathViewer.traceSummary())).bottleneck, last);
  assert.equal(await page.locator('.robot-states tr.bottleneck').count(), 1);
  assert.match(await page.locator('.robot-states tr.bottleneck').innerText(), new RegExp(`★ ${last[0]}\\b`));
  await page.click('#tab-robots-button');
  const rows = page.locator('#robot-panel tr.bottleneck');
  assert.equal(await rows.count(), 1);
  assert.equal(await rows.getAttribute('data-robot'), last[0]);
  assert.equal(await page.locator('#robot-panel tbody tr').count(), naive.cell.robots.length, 'every robot has a bar');
  assert.match(await page.locator('#bottleneck').innerText(), new RegExp(last[0]));
  await page.screenshot({ path: path.join(SHOTS, 'robots.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

test('robot sheet: one section per robot, printed as A4 PDF with one page per robot, and as CSV', async () => {
  let page;
  let errors;
  if (mode === 'server') {
    ({ page, errors } = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}/sheet`));
  } else {
    ({ page, errors } = await openNaive());
    await page.click('#open-sheet');
  }
  const tr = mode === 'server' ? trace : naive;
  await waitFor(page, () => window.weldpathViewer.sheetSections().length > 0);
  const sections = await page.evaluate(() => window.weldpathViewer.sheetSections());
  assert.deepEqual(
    sections.map((s) => s.robot),
    tr.cell.robots.map((r) => r.id),
  );
  const welds = sections.reduce((n, s) => n + s.welds, 0);
  assert.equal(welds, tr.cell.welds.length, 'every weld once');
  for (const s of sections)
    assert.equal(s.welds, tr.summary.robots.find((r) => r.id === s.robot).welds, `${s.robot}'s weld count`);
  await page.screenshot({ path: path.join(SHOTS, 'sheet.png') });
  const pdf = await page.pdf({ format: 'A4', printBackground: true });
  await writeFile(path.join(SHOTS, 'robot-sheet.pdf'), pdf);
  const pages = (pdf.toString('latin1').match(/\/Type\s*\/Page[^s]/g) || []).length;
  assert.equal(pages, sections.length, 'a page per robot');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#sheet-csv')]);
  const csv = await readFile(await download.path(), 'utf8');
  assert.equal(csv.trim().split('\n').length - 1, tr.cell.welds.length, 'a CSV row per weld');
  assert.deepEqual(errors, []);
  await page.close();
});

test('keyboard: the file input is reachable by Tab, ? shows the shortcuts, Space presses a focused button', async () => {
  const { page, errors } = await openNaive();
  if (mode === 'static') {
    let reached = false;
    await page.focus('body');
    for (let i = 0; i < 12 && !reached; i++) {
      await page.keyboard.press('Tab');
      reached = await page.evaluate(() => document.activeElement?.id === 'trace-file');
    }
    assert.ok(reached, 'Tab reaches the Open… file input');
    await page.evaluate(() => document.activeElement.blur());
  }
  await page.keyboard.press('?');
  assert.equal(await page.locator('#help-overlay').isVisible(), true);
  await page.keyboard.press('Escape');
  assert.equal(await page.locator('#help-overlay').isVisible(), false);
  await page.evaluate(() => window.weldpathViewer.setTime(0));
  await page.focus('#next-deadlock');
  await page.keyboard.press(' ');
  await frames(page);
  const t = await page.evaluate(() => window.weldpathViewer.currentTime());
  const first = Math.min(...naive.deadlocks.map((d) => d.time));
  assert.ok(Math.abs(t - first) < 0.01, `Space pressed "Next deadlock" (t = ${t})`);
  assert.equal(await page.evaluate(() => window.weldpathViewer.isPlaying()), false, 'and did not start playback');
  await page.keyboard.press('End');
  assert.equal(await page.evaluate(() => window.weldpathViewer.currentTime()), naive.summary.makespan);
  await page.keyboard.press('Home');
  assert.equal(await page.evaluate(() => window.weldpathViewer.currentTime()), 0);
  await page.keyboard.press('w');
  const firstWait = Math.min(...naive.motions.filter((m) => m.wait_before > 0).map((m) => m.start - m.wait_before));
  assert.ok(Math.abs((await page.evaluate(() => window.weldpathViewer.currentTime())) - firstWait) < 0.01, 'w: next wait');
  assert.match(await page.locator('#status-line').innerText(), /wait at/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('file mode warns about a broken trace: truncated motions, unknown region, summary mismatch', async () => {
  const { page, errors } = await open(`${base}/viewer#/file`);
  const broken = structuredClone(naive);
  broken.motions = broken.motions.slice(0, Math.floor(broken.motions.length / 2));
  broken.occupancy[0].region = 'B999';
  const s = await page.evaluate((t) => window.weldpathViewer.loadTrace(t), broken);
  assert.ok(s.warnings.some((w) => /no weld motion/.test(w)), s.warnings.join(' | '));
  assert.ok(s.warnings.some((w) => /B999/.test(w)));
  assert.ok(s.warnings.some((w) => /makespan/.test(w)));
  assert.ok((await page.locator('#trace-warnings li').count()) >= 3);
  const old = { ...naive, version: 1 };
  const err = await page.evaluate((t) => {
    try {
      window.weldpathViewer.loadTrace(t);
      return null;
    } catch (e) {
      return String(e.message);
    }
  }, old);
  assert.match(err, /version 1 trace/);
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'compare: the result against its baseline on one clock, both makespans and their difference from POST /v1/simulate/compare',
  { skip: STATIC && 'server mode only (the mock has no simulator)' },
  async () => {
    const result = await http(`/v1/jobs/${encodeURIComponent(jobId)}/result`);
    const { page, errors } = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}/compare`);
    await waitFor(page, () => window.weldpathViewer.compareState()?.comparison?.source === 'server', null, 30_000);
    const st = await page.evaluate(() => window.weldpathViewer.compareState());
    assert.deepEqual(st.makespans, [result.baseline.makespan, result.makespan]);
    const [a, b] = st.comparison.summaries;
    assert.equal(a.makespan, result.baseline.makespan);
    assert.equal(b.makespan, result.makespan);
    assert.ok(Math.abs(st.comparison.differences.makespan - (result.makespan - result.baseline.makespan)) < 1e-9);
    const row = await page.locator('#compare-figures tr[data-figure=makespan]').innerText();
    for (const v of [a.makespan, b.makespan]) assert.ok(row.includes(v.toFixed(1)), `${row} shows ${v.toFixed(1)}`);
    assert.ok(row.includes(Math.abs(b.makespan - a.makespan).toFixed(1)), `${row} shows the difference`);
    // One clock: seeking moves both plans.
    await page.evaluate(() => {
      const s = document.getElementById('compare-slider');
      s.value = '900';
      s.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await frames(page);
    const after = await page.evaluate(() => window.weldpathViewer.compareState());
    assert.deepEqual(after.times, [900, 900]);
    await page.screenshot({ path: path.join(SHOTS, 'compare.png') });
    // Frame time of the compare page (both plans drawn per frame) at 1366×768: a benchmark figure.
    await sideBySideFrameTimes(page, 'compare');
    assert.deepEqual(errors, []);
    await page.close();

    // File mode: the same two traces from two files.
    const f = await open(`${base}/viewer#/file/compare`);
    const fst = await f.page.evaluate(([x, y]) => window.weldpathViewer.loadCompare(x, y), [naive, trace]);
    assert.deepEqual(fst.makespans, [naive.summary.makespan, trace.summary.makespan]);
    assert.equal(fst.comparison.source, 'traces');
    assert.ok(Math.abs(fst.comparison.differences.makespan - (trace.summary.makespan - naive.summary.makespan)) < 1e-9);
    assert.deepEqual(f.errors, []);
    await f.page.close();
  },
);

test(
  'standalone file: weldpath viewer --out opens through file:// and plays a trace file',
  { skip: !process.env.WELDPATH_STANDALONE && 'set WELDPATH_STANDALONE to the file `weldpath viewer --out` wrote' },
  async () => {
    const file = path.resolve(process.env.WELDPATH_STANDALONE);
    const tracePath = path.join(SHOTS, 'standalone-input.trace.json');
    await writeFile(tracePath, JSON.stringify(naive));
    const page = await context.newPage();
    const errors = [];
    page.on('console', (m) => m.type() === 'error' && errors.push(`console: ${m.text()}`));
    page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
    const requests = [];
    page.on('request', (r) => requests.push(r.url()));
    await page.goto(`file://${file}`);
    await page.waitForFunction(() => Boolean(window.weldpathViewer));
    assert.equal(await page.evaluate(() => location.hash), '#/file', 'file mode only');
    await page.setInputFiles('#trace-file', tracePath);
    await waitFor(page, () => window.weldpathViewer.tableDrawn());
    const summary = await page.evaluate(() => window.weldpathViewer.traceSummary());
    assert.equal(summary.waits, 34);
    assert.equal(summary.deadlocks, 3);
    await page.click('#next-deadlock');
    assert.ok((await page.evaluate(() => window.weldpathViewer.currentTime())) > 0);
    assert.deepEqual(
      requests.filter((u) => !u.startsWith('file:') && !u.startsWith('data:')),
      [],
      'no request leaves the file',
    );
    await page.screenshot({ path: path.join(SHOTS, 'standalone.png') });
    assert.deepEqual(errors, []);
    await page.close();
  },
);

test('a wrong job id: the 404 is shown, the charts stop waiting and nothing can be downloaded', async () => {
  const { page, errors } = await open(`${base}/viewer#/jobs/no-such-job/play`);
  await waitFor(page, () => document.querySelector('.error-box') !== null);
  assert.match(await page.locator('.error-box').first().innerText(), /404/);
  for (const b of await page.locator('.page-head button').all()) assert.equal(await b.isDisabled(), true);
  await page.evaluate(() => {
    location.hash = '#/jobs/no-such-job';
  });
  await waitFor(page, () => document.querySelector('.chart.unavailable') !== null);
  assert.equal(await page.evaluate(() => window.weldpathViewer.jobChart().generations), 0);
  // The browser logs the 404 responses themselves; nothing else may be logged.
  assert.deepEqual(
    errors.filter((e) => !/status of 404/.test(e)),
    [],
  );
  await page.close();
});

test('downloads: the plan the trace executes, and PNGs of the table and the Gantt at the current time', async () => {
  const { page, errors } = await openNaive();
  await page.evaluate(() => window.weldpathViewer.setTime(1225.2));
  const [planDl] = await Promise.all([page.waitForEvent('download'), page.click('#download-plan')]);
  const plan = JSON.parse(await readFile(await planDl.path(), 'utf8'));
  const naivePlan = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.plan.json'), 'utf8'));
  assert.deepEqual(plan.sequences, naivePlan.sequences, 'the downloaded plan is the naive plan');
  for (const id of ['#png-table', '#png-gantt']) {
    const [dl] = await Promise.all([page.waitForEvent('download'), page.click(id)]);
    const bytes = await readFile(await dl.path());
    assert.deepEqual([...bytes.subarray(0, 8)], [137, 80, 78, 71, 13, 10, 26, 10], `${id} is a PNG`);
    assert.match(dl.suggestedFilename(), /-1225s\.png$/);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'static mode: a server that went away is named as such, not as "Failed to fetch"',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const gone = await startStaticServer({
      dir: path.resolve(process.env.WELDPATH_STATIC_DIR),
      tracePath: path.resolve(process.env.WELDPATH_SAMPLE_TRACE || path.join(REPO, 'target/browser/trans-panel.trace.json')),
    });
    const page = await context.newPage();
    const errors = [];
    page.on('console', (m) => m.type() === 'error' && !/ERR_CONNECTION_REFUSED/.test(m.text()) && errors.push(m.text()));
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(`${gone.url}/viewer#/jobs`);
    await waitFor(page, () => window.weldpathViewer.jobsListed() > 0, null, 10_000);
    await gone.close();
    // The list polls every 2 s.
    await waitFor(page, () => /cannot be reached/.test(document.querySelector('.list-msg')?.textContent ?? ''), null, 10_000);
    assert.doesNotMatch(await page.locator('.list-msg strong').innerText(), /Failed to fetch/);
    assert.deepEqual(errors, []);
    await page.close();
  },
);

/** The trace of the deadlock-free best trans-panel plan, with its interlocks; null when there is none. */
async function bestTrace() {
  if (mode === 'server') {
    const layout = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.json'), 'utf8'));
    const plan = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.best.plan.json'), 'utf8'));
    return http('/v1/simulate?trace=json', { method: 'POST', body: { layout, plan } });
  }
  const file = process.env.WELDPATH_BEST_TRACE;
  return file ? JSON.parse(await readFile(path.resolve(file), 'utf8')) : null;
}

test('interlocks: the robot in focus gets arrows from the releasing step to the waiting step, in the Gantt and on the table', async (t) => {
  const best = await bestTrace();
  if (!best) return t.skip('set WELDPATH_BEST_TRACE in static mode');
  assert.equal(best.execution, 'free');
  assert.ok(best.interlocks.length > 0, 'the deadlock-free plan carries its program');
  const { page, errors } = await open(mode === 'static' ? `${base}/index.html#/file` : `${base}/viewer#/file`);
  const summary = await page.evaluate((tr) => window.weldpathViewer.loadTrace(tr), best);
  assert.equal(summary.interlocks, best.interlocks.length);
  await waitFor(page, () => window.weldpathViewer.tableDrawn());
  // The bottleneck is in focus first; every interlock it waits for or releases is an arrow.
  const first = await page.evaluate(() => window.weldpathViewer.interlockArrows());
  const bottleneck = best.robots.find((r) => r.bottleneck).id;
  assert.equal(first.focus, bottleneck);
  const touching = (id) => best.interlocks.filter((l) => l.robot === id || l.wait_for.robot === id).length;
  assert.equal(first.gantt, touching(bottleneck));
  // The robot that waits for the most interlocks.
  const counts = {};
  for (const l of best.interlocks) counts[l.robot] = (counts[l.robot] ?? 0) + 1;
  const busy = Object.entries(counts).sort((a, b) => b[1] - a[1])[0][0];
  await page.selectOption('#interlock-robot', { label: `${busy} (${counts[busy]})` });
  await frames(page);
  const chosen = await page.evaluate(() => window.weldpathViewer.interlockArrows());
  assert.equal(chosen.focus, busy);
  assert.equal(chosen.gantt, touching(busy));
  // Each Gantt arrow has a tooltip naming the waiting and the releasing robot; hovering one shows it.
  assert.equal(chosen.ganttTips.length, chosen.gantt);
  for (const tip of chosen.ganttTips) assert.match(tip.text, /^interlock: R\d+ step \d+ waits for R\d+ step \d+ at [\d.]+ %\nreleased /);
  assert.ok(chosen.ganttTips.every((tip) => tip.text.includes(busy)), 'every arrow touches the robot in focus');
  const inView = chosen.ganttTips.find((tip) => tip.x > 60 && tip.y > 20);
  if (inView) {
    const box = await page.locator('#gantt-canvas').boundingBox();
    await page.mouse.move(box.x + inView.x, box.y + inView.y);
    const tooltip = page.locator('.gantt-wrap .tooltip');
    await tooltip.waitFor({ state: 'visible', timeout: 5000 });
    assert.equal(await tooltip.innerText(), inView.text);
    await page.mouse.move(0, 0);
  }
  // On the table: the arrows of the robot's next step with interlocks, just before it starts.
  const starts = [...new Set(best.interlocks.filter((l) => l.robot === busy).map((l) => l.start))].sort((a, b) => a - b);
  // Every interlock of the step is an arrow, also between robots closer than a robot square (a bow).
  let shown = 0;
  for (const [k, start] of starts.entries()) {
    if (k > 0 && starts[k - 1] >= start - 0.5) continue;
    await slide(page, Math.max(0, start - 0.5));
    const a = await page.evaluate(() => window.weldpathViewer.interlockArrows());
    const expected = best.interlocks.filter((l) => l.robot === busy && l.start === start).length;
    assert.equal(a.table, expected, `one arrow per interlock of ${busy}'s step at ${start} s`);
    shown += 1;
    if (shown >= 5) break;
  }
  assert.ok(shown > 0, `the table shows ${busy}'s interlocks before its steps`);
  // The bow between close robots: it starts and ends on the squares' top edges and bulges above both.
  const bow = await page.evaluate(async (url) => (await import(url)).bowArrow(100, 100, 108, 104, 15), `${base}/viewer/views/table.js`);
  assert.deepEqual(bow, [92.5, 85, 104, 55, 115.5, 89]);
  const loop = await page.evaluate(async (url) => (await import(url)).bowArrow(50, 50, 50, 50, 10), `${base}/viewer/views/table.js`);
  assert.ok(loop[0] < loop[4] && loop[3] < loop[1], `robots at one spot get a loop: ${loop}`);
  await page.screenshot({ path: path.join(SHOTS, 'viewer-interlocks.png') });
  // None in focus: no arrows.
  await page.selectOption('#interlock-robot', '');
  await frames(page);
  const none = await page.evaluate(() => window.weldpathViewer.interlockArrows());
  assert.deepEqual([none.focus, none.gantt, none.table], [null, 0, 0]);
  // The naive plan deadlocks nominally: no program, no choice of robot.
  await page.evaluate((tr) => window.weldpathViewer.loadTrace(tr), naive);
  assert.equal(await page.locator('#interlock-robot').isVisible(), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test(
  'drift playback: one scenario free-running and interlocked on one clock, deadlocks and interlock waits marked',
  { skip: STATIC && 'server mode only (the mock has no simulator)' },
  async () => {
    const layout = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.json'), 'utf8'));
    const plan = JSON.parse(await readFile(path.join(REPO, 'examples/trans-panel.best.plan.json'), 'utf8'));
    // The first scenario at ±10 % in which the free-running cell deadlocks.
    let doc = null;
    for (let s = 0; s < 20 && !doc; s++) {
      const d = await http(`/v1/drift?scenario=${s}&samples=500`, { method: 'POST', body: { layout, plan } });
      if (d.free.summary.deadlocks > 0) doc = d;
    }
    assert.ok(doc, 'a scenario with a free-running deadlock');
    const { page, errors } = await open(`${base}/viewer#/file/drift`);
    const st = await page.evaluate((d) => window.weldpathViewer.loadDrift(d), doc);
    assert.deepEqual(st.drift.executions, ['free', 'interlocked']);
    assert.deepEqual(st.makespans, [doc.free.summary.makespan, doc.interlocked.summary.makespan]);
    const kinds = (tr) => {
      const c = {};
      for (const e of tr.events) c[e.kind] = (c[e.kind] ?? 0) + 1;
      return c;
    };
    assert.deepEqual(st.drift.events, [kinds(doc.free), kinds(doc.interlocked)]);
    assert.ok(st.drift.events[0].deadlock > 0 && !st.drift.events[1].deadlock, 'only the free-running side deadlocks');
    assert.ok(st.drift.events[1].interlock_wait > 0, 'the interlocked side lists its interlock waits');
    assert.equal(st.drift.interlocks[1], doc.interlocked.interlocks.length);
    // The figures: this scenario and the Monte Carlo p95 and P(deadlock) of both executions.
    const p95 = await page.locator('[data-drift=p95-interlocked]').innerText();
    assert.ok(p95.includes(doc.figures.interlocked.p95_makespan.toFixed(1)), p95);
    assert.equal(await page.locator('[data-drift=p-deadlock-interlocked]').innerText(), '0.0 %');
    assert.equal(await page.locator('[data-drift=deadlocks-free]').innerText(), String(doc.free.summary.deadlocks));
    // B's event list has an interlock-wait filter with the count.
    const filter = await page.locator('.compare-col[data-side=b] [data-filter=interlock_wait]').innerText();
    assert.equal(filter, `interlock waits ${kinds(doc.interlocked).interlock_wait}`);
    // One clock: seeking to the first deadlock moves both sides there.
    const dl = doc.free.events.find((e) => e.kind === 'deadlock');
    await page.evaluate((v) => {
      const s = document.getElementById('compare-slider');
      s.value = String(v);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    }, dl.time);
    await frames(page);
    const after = await page.evaluate(() => window.weldpathViewer.compareState());
    assert.equal(after.times[0], after.times[1], 'both sides at one time');
    assert.ok(Math.abs(after.times[0] - dl.time) < 1e-6, `at the deadlock (${after.times[0]} vs ${dl.time})`);
    await page.screenshot({ path: path.join(SHOTS, 'viewer-drift.png') });
    // Frame time of the drift page (both executions drawn per frame) at 1366×768: a benchmark figure.
    await sideBySideFrameTimes(page, 'drift');
    assert.deepEqual(errors, []);
    await page.close();

    // From the job: its best plan's scenario 2, or the reason it has none.
    const res = await fetch(`${base}/v1/jobs/${encodeURIComponent(jobId)}/drift?scenario=2&samples=50`, {
      headers: TOKEN ? { Authorization: `Bearer ${TOKEN}` } : {},
    });
    const j = await open(`${base}/viewer#/jobs/${encodeURIComponent(jobId)}/drift?scenario=2&samples=50`);
    if (res.ok) {
      const body = await res.json();
      await waitFor(j.page, () => window.weldpathViewer.compareState()?.drift != null);
      const js = await j.page.evaluate(() => window.weldpathViewer.compareState());
      assert.equal(js.drift.scenario, 2);
      assert.deepEqual(js.makespans, [body.free.summary.makespan, body.interlocked.summary.makespan]);
      // "Next scenario" plays scenario 3.
      await j.page.click('#drift-next');
      await waitFor(j.page, () => window.weldpathViewer.compareState()?.drift?.scenario === 3);
    } else {
      assert.equal(res.status, 409);
      await j.page.locator('.error-box, .err, [role=alert]').first().waitFor({ timeout: 30_000 });
      const text = await j.page.locator('#app').innerText();
      assert.ok(text.includes('deadlock'), `the page says why there is no drift playback: ${text.slice(0, 300)}`);
    }
    await j.page.close();
  },
);

/** Static mode: the mock drift document's interlocked side (the best plan's trace when given). */
async function driftTrace() {
  return JSON.parse(await readFile(path.resolve(process.env.WELDPATH_BEST_TRACE ?? process.env.WELDPATH_SAMPLE_TRACE), 'utf8'));
}

test(
  'static mode: the quality panel computes the interlocked p95 of a front schedule from its drift route',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const { page, errors } = await open(`${base}/viewer#/jobs/${server.jobs.robust}/schedules/2/play`);
    await page.locator('#interlocked-p95').waitFor({ timeout: 20_000 });
    const asked = server.driftRequests.length;
    await page.click('#interlocked-p95');
    const figure = page.locator('[data-q=interlocked-p95]');
    await figure.waitFor({ timeout: 20_000 });
    await waitFor(page, () => /\d s$/.test(document.querySelector('[data-q=interlocked-p95]')?.textContent ?? ''));
    // The mock's interlocked p95: the drift trace's makespan × 1.04.
    const best = await driftTrace();
    assert.equal(await figure.innerText(), `${(best.summary.makespan * 1.04).toFixed(1)} s`);
    assert.match(await figure.getAttribute('title'), /interlocked execution .* over 500 drift scenarios of seed 1/);
    const requests = server.driftRequests.slice(asked);
    assert.equal(requests.length, 1, 'one drift request');
    assert.match(requests[0], new RegExp(`^/v1/jobs/${server.jobs.robust}/schedules/2/drift\\?`));
    assert.match(requests[0], /samples=500/);
    assert.equal(await page.locator('#interlocked-p95').count(), 0, 'the button gives way to the figure');
    assert.deepEqual(errors, []);
    await page.close();
  },
);

test(
  'static mode: the drift page plays a job scenario on one clock and "Next scenario" asks for the next one',
  { skip: !STATIC && 'static mode only' },
  async () => {
    const { page, errors } = await open(`${base}/viewer#/jobs/${server.jobs.done}/drift?scenario=2&samples=50`);
    await waitFor(page, () => window.weldpathViewer.compareState()?.drift?.scenario === 2, null, 20_000);
    const st = await page.evaluate(() => window.weldpathViewer.compareState());
    assert.deepEqual(st.drift.executions, ['free', 'interlocked']);
    assert.deepEqual(st.makespans, [trace.summary.makespan, (await driftTrace()).summary.makespan]);
    assert.equal(await page.locator('[data-drift=deadlocks-free]').innerText(), String(trace.summary.deadlocks));
    assert.equal(await page.locator('[data-drift=p-deadlock-interlocked]').innerText(), '0.0 %');
    assert.equal(await page.locator('[data-drift=p-deadlock-free]').innerText(), '25.0 %');
    assert.ok(server.driftRequests.at(-1).includes('scenario=2'), server.driftRequests.at(-1));
    await page.click('#drift-next');
    await waitFor(page, () => window.weldpathViewer.compareState()?.drift?.scenario === 3, null, 20_000);
    assert.ok(server.driftRequests.at(-1).includes('scenario=3'), server.driftRequests.at(-1));
    assert.ok(server.driftRequests.at(-1).startsWith(`/v1/jobs/${server.jobs.done}/drift?`));
    // One clock: a seek moves both executions.
    await page.evaluate(() => {
      const s = document.getElementById('compare-slider');
      s.value = '700';
      s.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await frames(page);
    const after = await page.evaluate(() => window.weldpathViewer.compareState());
    assert.deepEqual(after.times, [700, 700]);
    assert.deepEqual(errors, []);
    await page.close();
  },
);
