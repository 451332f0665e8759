// @ts-check
import { appState } from '../app-state.js';
import { el, fill } from '../util/dom.js';
import { exportButtons } from './play.js';
import { Player } from '../views/player.js';
import { errorBox } from '../views/widgets.js';

/** File mode: open a json trace from disk (input or drag & drop), no server job. */
export function filePage(app) {
  const input = el('input', { type: 'file', id: 'trace-file', accept: '.json,application/json' });
  const msg = el('div');
  const nameEl = el(
    'span',
    { class: 'muted' },
    'Drop a weldpath json trace here, or choose a file. Make one with: weldpath simulate LAYOUT PLAN --trace out.json',
  );
  const drop = el(
    'div',
    { class: 'page-head compact drop' },
    el('h2', null, 'Trace file'),
    el('label', { class: 'button' }, 'Open…', input),
    nameEl,
    el('span', { class: 'spacer' }),
    msg,
  );
  const wrap = el('div', { class: 'page play-page file-page' }, drop);
  app.append(wrap);
  const player = new Player(wrap, { showGaps: false });
  drop.append(
    ...exportButtons(player, () => player.model?.name.replace(/[^\w.-]+/g, '_') || 'trace', msg),
    el('a', { href: '#/file/sheet', class: 'button', id: 'open-sheet' }, 'Robot sheet'),
    el('a', { href: '#/file/compare', class: 'button', id: 'open-compare' }, 'Compare two files'),
  );
  /**
   * Loads a trace (object or JSON text) and keeps it for the robot sheet.
   *
   * @param {unknown} trace
   */
  const load = (trace) => {
    const s = player.load(trace);
    appState.fileTrace = trace;
    return s;
  };
  if (appState.fileTrace) {
    try {
      load(appState.fileTrace);
      nameEl.textContent = 'the trace opened before';
    } catch {
      appState.fileTrace = null;
    }
  }
  /** Reads and loads a dropped or chosen file. */
  const open = async (file) => {
    fill(msg);
    try {
      const s = load(await file.text());
      nameEl.textContent = `${file.name} · ${s.robots} robots · ${s.welds} welds · ${s.motions} motions`;
    } catch (err) {
      fill(msg, errorBox(err, `Cannot open ${file.name}`));
    }
  };
  input.addEventListener('change', () => input.files[0] && open(input.files[0]));
  /** Drag over: accept the drop and highlight the page. */
  const over = (e) => {
    e.preventDefault();
    wrap.classList.add('dragging');
  };
  /** Drag left: remove the highlight. */
  const leave = () => wrap.classList.remove('dragging');
  /** Drop: open the first dropped file. */
  const dropped = (e) => {
    e.preventDefault();
    leave();
    const f = e.dataTransfer?.files?.[0];
    if (f) open(f);
  };
  wrap.addEventListener('dragover', over);
  wrap.addEventListener('dragleave', leave);
  wrap.addEventListener('drop', dropped);
  return {
    player,
    load,
    setName: (t) => {
      nameEl.textContent = t;
    },
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      player.dispose();
    },
  };
}
