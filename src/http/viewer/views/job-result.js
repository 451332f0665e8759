// @ts-check
// A finished job's result on its page: the summary against the baseline and
// the lower bound, and for robust jobs the final front as a table with the
// fastest, knee and most robust schedules named.
import { el } from '../util/dom.js';
import { fmt, int, isNum, obj, pct } from '../util/num.js';

/** Above this deadlock probability under drift, playing a schedule asks first. */
export const RISKY_DEADLOCK = 0.05;
/** What a negative mean added wait means. */
export const ADDED_WAIT_HELP =
  'mean over the drift scenarios of the total wait minus the nominal total wait; negative: drift let the robots wait less than they do nominally';

/**
 * The named schedules of a robust result: index → fastest, knee, most robust.
 *
 * @param {any} result
 * @returns {Map<number, string>}
 */
export function namedSchedules(result) {
  const out = new Map();
  const r = obj(result);
  for (const [k, label] of [
    ['fastest', 'fastest'],
    ['knee', 'knee'],
    ['most_robust', 'most robust'],
  ]) {
    const id = isNum(r[k]?.schedule_id) ? r[k].schedule_id : isNum(r[k]) ? r[k] : null;
    if (id != null) out.set(id, out.has(id) ? `${out.get(id)}, ${label}` : label);
  }
  return out;
}

/**
 * The result summary: key figures, baseline, gap, improvement, per-robot table.
 *
 * @param {any} r the job's result
 * @param {string} enc the job's id, URI-encoded
 * @param {number} [frontSize] points of the loaded front
 */
export function resultSummary(r, enc, frontSize) {
  const b = obj(r.baseline);
  const rows = [];
  /** Adds one labelled value. */
  const kv = (k, v) => rows.push(el('span', null, k), el('b', null, v));
  if (r.mode === 'robust' || r.front_size != null) {
    kv('robustness measure', String(r.robustness ?? '—'));
    kv('front size', String(r.front_size ?? frontSize ?? '—'));
    kv('hypervolume', isNum(r.hypervolume) ? r.hypervolume.toPrecision(5) : '—');
    for (const k of ['fastest', 'knee', 'most_robust']) {
      const p = r[k];
      if (p && typeof p === 'object')
        kv(
          k.replace('_', ' '),
          el(
            'span',
            null,
            `#${p.schedule_id ?? p.index ?? '?'} · makespan ${fmt(p.makespan)} s · deadlocks ${p.deadlocks ?? '—'} · robustness ${fmt(p.robustness, 2)} `,
            el('a', { href: `#/jobs/${enc}/schedules/${p.schedule_id ?? p.index ?? 0}/play` }, 'play'),
          ),
        );
      else if (isNum(p)) kv(k.replace('_', ' '), el('a', { href: `#/jobs/${enc}/schedules/${p}/play` }, `#${p}`));
    }
  } else {
    kv('objective J', fmt(r.objective));
    kv('makespan', `${fmt(r.makespan)} s`);
    kv('deadlocks', String(r.deadlocks ?? '—'));
  }
  kv('lower bound', `${fmt(r.lower_bound)} s`);
  const ms = isNum(r.makespan) ? r.makespan : r.fastest?.makespan;
  const gap = isNum(r.gap) ? r.gap : isNum(ms) && r.lower_bound > 0 ? (ms - r.lower_bound) / r.lower_bound : null;
  kv('gap to lower bound', pct(gap));
  kv(
    `baseline (${b.source ?? '—'})`,
    `J ${fmt(b.objective)} · makespan ${fmt(b.makespan)} s · deadlocks ${b.deadlocks ?? '—'}`,
  );
  const imp = isNum(r.improvement) ? r.improvement : isNum(ms) && b.makespan > 0 ? 1 - ms / b.makespan : null;
  kv(
    'improvement over baseline',
    el(
      'span',
      { class: isNum(imp) && imp > 0 ? 'good' : '' },
      `${pct(imp)} makespan${isNum(r.objective) && b.objective > 0 ? ` · ${pct(1 - r.objective / b.objective)} J` : ''}`,
    ),
  );
  kv('generations · evaluations', `${r.generations ?? '—'} · ${int(r.evaluations)}`);
  kv('elapsed · stop reason', `${fmt(r.elapsed_s)} s · ${r.stop_reason ?? '—'}`);
  kv('seed', String(r.seed ?? '—'));
  const robotsTable =
    Array.isArray(r.robots) && r.robots.length
      ? el(
          'table',
          { class: 'robots' },
          el(
            'thead',
            null,
            el(
              'tr',
              null,
              ['robot', 'completion s', 'wait s', 'welds', 'travel'].map((h) => el('th', null, h)),
            ),
          ),
          el(
            'tbody',
            null,
            r.robots.map((x) =>
              el(
                'tr',
                null,
                el('td', null, String(x.id ?? x.robot ?? '')),
                el('td', { class: 'num' }, fmt(x.completion_time)),
                el('td', { class: 'num' }, fmt(x.wait_time)),
                el('td', { class: 'num' }, String(x.welds ?? '—')),
                el('td', { class: 'num' }, fmt(x.travel_distance ?? x.travel, 0)),
              ),
            ),
          ),
        )
      : null;
  return [el('h3', null, 'Result'), el('div', { class: 'kv wide', id: 'result-summary' }, rows), robotsTable];
}

/**
 * The final front as a table.
 *
 * @param {any[]} pts the front's points
 * @param {string} enc the job's id, URI-encoded
 * @param {Map<number, string>} named see namedSchedules
 * @param {(n: number) => void} playSchedule plays one (asking first when it is risky)
 */
export function frontTable(pts, enc, named, playSchedule) {
  const kneeId = [...named].find(([, r]) => r.includes('knee'))?.[0] ?? null;
  return el(
      'table',
      { class: 'front' },
      el(
        'thead',
        null,
        el(
          'tr',
          null,
          [
            ['#', null],
            ['schedule', 'the fastest deadlock-free, the knee and the most robust schedule of the front'],
            ['makespan s', null],
            ['deadlocks', null],
            ['robustness', null],
            ['MC mean s', 'mean makespan over the drift scenarios'],
            ['MC p95 s', '95th-percentile makespan over the drift scenarios'],
            ['added wait s', ADDED_WAIT_HELP],
            ['P(deadlock)', `share of drift scenarios with a deadlock; above ${pct(RISKY_DEADLOCK, 0)} playing asks first`],
            ['', null],
          ].map(([h, title]) => el('th', { title }, h)),
        ),
      ),
      el(
        'tbody',
        null,
        pts.map((p, i) => {
          const mc = obj(p.monte_carlo);
          const n = p.index ?? i;
          const role = named.get(n);
          const risky = isNum(mc.deadlock_probability) && mc.deadlock_probability > RISKY_DEADLOCK;
          return el(
            'tr',
            { class: role ? 'named' : '', 'data-schedule': n, 'data-role': role ?? null },
            el('td', null, String(n)),
            el('td', null, role ? el('b', { class: 'role' }, role) : ''),
            el('td', { class: 'num' }, fmt(p.makespan)),
            el('td', { class: 'num' }, String(p.deadlocks ?? '—')),
            el('td', { class: 'num' }, fmt(p.robustness, 2)),
            el('td', { class: 'num' }, fmt(mc.mean_makespan)),
            el('td', { class: 'num' }, fmt(mc.p95_makespan)),
            el(
              'td',
              { class: 'num', title: isNum(mc.mean_added_wait) && mc.mean_added_wait < 0 ? ADDED_WAIT_HELP : null },
              fmt(mc.mean_added_wait),
            ),
            el('td', { class: `num ${risky ? 'risky' : ''}` }, pct(mc.deadlock_probability)),
            el(
              'td',
              null,
              el(
                'button',
                { type: 'button', class: 'link', 'data-play': n, onclick: () => playSchedule(n) },
                risky ? 'play ⚠' : 'play',
              ),
              kneeId != null && kneeId !== n
                ? el(
                    'a',
                    {
                      class: 'compare-link',
                      href: `#/jobs/${enc}/compare/${kneeId}/${n}`,
                      title: `schedule ${n} beside the knee (#${kneeId}) on one clock`,
                    },
                    ' vs knee',
                  )
                : null,
            ),
          );
        }),
      ),
    );
}
