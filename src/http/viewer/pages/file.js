// @ts-check
import { el, fill } from '../util/dom.js';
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
    msg,
  );
  const wrap = el('div', { class: 'page play-page file-page' }, drop);
  app.append(wrap);
  const player = new Player(wrap, { showGaps: false });
  /** Reads and loads a dropped or chosen file. */
  const open = async (file) => {
    fill(msg);
    try {
      const s = player.load(await file.text());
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
    setName: (t) => {
      nameEl.textContent = t;
    },
    /** Stops timers, streams and listeners of this page. */
    dispose() {
      player.dispose();
    },
  };
}
