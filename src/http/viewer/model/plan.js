// @ts-check
// What a trace says each robot does: its weld order with times (the robot
// sheet, weld tooltips), and the plan itself (the "Download plan" file).

/**
 * @typedef {object} WeldRow
 * @property {number} position 1-based position in the robot's sequence
 * @property {string} weld the weld's id
 * @property {number} start when the torch reaches it (the weld motion's start; for a spot weld, the descent), s
 * @property {number} end when the weld is done, s
 * @property {number} duration end − start, s
 * @property {number} waits time spent waiting before this weld's motions, s
 * @property {number} waitCount waits before this weld's motions
 */

/**
 * Each robot's welds in sequence order, from its motions: a weld's motions
 * all carry its id, so the first appearance of each id gives the order.
 *
 * @param {any} model the trace model
 * @returns {{robot: string, index: number, rows: WeldRow[]}[]}
 */
export function weldOrder(model) {
  return model.robots.map((r) => {
    /** @type {Map<string, WeldRow>} */
    const byWeld = new Map();
    for (let i = 0; i < r.n; i++) {
      const id = r.motions[i].weld;
      if (id == null) continue;
      const key = String(id);
      let row = byWeld.get(key);
      if (!row) {
        row = { position: byWeld.size + 1, weld: key, start: NaN, end: NaN, duration: 0, waits: 0, waitCount: 0 };
        byWeld.set(key, row);
      }
      if (r.wait[i] > 0) {
        row.waits += r.wait[i];
        row.waitCount++;
      }
      const kind = r.kind[i];
      if (kind === 'weld' || (Number.isNaN(row.start) && kind === 'descend')) row.start = r.start[i];
      if (kind === 'weld' || kind === 'ascend') row.end = kind === 'weld' ? r.end[i] : Math.max(row.end || 0, r.start[i]);
    }
    const rows = [...byWeld.values()];
    for (const row of rows) {
      if (Number.isNaN(row.start)) row.start = 0;
      if (Number.isNaN(row.end)) row.end = row.start;
      row.duration = row.end - row.start;
    }
    return { robot: r.id, index: r.idx, rows };
  });
}

/**
 * The plan the trace executes, as `weldpath simulate` and `POST /v1/simulate` take it.
 *
 * @param {any} model the trace model
 * @returns {{sequences: Record<string, string[]>}}
 */
export function planOf(model) {
  /** @type {Record<string, string[]>} */
  const sequences = {};
  for (const r of weldOrder(model)) if (r.rows.length) sequences[r.robot] = r.rows.map((w) => w.weld);
  return { sequences };
}

/**
 * The robot sheet as CSV: one row per weld, robots in layout order.
 *
 * @param {any} model the trace model
 */
export function sheetCsv(model) {
  const q = (s) => (/[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s);
  const lines = ['robot,position,weld,start_s,end_s,duration_s,wait_before_s'];
  for (const r of weldOrder(model))
    for (const w of r.rows)
      lines.push(
        [q(r.robot), w.position, q(w.weld), w.start.toFixed(3), w.end.toFixed(3), w.duration.toFixed(3), w.waits.toFixed(3)].join(','),
      );
  return `${lines.join('\n')}\n`;
}
