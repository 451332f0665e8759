// @ts-check
// Playback of a job's best plan, one front schedule of a robust job, or the
// job's baseline, with its quality context from the job's result, trace,
// plan and PNG downloads, and links to the robot sheet and the comparison.
import { api, downloadTrace } from '../api/client.js';
import { planOf } from '../model/plan.js';
import { el, fill, saveBlob } from '../util/dom.js';
import { isNum, obj, shortId } from '../util/num.js';
import { Player } from '../views/player.js';
import { errorBox } from '../views/widgets.js';
import { DRIFT_DEFAULTS, driftPath } from './drift.js';
import { fileStem, sourceName, sourceRoute, tracePath } from './source.js';
import { errorMessage, isAbort } from '../util/error.js';

/**
 * Buttons that download the plan the player shows and PNGs of its table and Gantt.
 *
 * @param {Player} player
 * @param {() => string} stem the file name stem
 * @param {HTMLElement} msg where errors go
 */
export function exportButtons(player, stem, msg) {
  /** Saves a canvas as PNG. */
  const png = (canvas, what) =>
    canvas.toBlob((blob) => {
      if (blob) saveBlob(blob, `${stem()}.${what}-${Math.round(player.time)}s.png`);
      else fill(msg, errorBox(new Error('The browser could not encode the PNG.'), 'PNG export failed'));
    }, 'image/png');
  return [
    el(
      'button',
      {
        id: 'download-plan',
        title: 'the plan this trace executes, as weldpath simulate and POST /v1/simulate take it',
        onclick: () => {
          if (!player.model) return;
          const text = `${JSON.stringify(planOf(player.model), null, 2)}\n`;
          saveBlob(new Blob([text], { type: 'application/json' }), `${stem()}.plan.json`);
        },
      },
      '↓ plan',
    ),
    el(
      'button',
      { id: 'png-table', title: 'the table at the current time, as PNG', onclick: () => player.model && png(player.tableCanvas, 'table') },
      '↓ table PNG',
    ),
    el(
      'button',
      { id: 'png-gantt', title: 'the Gantt at the current time, as PNG', onclick: () => player.model && png(player.ganttCanvas, 'gantt') },
      '↓ Gantt PNG',
    ),
  ];
}

/**
 * The quality context of a source from its job's result (and, for a robust
 * job, its front): lower bound, baseline, and the Monte Carlo figures.
 *
 * @param {any} result the job's result
 * @param {any[] | null} front the robust job's front
 * @param {string | null} schedule
 * @returns {import('../views/quality.js').Quality}
 */
export function qualityOf(result, front, schedule) {
  const r = obj(result);
  const q = { lowerBound: r.lower_bound, baseline: schedule === 'baseline' ? undefined : r.baseline };
  const robust = r.mode === 'robust';
  const point =
    schedule === 'baseline' || !robust
      ? null
      : schedule == null
        ? r.fastest
        : front?.find((p) => String(p.schedule_id ?? p.index) === String(schedule));
  if (point?.monte_carlo) {
    q.p95 = point.monte_carlo.p95_makespan;
    q.pDeadlock = point.monte_carlo.deadlock_probability;
  }
  return q;
}

/**
 * The playback page.
 *
 * @param {HTMLElement} app
 * @param {string} id the job
 * @param {string | null} schedule a front schedule's number, 'baseline', or null for the best plan
 */
export function playPage(app, id, schedule) {
  const ctl = new AbortController();
  const enc = encodeURIComponent(id);
  const source = { job: id, schedule };
  const msg = el('div');
  const wrap = el('div', { class: 'page play-page' });
  const player = new Player(wrap, { showGaps: schedule != null && schedule !== 'baseline' });
  const stem = () => fileStem(source);
  const head = el(
    'div',
    { class: 'page-head compact' },
    el('h2', null, `Job ${shortId(id)} · ${sourceName(source)}`),
    el('a', { href: `#/jobs/${enc}`, class: 'button' }, '← job'),
    ...['json', 'chrome', 'csv'].map((f) =>
      el(
        'button',
        {
          title: `download the ${f} trace${f === 'chrome' ? ' (Perfetto, chrome://tracing)' : ''}`,
          onclick: () =>
            downloadTrace(
              tracePath(source, f),
              `${stem()}.trace.${f === 'csv' ? 'csv' : f === 'chrome' ? 'chrome.json' : 'json'}`,
              msg,
            ),
        },
        `↓ ${f}`,
      ),
    ),
    ...exportButtons(player, stem, msg),
    el('a', { href: sourceRoute(source, 'sheet'), class: 'button', id: 'open-sheet' }, 'Robot sheet'),
    el(
      'a',
      {
        href: schedule === 'baseline' || schedule == null ? `#/jobs/${enc}/compare` : `#/jobs/${enc}/compare/baseline/${encodeURIComponent(schedule)}`,
        class: 'button',
        id: 'open-compare',
      },
      'Compare with baseline',
    ),
    schedule === 'baseline'
      ? null
      : el(
          'a',
          {
            href: sourceRoute(source, 'drift'),
            class: 'button',
            id: 'open-drift',
            title: 'one drift scenario, free-running and interlocked side by side',
          },
          'Drift playback',
        ),
    msg,
  );
  wrap.prepend(head);
  app.append(wrap);
  (async () => {
    try {
      const trace = await api(tracePath(source), { signal: ctl.signal });
      player.load(trace);
      const job = await api(`/v1/jobs/${enc}`, { signal: ctl.signal }).catch(() => null);
      const robust = obj(job?.parameters).objective === 'robust';
      if (schedule == null && robust) player.setShowGaps(true);
      const result = await api(`/v1/jobs/${enc}/result`, { signal: ctl.signal }).catch(() => null);
      if (!result) return;
      const front =
        robust && schedule != null && schedule !== 'baseline'
          ? ((await api(`/v1/jobs/${enc}/pareto`, { signal: ctl.signal }).catch(() => null))?.items ?? null)
          : null;
      const quality = qualityOf(result, front, schedule);
      if (isNum(quality.p95) && schedule !== 'baseline') quality.interlockedLoad = () => interlockedP95(quality, job);
      player.setQuality(quality);
    } catch (err) {
      if (!isAbort(err)) {
        fill(msg, errorBox(err, 'Cannot load the trace'));
        // Nothing to download or open.
        for (const b of head.querySelectorAll('button')) /** @type {HTMLButtonElement} */ (b).disabled = true;
        for (const a of head.querySelectorAll('#open-sheet, #open-compare, #open-drift')) a.remove();
      }
    }
  })();

  /**
   * Fills in the interlocked p95 beside the free-running p95: the drift route's Monte Carlo, with the job's drift.
   *
   * @param {import('../views/quality.js').Quality} quality
   * @param {any} job
   */
  async function interlockedP95(quality, job) {
    const p = obj(job?.parameters);
    const params = {
      ...DRIFT_DEFAULTS,
      perturbation: isNum(p.perturbation) ? p.perturbation : DRIFT_DEFAULTS.perturbation,
      distribution: p.distribution === 'normal' ? 'normal' : 'uniform',
    };
    player.setQuality({ ...quality, interlockedNote: 'computing…' });
    try {
      const doc = await api(driftPath(id, schedule, params), { signal: ctl.signal });
      const f = doc.figures.interlocked;
      player.setQuality({
        ...quality,
        interlockedP95: f.p95_makespan,
        interlockedNote: `p95 makespan of interlocked execution (it never deadlocks) over ${f.samples} drift scenarios of seed ${doc.seed}, from GET …/drift`,
      });
    } catch (err) {
      if (!isAbort(err)) player.setQuality({ ...quality, interlockedNote: `no interlocks: ${errorMessage(err)}` });
    }
  }
  return {
    player,
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      ctl.abort();
      player.dispose();
    },
  };
}
