// @ts-check
import { ApiError, api } from '../api/client.js';
import { readEventStream } from '../api/sse.js';
import { appState } from '../app-state.js';
import { drawConvergence, drawDeadlocks } from '../charts/convergence.js';
import { drawHeatmap } from '../charts/heatmap.js';
import { drawPareto, nearest, pointTitle } from '../charts/pareto.js';
import { TERMINAL } from '../constants.js';
import { el, fill, fitCanvas } from '../util/dom.js';
import { drawEmpty } from '../charts/axes.js';
import { arr, clamp, fmt, fmtDate, int, isNum, lowerBound, obj, pct, shortId } from '../util/num.js';
import { sleep } from '../util/sleep.js';
import { badge, errorBox, pageHead } from '../views/widgets.js';
import { frontTable, namedSchedules, RISKY_DEADLOCK, resultSummary } from '../views/job-result.js';
import { isAbort } from '../util/error.js';

/** The job page: live convergence over SSE, result summary, robust front. */
export function jobPage(app, id) {
  const ctl = new AbortController();
  const signal = ctl.signal;
  let disposed = false;
  const enc = encodeURIComponent(id);
  /** @typedef {import('../api/client.js').Job} Job */
  /**
   * @typedef {object} JobView the job page's state (read by the hooks)
   * @property {import('../api/client.js').Job | null} job
   * @property {import('../api/client.js').Generation[]} records
   * @property {import('../api/client.js').JobResult | null} result
   * @property {import('../api/client.js').FrontPoint[] | null} pareto the final front
   * @property {boolean} robust
   * @property {number} frontIdx
   * @property {number} hover
   * @property {{ x: number, y: number, point: import('../api/client.js').FrontPoint }[]} finalPoints
   * @property {boolean} live
   * @property {{ lo: number, hi: number, columns: number } | null} heat
   * @property {boolean} failed
   */
  /** @type {JobView} */
  const st = {
    job: null,
    records: [],
    result: null,
    pareto: null,
    robust: false,
    frontIdx: -1,
    hover: -1,
    finalPoints: [],
    live: false,
    heat: null,
    failed: false,
  };
  appState.jobView = st;

  const statusEl = el('span');
  const actions = el('span', { class: 'actions' });
  const paramsEl = el('div', { class: 'params muted' });
  const liveEl = el('div', { class: 'live' });
  const msg = el('div');
  const convCanvas = el('canvas', { id: 'convergence-canvas' });
  const dlCanvas = el('canvas', { id: 'deadlocks-canvas' });
  const heatCanvas = el('canvas', { id: 'heatmap-canvas' });
  const heatLegend = el('canvas', { id: 'heatmap-legend' });
  const logBox = el('input', { type: 'checkbox', checked: true, onchange: () => schedule() });
  const convCard = el(
    'section',
    { class: 'card chart' },
    el('div', { class: 'chart-head' }, el('h3', null, 'Best J per generation'), el('label', null, logBox, ' log y')),
    convCanvas,
    dlCanvas,
  );
  const heatCard = el(
    'section',
    { class: 'card chart' },
    el('div', { class: 'chart-head' }, el('h3', null, 'Population ranked J per generation')),
    heatCanvas,
    heatLegend,
  );
  const resultEl = el('section', { class: 'card result', hidden: true });
  const frontSlider = el('input', { type: 'range', id: 'front-slider', min: 0, max: 0, step: 1, value: 0 });
  const frontLabel = el('span', { class: 'muted' });
  const paretoCanvas = el('canvas', { id: 'pareto-canvas' });
  const paretoTable = el('div');
  const paretoCard = el(
    'section',
    { class: 'card pareto', hidden: true },
    el(
      'div',
      { class: 'chart-head' },
      el('h3', null, 'Pareto front: makespan vs. robustness'),
      el('label', null, 'generation ', frontSlider),
      frontLabel,
    ),
    paretoCanvas,
    paretoTable,
  );
  frontSlider.addEventListener('input', () => {
    st.frontIdx = Number(frontSlider.value);
    schedule();
  });
  paretoCanvas.addEventListener('mousemove', (e) => {
    const hit = nearest(st.finalPoints, e.offsetX, e.offsetY);
    const i = hit && st.pareto ? st.pareto.indexOf(hit.point) : -1;
    paretoCanvas.style.cursor = hit ? 'pointer' : '';
    paretoCanvas.title = hit ? pointTitle(hit.point) : '';
    if (i !== st.hover) {
      st.hover = i;
      schedule();
    }
  });
  paretoCanvas.addEventListener('click', (e) => {
    const hit = nearest(st.finalPoints, e.offsetX, e.offsetY);
    if (hit) playSchedule(hit.point.index ?? st.pareto?.indexOf(hit.point) ?? 0);
  });

  /** The named schedules of the result: index → fastest, knee, most robust. */
  function roles() {
    return namedSchedules(st.result);
  }

  /** A front point's P(deadlock) under drift, if known. */
  function pDeadlock(n) {
    const p = (st.pareto || []).find((x) => x.index === Number(n));
    return p?.monte_carlo?.deadlock_probability;
  }

  /**
   * Opens a front schedule's playback, asking first when it deadlocks in more
   * than 5 % of the drift scenarios.
   *
   * @param {number | string} n
   */
  function playSchedule(n) {
    const p = pDeadlock(n);
    if (
      isNum(p) &&
      p > RISKY_DEADLOCK &&
      !window.confirm(
        `Schedule ${n} deadlocks in ${pct(p)} of the drift scenarios (more than ${pct(RISKY_DEADLOCK, 0)}). Play it anyway?`,
      )
    )
      return;
    location.hash = `#/jobs/${enc}/schedules/${n}/play`;
  }

  app.append(
    el(
      'div',
      { class: 'page job-page' },
      pageHead(`Job ${shortId(id)}`, statusEl, actions, el('a', { href: '#/jobs', class: 'button' }, '← jobs')),
      paramsEl,
      liveEl,
      msg,
      el('div', { class: 'charts' }, convCard, heatCard),
      resultEl,
      paretoCard,
    ),
  );

  let pending = 0;
  /** Coalesces chart redraws into one animation frame. */
  function schedule() {
    if (!pending && !disposed)
      pending = requestAnimationFrame(() => {
        pending = 0;
        renderCharts();
      });
  }
  const ro = new ResizeObserver(() => schedule());
  ro.observe(convCard);
  ro.observe(heatCard);

  /** Adds or merges one generation record, keeping the list sorted. */
  function addRecord(r) {
    if (!r || !isNum(r.generation)) return;
    const rs = st.records;
    const last = rs[rs.length - 1];
    if (!last || r.generation > last.generation) rs.push(r);
    else {
      const gens = rs.map((x) => x.generation);
      const i = lowerBound(gens, r.generation);
      if (rs[i] && rs[i].generation === r.generation)
        rs[i] = { ...rs[i], ...Object.fromEntries(Object.entries(r).filter(([, v]) => v != null)) };
      else rs.splice(i, 0, r);
    }
    if (Array.isArray(r.front)) st.robust = true;
  }

  /**
   * The finished job's actions: the primary play (the knee of a robust front,
   * never a schedule likely to deadlock; the best plan otherwise), the
   * baseline, the comparison and the robot sheet.
   */
  function playButtons() {
    const knee = roles().size ? [...roles()].find(([, r]) => r.includes('knee'))?.[0] : null;
    const primary =
      st.robust && knee != null
        ? el(
            'button',
            { class: 'primary', id: 'play-best', type: 'button', onclick: () => playSchedule(knee) },
            `▶ Play knee (#${knee})`,
          )
        : el(
            'a',
            { class: 'button primary', id: 'play-best', href: `#/jobs/${enc}/play` },
            st.robust ? '▶ Play fastest' : '▶ Play best',
          );
    return [
      primary,
      el('a', { class: 'button', id: 'play-baseline', href: `#/jobs/${enc}/baseline/play` }, 'Play baseline'),
      el('a', { class: 'button', id: 'compare-baseline', href: `#/jobs/${enc}/compare` }, 'Compare with baseline'),
      el('a', { class: 'button', id: 'job-sheet', href: `#/jobs/${enc}/sheet` }, 'Robot sheet'),
    ];
  }

  /** Renders the job header: status, actions, parameters, live numbers. */
  function renderHead() {
    const j = st.job;
    if (!j) return;
    fill(statusEl, badge(j.status));
    const active = j.status === 'queued' || j.status === 'running';
    fill(
      actions,
      active ? el('button', { class: 'danger', id: 'cancel-job', onclick: cancel }, 'Cancel job') : null,
      j.status === 'succeeded' || j.status === 'cancelled' ? playButtons() : null,
    );
    const p = obj(j.parameters);
    paramsEl.textContent = [
      `id ${j.id}`,
      p.objective ? `objective ${p.objective}` : null,
      isNum(p.population) ? `population ${p.population}` : null,
      isNum(p.generations) ? `generations ${p.generations}` : null,
      isNum(p.time_limit_s) ? `time limit ${p.time_limit_s} s` : null,
      p.strategy ? `strategy ${p.strategy}` : null,
      p.seed != null ? `seed ${p.seed}` : null,
      `created ${fmtDate(j.created_at)}`,
      j.finished_at ? `finished ${fmtDate(j.finished_at)}` : null,
    ]
      .filter(Boolean)
      .join(' · ');
    const last = st.records[st.records.length - 1];
    const pr = { ...obj(j.progress), ...(last || {}) };
    fill(
      liveEl,
      el('span', null, `generation ${isNum(pr.generation) ? pr.generation : '—'}`),
      el('span', null, `best J ${fmt(pr.best_objective)}`),
      el('span', null, `best makespan ${fmt(pr.best_makespan)} s`),
      el('span', null, `deadlocks ${isNum(pr.best_deadlocks) ? pr.best_deadlocks : '—'}`),
      el('span', null, `evaluations ${int(pr.evaluations)}`),
      el('span', null, `elapsed ${fmt(pr.elapsed_s)} s`),
      isNum(pr.front_size) || Array.isArray(pr.front)
        ? el('span', null, `front ${isNum(pr.front_size) ? pr.front_size : pr.front.length}`)
        : null,
      isNum(pr.hypervolume) ? el('span', null, `hypervolume ${pr.hypervolume.toPrecision(4)}`) : null,
      el(
        'span',
        { class: st.live ? 'live-dot on' : 'live-dot' },
        st.live ? 'live' : TERMINAL.has(j.status) ? 'finished' : 'connecting…',
      ),
    );
    if (j.error)
      fill(msg, el('div', { class: 'error-box' }, el('strong', null, 'Job failed'), el('div', null, String(j.error))));
  }

  /** Draws the convergence, deadlock, heat map and Pareto charts. */
  function renderCharts() {
    if (st.failed) {
      for (const [canvas, card, h] of [
        [convCanvas, convCard, 230],
        [heatCanvas, heatCard, 278],
      ])
        drawEmpty(fitCanvas(canvas, Math.max(260, card.clientWidth - 24), h), Math.max(260, card.clientWidth - 24), h, 'No data: the job could not be loaded.');
      dlCanvas.hidden = true;
      heatLegend.hidden = true;
      return;
    }
    const cw = Math.max(260, convCard.clientWidth - 24);
    drawConvergence(convCanvas, st.records, cw, 230, logBox.checked);
    drawDeadlocks(dlCanvas, st.records, cw, 70);
    const hw = Math.max(260, heatCard.clientWidth - 24);
    st.heat = drawHeatmap(heatCanvas, heatLegend, st.records, hw, 278);
    renderPareto();
  }

  /** Updates the Pareto slider and scatter (robust jobs only). */
  function renderPareto() {
    const fronts = st.records.filter((r) => Array.isArray(r.front));
    if (!st.robust && !fronts.length && !st.pareto) return;
    paretoCard.hidden = false;
    const atEnd = st.frontIdx < 0 || st.frontIdx >= Number(frontSlider.max);
    frontSlider.max = String(Math.max(0, fronts.length - 1));
    if (atEnd) st.frontIdx = fronts.length - 1;
    frontSlider.value = String(Math.max(0, st.frontIdx));
    const rec = fronts[st.frontIdx];
    frontLabel.textContent = rec?.front
      ? `gen ${rec.generation} · ${rec.front.length} points${isNum(rec.hypervolume) ? ` · HV ${rec.hypervolume.toPrecision(4)}` : ''}`
      : 'no per-generation front';
    const measure = st.result?.robustness;
    const label =
      measure === 'monte_carlo'
        ? 'p95 + λ·P(deadlock) (lower = robust)'
        : measure === 'slack'
          ? 'slack s (higher = robust)'
          : 'robustness';
    const w = Math.max(300, paretoCard.clientWidth - 24);
    st.finalPoints = drawPareto(paretoCanvas, w, 300, rec?.front ?? [], st.pareto || [], label, st.hover, roles());
  }

  /** Shows the result summary (single- or multi-objective). */
  function renderResult() {
    if (!st.result) return;
    resultEl.hidden = false;
    fill(resultEl, ...resultSummary(st.result, enc, st.pareto?.length));
  }

  /** Lists the final front with Monte Carlo figures. */
  function renderParetoTable() {
    const pts = st.pareto || [];
    if (pts.length) fill(paretoTable, frontTable(pts, enc, roles(), playSchedule));
  }

  /** Cancels the job. */
  async function cancel() {
    try {
      await api(`/v1/jobs/${enc}/cancel`, { method: 'POST', signal });
      st.job = await api(`/v1/jobs/${enc}`, { signal });
      renderHead();
    } catch (err) {
      if (!disposed) fill(msg, errorBox(err, 'Cannot cancel'));
    }
  }

  /** Loads stored generation records (paged) to fill the charts' history. */
  async function backfill(from = 0) {
    let next = from;
    let token = null;
    let limit = 1000;
    for (let pages = 0; pages < 500 && !disposed; pages++) {
      const q = new URLSearchParams({ limit: String(limit) });
      if (token) q.set('page_token', token);
      else q.set('from', String(next));
      let res;
      try {
        res = await api(`/v1/jobs/${enc}/generations?${q}`, { signal });
      } catch (err) {
        if (pages === 0 && limit > 100 && err instanceof ApiError && (err.status === 400 || err.status === 422)) {
          limit = 100;
          pages--;
          continue;
        }
        throw err;
      }
      const items = Array.isArray(res) ? res : arr(res?.items);
      if (!items.length) break;
      items.forEach(addRecord);
      const lastGen = items[items.length - 1].generation;
      token = typeof res?.next_page_token === 'string' && res.next_page_token ? res.next_page_token : null;
      if (!token && (!isNum(lastGen) || lastGen < next)) break;
      next = lastGen + 1;
      schedule();
    }
  }

  /** Follows the SSE stream (reconnecting with Last-Event-ID) until a final status. */
  async function follow() {
    let lastId = st.records.length ? String(st.records[st.records.length - 1].generation) : null;
    let retry = 2000;
    while (!disposed) {
      let finished = false;
      try {
        await readEventStream(`/v1/jobs/${enc}/events`, {
          lastEventId: lastId,
          signal,
          onRetry: (ms) => {
            retry = clamp(ms, 250, 30000);
          },
          onEvent: (ev) => {
            if (ev.id != null && ev.id !== '') lastId = ev.id;
            let data;
            try {
              data = JSON.parse(ev.data);
            } catch {
              return;
            }
            if (!st.live) {
              st.live = true;
              // Connected again: the "interrupted" box of an earlier failure goes.
              fill(msg);
            }
            if (ev.event === 'progress') {
              addRecord(data);
              if (st.job?.status === 'queued') st.job.status = 'running';
              renderHead();
              schedule();
            } else if (ev.event === 'status') {
              /** @type {Job} */
              const job = { ...st.job, ...obj(data) };
              st.job = job;
              if (TERMINAL.has(job.status)) finished = true;
              renderHead();
            }
          },
        });
      } catch (err) {
        if (disposed || isAbort(err)) return;
        st.live = false;
        fill(msg, errorBox(err, 'Live updates interrupted; retrying'));
      }
      st.live = false;
      if (!finished) {
        try {
          /** @type {Job} */
          const job = await api(`/v1/jobs/${enc}`, { signal });
          st.job = job;
          finished = TERMINAL.has(job.status);
        } catch {
          /* retried below */
        }
      }
      renderHead();
      if (finished) {
        fill(msg);
        await loadFinal();
        return;
      }
      try {
        await sleep(retry, signal);
      } catch {
        return;
      }
    }
  }

  /** After the job ended: full history, result, and the final front for robust jobs. */
  async function loadFinal() {
    try {
      await backfill(0);
    } catch (err) {
      if (!disposed) msg.append(errorBox(err, 'Cannot load the generation history'));
    }
    if (st.job?.status === 'failed') {
      renderHead();
      schedule();
      return;
    }
    try {
      st.result = await api(`/v1/jobs/${enc}/result`, { signal });
      if (st.result?.mode === 'robust' || st.result?.front_size != null) st.robust = true;
      renderResult();
    } catch (err) {
      if (!disposed && !isAbort(err)) msg.append(errorBox(err, 'Cannot load the result'));
    }
    if (st.robust) {
      try {
        const res = await api(`/v1/jobs/${enc}/pareto`, { signal });
        st.pareto = arr(res?.items ?? res).map((p, i) => ({ ...p, index: p.index ?? p.schedule_id ?? i }));
        renderParetoTable();
      } catch (err) {
        if (!disposed && !isAbort(err)) msg.append(errorBox(err, 'Cannot load the Pareto front'));
      }
    }
    renderHead();
    schedule();
  }

  /** Loads the job, then its history, then follows it live or loads the final result. */
  async function init() {
    /** @type {Job} */
    let job;
    try {
      job = await api(`/v1/jobs/${enc}`, { signal });
      st.job = job;
    } catch (err) {
      if (!disposed && !isAbort(err)) {
        fill(msg, errorBox(err, `Cannot load job ${id}`));
        // Nothing is coming: the charts say so instead of waiting.
        st.failed = true;
        for (const card of [convCard, heatCard]) card.classList.add('unavailable');
        schedule();
      }
      return;
    }
    const p = obj(job.parameters);
    st.robust = p.objective === 'robust' || isNum(obj(job.progress).front_size);
    renderHead();
    schedule();
    try {
      if (TERMINAL.has(job.status)) {
        await loadFinal();
        return;
      }
      await backfill(0);
      renderHead();
      schedule();
    } catch (err) {
      if (disposed || isAbort(err)) return;
      fill(msg, errorBox(err, 'Cannot load the generation history'));
    }
    follow();
  }

  init();
  return {
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      disposed = true;
      ctl.abort();
      ro.disconnect();
      if (pending) cancelAnimationFrame(pending);
      if (appState.jobView === st) appState.jobView = null;
    },
  };
}
