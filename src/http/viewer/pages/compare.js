// @ts-check
// Two plans side by side on one clock: two tables, two Gantts, the figures
// of both and their difference. From a job (its result against its baseline,
// or two front schedules) or from file mode (two trace files). With a stored
// layout the figures come from POST /v1/simulate/compare; otherwise from the
// two traces' own summaries, in the same shape.
import { api } from '../api/client.js';
import { DEFAULT_SPEED, SPEEDS } from '../constants.js';
import { planOf } from '../model/plan.js';
import { el, fill } from '../util/dom.js';
import { clamp, fmt, fmtClock, isNum, shortId } from '../util/num.js';
import { Player, recordFrame } from '../views/player.js';
import { errorBox } from '../views/widgets.js';
import { driftControls, driftFigures, driftParams, driftPath, driftQuery, readDrift } from './drift.js';
import { sourceName, sourceRoute, tracePath } from './source.js';

/**
 * A comparison in the shape of `POST /v1/simulate/compare`, from two summaries.
 *
 * @param {any} a
 * @param {any} b
 */
export function comparisonOf(a, b) {
  const d = (k) => (isNum(b[k]) && isNum(a[k]) ? b[k] - a[k] : null);
  return {
    summaries: [a, b],
    differences: {
      makespan: d('makespan'),
      deadlocks: d('deadlocks'),
      objective: d('objective'),
      total_wait: d('total_wait'),
      better: a.objective < b.objective ? 'a' : b.objective < a.objective ? 'b' : 'tie',
    },
    source: 'traces',
  };
}

/**
 * The figures table: plan a, plan b, b − a.
 *
 * @param {any} cmp a comparison
 * @param {[string, string]} names
 */
function figuresTable(cmp, names) {
  const [a, b] = cmp.summaries;
  const diff = cmp.differences;
  /** A signed difference with a class saying which way is better (lower is). */
  const signed = (v, digits, unit) =>
    el(
      'td',
      { class: `num ${isNum(v) && v < 0 ? 'good' : isNum(v) && v > 0 ? 'worse' : ''}`, 'data-diff': 'x' },
      isNum(v) ? `${v > 0 ? '+' : v < 0 ? '−' : '±'}${fmt(Math.abs(v), digits)}${unit}` : '—',
    );
  const pctOf = isNum(diff.makespan) && a.makespan > 0 ? (diff.makespan / a.makespan) * 100 : null;
  const row = (label, key, digits, unit) =>
    el(
      'tr',
      { 'data-figure': key },
      el('th', null, label),
      el('td', { class: 'num' }, `${fmt(a[key], digits)}${unit}`),
      el('td', { class: 'num' }, `${fmt(b[key], digits)}${unit}`),
      signed(diff[key], digits, unit),
    );
  return el(
    'table',
    { class: 'compare-figures', id: 'compare-figures' },
    el('thead', null, el('tr', null, el('th'), el('th', null, `A: ${names[0]}`), el('th', null, `B: ${names[1]}`), el('th', null, 'B − A'))),
    el(
      'tbody',
      null,
      row('makespan', 'makespan', 1, ' s'),
      row('deadlocks', 'deadlocks', 0, ''),
      row('objective J', 'objective', 1, ''),
      row('total wait', 'total_wait', 1, ' s'),
    ),
    el(
      'caption',
      null,
      `${isNum(pctOf) ? `B is ${fmt(Math.abs(pctOf))} % ${pctOf <= 0 ? 'faster' : 'slower'} than A. ` : ''}Lower J: ${diff.better === 'tie' ? 'tie' : diff.better.toUpperCase()}. Figures from ${cmp.source === 'server' ? 'POST /v1/simulate/compare' : 'the two traces'}.`,
    ),
  );
}

/**
 * The compare page; with `drift`, the drift playback: one scenario of a
 * plan free-running (A) and interlocked (B).
 *
 * @param {HTMLElement} app
 * @param {{job: string | null, a: string | null, b: string | null, drift?: {schedule: string | null}}} spec
 *   for a job, a and b are schedules ('baseline', a front number, or null for
 *   the best plan); for a drift playback, the schedule played (null: the best plan)
 */
export function comparePage(app, spec) {
  const drift = spec.drift ?? null;
  const params = driftParams(location.hash);
  /** @type {any} the drift document shown */
  let driftDoc = null;
  const ctl = new AbortController();
  const msg = el('div');
  const figures = el('div', { class: 'compare-head' }, el('p', { class: 'muted' }, 'Loading both plans…'));
  const sources = [
    { job: spec.job, schedule: spec.a },
    { job: spec.job, schedule: spec.b },
  ];
  const names = /** @type {[string, string]} */ (
    drift ? ['free-running', 'interlocked'] : spec.job == null ? ['file A', 'file B'] : [sourceName(sources[0]), sourceName(sources[1])]
  );
  let time = 0;
  let playing = false;
  let speed = DEFAULT_SPEED;
  let raf = 0;
  let last = 0;
  let disposed = false;
  /** @type {any} */
  let comparison = null;
  const slider = el('input', { id: 'compare-slider', type: 'range', min: 0, max: 1, step: 'any', value: 0, 'aria-label': 'time of both plans' });
  const clock = el('span', { class: 'time-display', id: 'compare-time' }, '0:00');
  const playBtn = el('button', { id: 'compare-play', class: 'primary', onclick: () => (playing ? pause() : play()) }, '▶ Play');
  const speedSel = el(
    'select',
    { id: 'compare-speed', onchange: (e) => (speed = Number(e.target.value)) },
    SPEEDS.map((s) => el('option', { value: s, selected: s === DEFAULT_SPEED }, `${s}×`)),
  );
  slider.addEventListener('input', () => seek(parseFloat(slider.value)));
  const driven = { requestDraw: () => request(), onSeek: (t) => seek(t) };
  const cols = names.map((n, i) =>
    el('section', { class: 'compare-col', 'data-side': i ? 'b' : 'a' }, el('h3', null, `${i ? 'B' : 'A'}: ${n}`)),
  );
  const fileInputs =
    spec.job != null ? [] : (drift ? ['drift'] : ['a', 'b']).map((k) => el('input', { type: 'file', id: `compare-file-${k}`, accept: '.json,application/json' }));
  const driftSource = { job: spec.job, schedule: drift?.schedule ?? null };
  const title = drift
    ? spec.job == null
      ? 'Drift playback file'
      : `Job ${shortId(spec.job)} · ${sourceName(driftSource)} · drift scenario ${params.scenario}`
    : spec.job == null
      ? 'Compare two trace files'
      : `Job ${shortId(spec.job)} · compare`;
  app.append(
    el(
      'div',
      { class: 'page compare-page' },
      el(
        'div',
        { class: 'page-head compact' },
        el('h2', null, title),
        ...fileInputs.map((inp, i) => el('label', { class: 'button' }, drift ? 'Open drift playback…' : `Open ${i ? 'B' : 'A'}…`, inp)),
        spec.job != null ? el('a', { class: 'button', href: `#/jobs/${encodeURIComponent(spec.job)}` }, '← job') : null,
        msg,
      ),
      figures,
      el('div', { class: 'pl-controls' }, playBtn, speedSel, el('div', { class: 'slider-wrap' }, slider), clock),
      el('div', { class: 'compare-cols' }, cols),
    ),
  );
  const players = cols.map((c) => new Player(c, { driven }));
  const duration = () => Math.max(1, ...players.map((p) => p.model?.duration ?? 0));

  /** One frame for both plans: advance the shared clock, draw both, record the total. */
  function frame(now) {
    raf = 0;
    if (disposed) return;
    const t0 = performance.now();
    if (playing) {
      time += Math.min(0.25, Math.max(0, (now - last) / 1000)) * speed;
      last = now;
      if (time >= duration()) {
        time = duration();
        pause();
      }
    }
    for (const p of players) {
      p.syncTime(time);
      p.drawNow();
    }
    if (Math.abs(parseFloat(slider.value) - time) > 1e-9) slider.value = String(time);
    clock.textContent = `${fmtClock(time)} / ${fmtClock(duration())}`;
    recordFrame(performance.now() - t0);
    if (playing) request();
  }
  /** Schedules a frame. */
  function request() {
    if (!raf && !disposed) raf = requestAnimationFrame(frame);
  }
  /** Sets the shared time. */
  function seek(t) {
    time = clamp(t, 0, duration());
    request();
  }
  /** Plays both. */
  function play() {
    if (time >= duration()) time = 0;
    playing = true;
    last = performance.now();
    playBtn.textContent = '❚❚ Pause';
    request();
  }
  /** Pauses both. */
  function pause() {
    playing = false;
    playBtn.textContent = '▶ Play';
  }
  const onKey = (e) => {
    if (e.key === ' ' && !e.target.closest?.('button, input, select, a[href]')) {
      e.preventDefault();
      if (playing) pause();
      else play();
    }
  };
  window.addEventListener('keydown', onKey);

  /**
   * Loads both traces and the figures: of the comparison, or of a drift document.
   *
   * @param {any[]} traces
   * @param {any} [doc] the drift document the traces come from
   */
  async function load(traces, doc = null) {
    traces.forEach((t, i) => players[i].load(t));
    slider.max = String(duration());
    // One time axis for both Gantts.
    for (const p of players) {
      p.gantt.span = duration();
      p.gantt.fit();
    }
    const [a, b] = players.map((p) => p.model);
    if (!a || !b) throw new Error('the comparison needs two traces');
    comparison = comparisonOf(a.summary, b.summary);
    if (doc) {
      driftDoc = doc;
      const go = (p) => {
        if (spec.job != null) location.hash = `${location.hash.split('?')[0]}?${driftQuery(p)}`;
      };
      fill(
        figures,
        driftFigures(doc),
        spec.job != null ? driftControls(params, go) : null,
        spec.job != null ? el('a', { class: 'button', href: sourceRoute(driftSource, 'play') }, 'nominal playback') : null,
      );
      seek(0);
      return;
    }
    if (spec.job != null) {
      const job = await api(`/v1/jobs/${encodeURIComponent(spec.job)}`, { signal: ctl.signal });
      if (job?.layout_id) {
        const plans = players.map((p) => planOf(p.model));
        comparison = { ...(await api('/v1/simulate/compare', { method: 'POST', body: { layout_id: job.layout_id, plans, lambda: job.parameters?.lambda }, signal: ctl.signal })), source: 'server' };
      }
    }
    fill(
      figures,
      figuresTable(comparison, names),
      spec.job != null
        ? el('p', { class: 'muted' }, ...sources.map((s, i) => el('a', { class: 'button', href: sourceRoute(s, 'play') }, `play ${i ? 'B' : 'A'} alone`)))
        : null,
    );
    seek(0);
  }
  /** Loads a drift document (object or JSON text). */
  const loadDrift = (input) => {
    const doc = readDrift(input);
    return load([doc.free, doc.interlocked], doc);
  };
  if (drift && spec.job != null)
    api(driftPath(spec.job, drift.schedule, params), { signal: ctl.signal })
      .then(loadDrift)
      .catch((err) => {
        if (err.name !== 'AbortError') {
          fill(msg, errorBox(err, 'Cannot play the drift scenario'));
          fill(figures, el('p', { class: 'muted' }, 'No drift playback.'));
        }
      });
  else if (drift) {
    fill(figures, el('p', { class: 'muted' }, 'Open a drift playback saved from GET /v1/jobs/{id}/drift or POST /v1/drift.'));
    fileInputs[0].addEventListener('change', async () => {
      const f = fileInputs[0].files?.[0];
      if (f) loadDrift(await f.text()).catch((err) => fill(msg, errorBox(err, 'Cannot play the drift scenario')));
    });
  } else if (spec.job != null)
    Promise.all(sources.map((s) => api(tracePath(s), { signal: ctl.signal })))
      .then(load)
      .catch((err) => {
        if (err.name !== 'AbortError') fill(msg, errorBox(err, 'Cannot compare'));
      });
  else {
    const texts = [null, null];
    fill(figures, el('p', { class: 'muted' }, 'Open two weldpath json traces of the same cell: A (for example the naive plan) and B.'));
    fileInputs.forEach((inp, i) =>
      inp.addEventListener('change', async () => {
        const f = inp.files?.[0];
        if (!f) return;
        texts[i] = await f.text();
        if (texts[0] && texts[1]) load(texts).catch((err) => fill(msg, errorBox(err, 'Cannot compare')));
      }),
    );
  }
  const page = {
    /** Loads two traces in file mode (the test hook). */
    loadPair: (a, b) => load([a, b]).then(() => page.state()),
    /** Loads a drift document in file mode (the test hook). */
    loadDrift: (doc) => loadDrift(doc).then(() => page.state()),
    /** What the page shows, for the hooks. */
    state: () => ({
      time,
      makespans: players.map((p) => p.model?.makespan ?? null),
      times: players.map((p) => p.time),
      comparison,
      drift: driftDoc
        ? {
            scenario: driftDoc.scenario,
            executions: players.map((p) => p.model?.execution ?? null),
            events: players.map((p) => {
              const counts = {};
              for (const e of p.model?.events ?? []) counts[e.kind] = (counts[e.kind] ?? 0) + 1;
              return counts;
            }),
            interlocks: players.map((p) => p.model?.interlocks.length ?? 0),
            figures: driftDoc.figures,
          }
        : null,
    }),
    /** Stops the loop, requests and listeners. */
    dispose() {
      disposed = true;
      ctl.abort();
      if (raf) cancelAnimationFrame(raf);
      window.removeEventListener('keydown', onKey);
      players.forEach((p) => p.dispose());
    },
  };
  return page;
}
