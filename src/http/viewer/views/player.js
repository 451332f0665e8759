// @ts-check
import { appState } from '../app-state.js';
import { DEFAULT_SPEED, FRAME_SAMPLES, SPEEDS } from '../constants.js';
import { applyDeadlocks, frameColor, newState, robotStateAt, stateText } from '../model/robot-state.js';
import { weldOrder } from '../model/plan.js';
import { buildModel } from '../model/trace-model.js';
import { el, fill } from '../util/dom.js';
import { clamp, fmt, fmtClock, isNum, lowerBound, parseClock, upperBound } from '../util/num.js';
import { EventList, sliderMarks } from './events.js';
import { GanttView, placeTip } from './gantt.js';
import { GapPanel } from './gap-panel.js';
import { helpOverlay } from './help.js';
import { motionLegend, TabBar } from './side-panel.js';
import { qualityBlock } from './quality.js';
import { robotPanel } from './robot-panel.js';
import { TableView } from './table.js';

/** Records the duration of one animation frame's drawing (ring buffer). */
export function recordFrame(ms) {
  appState.frameTimes.push(ms);
  if (appState.frameTimes.length > FRAME_SAMPLES) appState.frameTimes.shift();
}

/**
 * Playback of one trace (paper Fig. 6) with its boundary-region Gantt
 * (Fig. 7): controls, table canvas, side panel with robot states and
 * legend, and the Gantt below. One requestAnimationFrame loop while playing;
 * a single frame on demand when paused.
 */
export class Player {
  /**
   * Builds the player's DOM inside host. A `driven` player (the compare page
   * has two) draws only when its driver asks: it has no animation loop, no
   * keyboard handler and no controls of its own, and reports seeks to `onSeek`.
   *
   * @param {HTMLElement} host
   * @param {{showGaps?: boolean, driven?: {requestDraw: () => void, onSeek: (t: number) => void} | null}} [options]
   */
  constructor(host, { showGaps = false, driven = null } = {}) {
    this.driven = driven;
    this.model = null;
    /** @type {import('./quality.js').Quality | null} */
    this.quality = null;
    this.time = 0;
    this.playing = false;
    this.speed = DEFAULT_SPEED;
    this.raf = 0;
    this.lastNow = 0;
    this.follow = true;
    this.showGaps = showGaps;
    this.states = [];
    this.rowCache = [];
    this.lastTimeText = '';
    this.events = new EventList((t) => {
      this.setTime(t);
      this.announce(`at ${fmtClock(this.time)}`);
    });
    this.gapPanel = new GapPanel(
      (region) => {
        this.gantt.focusRegion = region;
        this.gantt.rebuild();
        this.requestDraw();
      },
      (t) => this.setTime(t),
    );
    const { tabs, tabBar } = this.buildDom(host);
    this.tabs = tabs;
    this.tabBar = tabBar;
    this.table = new TableView(this.tableCanvas);
    this.gantt = new GanttView(this.ganttCanvas, this.ganttTip, (t) => this.setTime(t));
    this.gantt.onChange = () => this.requestDraw();
    this.tick = this.tick.bind(this);
    this.resizeObserver = new ResizeObserver(() => this.layout());
    this.resizeObserver.observe(this.tableWrap);
    this.resizeObserver.observe(this.ganttWrap);
    this.onKey = (e) => this.key(e);
    if (!driven) window.addEventListener('keydown', this.onKey);
    else this.root.classList.add('driven');
    appState.player = this;
  }

  /** Creates the controls, canvases, side panel and Gantt section; returns the side panel's tabs and their bar. */
  buildDom(host) {
    this.slider = el('input', {
      id: 'time-slider',
      type: 'range',
      min: 0,
      max: 1,
      step: 'any',
      value: 0,
      'aria-label': 'time',
      disabled: true,
    });
    this.slider.addEventListener('input', () => this.setTime(parseFloat(this.slider.value)));
    this.playBtn = el(
      'button',
      {
        id: 'play',
        class: 'primary',
        title: 'Play / pause (space)',
        onclick: () => (this.playing ? this.pause() : this.play()),
        disabled: true,
      },
      '▶ Play',
    );
    const speedSel = el(
      'select',
      { id: 'speed', title: 'playback speed', onchange: (e) => this.setSpeed(Number(e.target.value)) },
      SPEEDS.map((s) => el('option', { value: s, selected: s === DEFAULT_SPEED }, `${s}×`)),
    );
    this.speedSel = speedSel;
    // The time display takes a typed time (seconds, m:ss or h:mm:ss) on Enter.
    this.timeInput = el('input', {
      id: 'time-input',
      class: 'time-input',
      type: 'text',
      inputmode: 'decimal',
      'aria-label': 'time (seconds, m:ss or h:mm:ss); Enter to go there',
      title: 'type a time (1225.6, 20:25 or 1:02:05) and press Enter',
      value: '0:00',
    });
    this.timeInput.addEventListener('keydown', (e) => {
      if (e.key !== 'Enter') return;
      const t = parseClock(this.timeInput.value);
      this.timeInput.classList.toggle('bad', t == null);
      if (t != null) {
        this.setTime(t);
        this.announce(`time set to ${fmtClock(this.time)}`);
      }
    });
    this.timeText = el('span', { id: 'time-display', class: 'time-display' }, 't = 0.0 s');
    this.marks = el('div', { class: 'slider-marks', 'aria-hidden': 'true' });
    this.sliderWrap = el('div', { class: 'slider-wrap' }, this.slider, this.marks);
    /** A control button. */
    const btn = (id, text, title, fn) => el('button', { id, title, onclick: fn }, text);
    this.controls = el(
      'div',
      { class: 'pl-controls' },
      btn('restart', '◀◀', 'Back to the start (t = 0, or a re-plan\'s t0)', () => this.setTime(this.model?.t0 ?? 0)),
      this.playBtn,
      speedSel,
      this.sliderWrap,
      this.timeInput,
      this.timeText,
      btn('prev-event', '◀ event', 'Previous wait or deadlock', () => this.prevEvent()),
      btn('next-wait', 'Next wait ▶', 'Jump to the next wait', () => this.nextWait()),
      btn('next-deadlock', 'Next deadlock ▶', 'Jump to the next deadlock', () => this.nextDeadlock()),
    );

    this.tableCanvas = el('canvas', { id: 'table-canvas', 'aria-label': 'welding table' });
    this.tableTip = el('div', { class: 'tooltip', id: 'table-tip', hidden: true });
    this.tableWrap = el('div', { class: 'pl-table' }, this.tableCanvas, this.tableTip);
    this.tableCanvas.addEventListener('pointermove', (e) => this.hoverWeld(e));
    this.tableCanvas.addEventListener('pointerleave', () => {
      this.tableTip.hidden = true;
    });
    this.info = el('div', { class: 'pl-info' });
    this.statusBody = el('tbody');
    /** A checkbox that toggles one layer of the table drawing. */
    const layerBox = (key, label) =>
      el(
        'label',
        null,
        el('input', {
          type: 'checkbox',
          checked: true,
          onchange: (e) => {
            this.table.layers[key] = e.target.checked;
            this.table.rebuild();
            this.requestDraw();
          },
        }),
        ` ${label}`,
      );
    const legend = motionLegend();
    this.robotsTab = el('div', { class: 'tab-body', id: 'tab-robots', hidden: true });
    const now = el(
      'div',
      { class: 'tab-body', id: 'tab-now' },
      el(
        'table',
        { class: 'robot-states' },
        el('thead', null, el('tr', null, el('th', null, 'robot'), el('th', null, 'state'), el('th', null, 'weld'))),
        this.statusBody,
      ),
      el('h4', null, 'Frame colour = motion'),
      legend,
      el(
        'div',
        { class: 'layers' },
        layerBox('reach', 'reach'),
        layerBox('regions', 'regions'),
        layerBox('labels', 'labels'),
      ),
    );
    const eventsTab = el('div', { class: 'tab-body', id: 'tab-events', hidden: true }, this.events.root);
    const tabs = { now, events: eventsTab, robots: this.robotsTab };
    const tabBar = new TabBar(
      [
        ['now', 'Now'],
        ['events', 'Events'],
        ['robots', 'Robots'],
      ],
      (k) => this.showTab(k),
    );
    this.tabButtons = tabBar.root;
    this.warningsEl = el('div', { class: 'trace-warnings', id: 'trace-warnings', role: 'status' });
    this.side = el('aside', { class: 'pl-side' }, this.info, this.tabButtons, now, eventsTab, this.robotsTab);
    this.side.title = 'Press ? for the keyboard shortcuts';
    // State changes for screen readers (play, pause, jumps), polite.
    this.status = el('div', { class: 'sr-status', id: 'status-line', 'aria-live': 'polite', role: 'status' });
    this.help = helpOverlay();

    this.ganttCanvas = el('canvas', { id: 'gantt-canvas', 'aria-label': 'boundary-region Gantt chart' });
    this.ganttTip = el('div', { class: 'tooltip', hidden: true });
    this.ganttWrap = el('div', { class: 'gantt-wrap' }, this.ganttCanvas, this.ganttTip);
    this.regionLegend = el('div', { class: 'legend regions' });
    this.slackText = el('span', { class: 'slack' });
    this.gapsBox = el('input', {
      type: 'checkbox',
      id: 'show-gaps',
      checked: this.showGaps,
      onchange: (e) => this.setShowGaps(e.target.checked),
    });
    this.interlockSelect = el('select', {
      id: 'interlock-robot',
      title: 'the robot in focus: its interlocks as arrows from the releasing step to the waiting step',
      'aria-label': 'robot whose interlocks are drawn',
      onchange: (e) => this.setInterlockFocus(e.target.value === '' ? null : Number(e.target.value)),
    });
    this.interlockLabel = el('label', { hidden: true }, 'interlocks of ', this.interlockSelect);
    const ganttHead = el(
      'div',
      { class: 'gantt-head' },
      el('strong', null, 'Boundary regions'),
      this.slackText,
      this.interlockLabel,
      el(
        'label',
        { title: 'gap between consecutive intervals of different robots on a region, s' },
        this.gapsBox,
        ' gaps',
      ),
      el(
        'label',
        null,
        el('input', {
          type: 'checkbox',
          checked: true,
          onchange: (e) => {
            this.follow = e.target.checked;
          },
        }),
        ' follow',
      ),
      .../** @type {[string, string, () => void][]} */ ([
        ['+', 'zoom in', () => this.gantt.zoom(0.5, this.time)],
        ['−', 'zoom out', () => this.gantt.zoom(2, this.time)],
        ['fit', 'whole run', () => this.gantt.fit()],
      ]).map(([text, title, fn]) =>
        el(
          'button',
          {
            title,
            onclick: () => {
              fn();
              this.requestDraw();
            },
          },
          text,
        ),
      ),
      this.regionLegend,
    );
    this.placeholder = el('div', { class: 'pl-empty' }, 'No trace loaded.');
    this.root = el(
      'div',
      { class: 'player' },
      this.controls,
      el('div', { class: 'pl-main' }, this.tableWrap, this.side),
      el('section', { class: 'pl-gantt' }, ganttHead, this.ganttWrap, this.gapPanel.root),
      this.placeholder,
      this.status,
      this.help,
    );
    this.controls.after(this.warningsEl);
    host.append(this.root);
    return { tabs, tabBar };
  }

  /** Loads a trace (object or JSON text); returns a short summary of it. */
  load(trace) {
    const model = buildModel(trace);
    this.pause();
    this.model = model;
    this.states = model.robots.map(() => newState());
    this.slider.min = String(model.t0);
    this.slider.max = String(model.duration);
    for (const chip of this.root.querySelectorAll('.start-only')) /** @type {HTMLElement} */ (chip).hidden = !model.replanned;
    this.slider.disabled = false;
    this.playBtn.disabled = false;
    this.root.classList.add('loaded');
    this.table.setModel(model);
    this.gantt.setModel(model, this.showGaps);
    this.events.setModel(model);
    this.gapPanel.setModel(model);
    this.gapPanel.root.hidden = !this.showGaps;
    /** @type {Map<string, {robot: string, position: number, count: number, start: number, end: number}>} */
    this.weldInfo = new Map();
    for (const r of weldOrder(model))
      for (const w of r.rows)
        this.weldInfo.set(w.weld, { robot: r.robot, position: w.position, count: r.rows.length, start: w.start, end: w.end });
    sliderMarks(this.marks, model);
    fill(this.robotsTab, robotPanel(model));
    fill(
      this.warningsEl,
      model.warnings.length
        ? el(
            'div',
            { class: 'warn-box' },
            el('strong', null, 'This trace does not add up:'),
            el(
              'ul',
              null,
              model.warnings.map((w) => el('li', null, w)),
            ),
          )
        : null,
    );
    this.buildSide(model);
    this.fillInterlockSelect(model);
    this.time = model.t0;
    this.layout();
    this.requestDraw();
    return traceSummary(model);
  }

  /**
   * The robot-in-focus choice: shown when the trace has interlocks, the
   * bottleneck robot in focus at first.
   *
   * @param {ReturnType<typeof buildModel>} m the loaded trace
   */
  fillInterlockSelect(m) {
    const has = m.interlocks.length > 0;
    this.interlockLabel.hidden = !has;
    const first = has ? (m.figures.find((f) => f.bottleneck)?.robot ?? m.interlocks[0].robot) : null;
    fill(
      this.interlockSelect,
      el('option', { value: '' }, 'none'),
      m.robots.map((r, i) => {
        const count = m.interlocks.filter((l) => l.robot === i).length;
        return el('option', { value: String(i), selected: i === first }, `${r.id} (${count})`);
      }),
    );
    this.setInterlockFocus(first);
  }

  /**
   * Puts a robot's interlocks in focus (null: none).
   *
   * @param {number | null} robot
   */
  setInterlockFocus(robot) {
    this.gantt.focusRobot = robot;
    this.table.focusRobot = robot;
    this.interlockSelect.value = robot == null ? '' : String(robot);
    this.gantt.rebuild();
    this.requestDraw();
  }

  /** The interlock arrows in view: the robot in focus and the arrows of the Gantt and the table. */
  interlockArrows() {
    const f = this.gantt.focusRobot;
    return {
      focus: f == null || !this.model ? null : this.model.robots[f].id,
      interlocks: this.model ? this.model.interlocks.length : 0,
      gantt: this.gantt.arrowCount,
      table: this.table.arrowCount,
      /** The Gantt arrows' midpoints in CSS px of its canvas, with their tooltips. */
      ganttTips: this.gantt.arrows.map((a) => {
        const x = (a.xa + a.xb) / 2;
        const y = (a.ya + a.yb) / 2;
        return { x, y, text: this.gantt.tipText(x, y) };
      }),
    };
  }

  /** A short summary of the loaded trace (used by hooks and loadTrace); null before one is loaded. */
  summary() {
    return this.model ? traceSummary(this.model) : null;
  }

  /**
   * The tooltip of the weld under the pointer: id, robot, times, place in the sequence.
   *
   * @param {PointerEvent} e
   */
  hoverWeld(e) {
    const i = this.table.weldAt(e.offsetX, e.offsetY);
    const m = this.model;
    if (i == null || !m) {
      this.tableTip.hidden = true;
      return;
    }
    const w = m.welds[i];
    const info = this.weldInfo.get(w.id);
    const lines = [
      `weld ${w.id}${w.workpiece ? ` (${w.workpiece})` : ''}`,
      info
        ? `${info.robot}, weld ${info.position} of ${info.count}: ${fmtClock(info.start)}–${fmtClock(info.end)} (${fmt(info.start)}–${fmt(info.end)} s)`
        : 'not welded in this trace',
    ];
    if (w.shared) lines.push(`shared: ${w.candidates.join(', ')} can reach it`);
    this.tableTip.textContent = lines.join('\n');
    this.tableTip.hidden = false;
    placeTip(this.tableTip, e.clientX, e.clientY);
  }

  /**
   * Shows one tab of the side panel.
   *
   * @param {string} key now, events or robots
   */
  showTab(key) {
    for (const [k, body] of Object.entries(this.tabs)) body.hidden = k !== key;
    this.tabBar.select(key);
  }

  /**
   * Sets the quality context the server knows (lower bound, baseline, robust figures).
   *
   * @param {import('./quality.js').Quality | null} q
   */
  setQuality(q) {
    this.quality = q;
    if (this.model) this.buildSide(this.model);
  }

  /**
   * Says a state change on the aria-live status line.
   *
   * @param {string} text
   */
  announce(text) {
    this.status.textContent = text;
  }

  /**
   * Fills the info block, the robot state rows and the region legend.
   *
   * @param {ReturnType<typeof buildModel>} m the loaded trace
   */
  buildSide(m) {
    const s = m.summary;
    this.weldsDoneText = el('span', null, '0');
    fill(
      this.info,
      el('h3', { title: m.name }, m.name),
      qualityBlock(m, this.quality ?? null),
      el(
        'div',
        { class: 'kv' },
        el('span', null, 'deadlocks'),
        el('b', null, String(isNum(s.deadlocks) ? s.deadlocks : m.deadlocks.length)),
        el('span', null, 'objective J'),
        el('b', null, fmt(s.objective)),
        el('span', null, 'total wait'),
        el('b', null, `${fmt(s.total_wait)} s`),
        el('span', null, 'robots · welds'),
        el('b', null, `${m.robots.length} · `, this.weldsDoneText, ` / ${m.welds.length} welded`),
      ),
      m.replanned ? replanInfo(m) : null,
    );
    const rows = [];
    this.rowCache = m.robots.map((r) => {
      const chip = el('i', { class: 'dot' });
      const state = el('td');
      const weld = el('td');
      const bottleneck = m.figures.some((f) => f.robot === r.idx && f.bottleneck);
      rows.push(
        el(
          'tr',
          { class: bottleneck ? 'bottleneck' : '', title: bottleneck ? 'bottleneck: finishes at the makespan' : null },
          el('td', null, chip, bottleneck ? `★ ${r.id}` : r.id),
          state,
          weld,
        ),
      );
      return { chip, state, weld, key: '' };
    });
    fill(this.statusBody, rows);
    fill(
      this.regionLegend,
      ...m.regions.map((b) =>
        el(
          'span',
          { class: 'chip', title: b.robots.length ? `${b.id}: ${b.robots.join(' – ')}` : b.id },
          el('b', { style: { background: b.color } }),
          b.id,
        ),
      ),
    );
    this.slackText.textContent = !m.gaps.length
      ? 'no region shared in use'
      : `slack (min gap) ${fmt(m.slack)} s · ${m.occupancy.length} intervals · ${m.overlaps.length} overlaps`;
  }

  /** Toggles the gap connectors on the Gantt. */
  setShowGaps(on) {
    this.showGaps = on;
    this.gapsBox.checked = on;
    this.gantt.showGaps = on;
    this.gapPanel.root.hidden = !on;
    this.gantt.rebuild();
    this.requestDraw();
  }

  /** Re-measures the containers and resizes the canvases. */
  layout() {
    if (!this.model) return;
    const tw = this.tableWrap.clientWidth;
    const th = this.tableWrap.clientHeight;
    if (tw > 0 && th > 0) this.table.resize(tw, th);
    const gw = this.ganttWrap.clientWidth;
    if (gw > 0) this.gantt.resize(gw);
    this.requestDraw();
  }

  /** Sets the playback time (clamped to the run) and redraws. */
  setTime(t) {
    if (!this.model || !isNum(+t)) return;
    if (this.driven) {
      this.driven.onSeek(+t);
      return;
    }
    this.time = clamp(+t, this.model.t0, this.model.duration);
    this.requestDraw();
  }

  /**
   * A driven player's time, set by its driver (clamped to this run).
   *
   * @param {number} t
   */
  syncTime(t) {
    if (!this.model) return;
    this.time = clamp(t, this.model.t0, this.model.duration);
  }

  /** Draws now, if a trace is loaded (a driver's frame). */
  drawNow() {
    if (this.model && !this.disposed) this.draw();
  }

  /** Starts playback (from the start when at the end). */
  play() {
    if (!this.model) return;
    if (this.time >= this.model.duration) this.time = this.model.t0;
    this.playing = true;
    this.lastNow = performance.now();
    this.playBtn.textContent = '❚❚ Pause';
    this.announce(`playing at ${this.speed}× from ${fmtClock(this.time)}`);
    this.requestDraw();
  }

  /** Stops playback. */
  pause() {
    if (this.playing) this.announce(`paused at ${fmtClock(this.time)}`);
    this.playing = false;
    this.playBtn.textContent = '▶ Play';
  }

  /** Sets the speed factor (simulated seconds per real second). */
  setSpeed(x) {
    if (isNum(x) && x > 0) {
      this.speed = x;
      if (![...this.speedSel.options].some((o) => Number(o.value) === x))
        this.speedSel.append(el('option', { value: x }, `${x}×`));
      this.speedSel.value = String(x);
    }
  }

  /**
   * Jumps just past the start of the next event (sorted start times) whose
   * jump target lies after the current time, so an event starting right now
   * (e.g. at t = 0) is not skipped, and pressing again moves on.
   */
  jumpTo(starts, eps) {
    const t = this.time;
    for (let i = lowerBound(starts, t - 0.01); i < starts.length; i++) {
      const target = starts[i] + eps(i);
      if (target > t + 1e-9) {
        this.setTime(target);
        return starts[i];
      }
    }
    return null;
  }

  /** Jumps to the next wait; returns its start time, or null. */
  nextWait() {
    const m = this.model;
    return m ? this.jumpTo(m.waitStarts, (i) => Math.min(1e-3, m.waits[i].duration / 2)) : null;
  }

  /** Jumps to the next deadlock; returns its time, or null. */
  nextDeadlock() {
    const m = this.model;
    return m ? this.jumpTo(m.deadlockTimes, () => 1e-3) : null;
  }

  /** Jumps back to the previous wait or deadlock. */
  prevEvent() {
    const m = this.model;
    if (!m) return;
    const t = this.time - 0.01;
    const wi = lowerBound(m.waitStarts, t) - 1;
    const di = lowerBound(m.deadlockTimes, t) - 1;
    const best = Math.max(wi >= 0 ? m.waits[wi].time : -1, di >= 0 ? m.deadlocks[di].time : -1);
    this.setTime(best >= 0 ? best + 1e-3 : m.t0);
  }

  /** Keyboard: space toggles play, arrows step by 0.5 % of the run. */
  key(e) {
    if (!this.model || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.target.closest?.('input:not([type=range]), select, textarea, dialog')) return;
    // Space and Enter on a focused button press that button, as everywhere else.
    const onButton = Boolean(e.target.closest?.('button, a[href], summary'));
    const m = this.model;
    /** Runs a jump and says where it went. */
    const jump = (what, t) => this.announce(t == null ? `no next ${what}` : `${what} at ${fmtClock(t)}`);
    if (e.key === ' ' && !onButton) {
      e.preventDefault();
      if (this.playing) this.pause();
      else this.play();
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      if (e.target === this.slider) return;
      e.preventDefault();
      this.setTime(this.time + (e.key === 'ArrowRight' ? 1 : -1) * m.duration * 0.005);
    } else if (e.key === 'Home' || e.key === 'End') {
      if (e.target === this.slider) return;
      e.preventDefault();
      this.setTime(e.key === 'Home' ? m.t0 : m.duration);
      this.announce(e.key === 'Home' ? 'start' : 'end');
    } else if (e.key === 'w') jump('wait', this.nextWait());
    else if (e.key === 'd') jump('deadlock', this.nextDeadlock());
    else if (e.key === 'e') {
      this.prevEvent();
      this.announce(`back to ${fmtClock(this.time)}`);
    } else if (e.key === '?') this.toggleHelp();
    else if (e.key === 'Escape' && !this.help.hidden) this.toggleHelp();
  }

  /** Shows or hides the keyboard help overlay. */
  toggleHelp() {
    this.help.hidden = !this.help.hidden;
    if (!this.help.hidden) this.help.querySelector('button')?.focus();
  }

  /** Schedules one animation frame (no-op when one is pending). */
  requestDraw() {
    if (this.driven) this.driven.requestDraw();
    else if (!this.raf && !this.disposed) this.raf = requestAnimationFrame(this.tick);
  }

  /** One animation frame: advance time when playing, draw, record the frame time. */
  tick(now) {
    this.raf = 0;
    if (this.disposed || !this.model) return;
    const t0 = performance.now();
    if (this.playing) {
      const dt = Math.min(0.25, Math.max(0, (now - this.lastNow) / 1000));
      this.lastNow = now;
      this.time += dt * this.speed;
      if (this.time >= this.model.duration) {
        this.time = this.model.duration;
        this.pause();
      }
    }
    this.draw();
    recordFrame(performance.now() - t0);
    if (this.playing) this.requestDraw();
  }

  /** Computes the robot states at the current time and draws table, Gantt and panel. */
  draw() {
    const m = this.model;
    if (!m) return;
    const t = this.time;
    for (let i = 0; i < m.robots.length; i++) robotStateAt(m.robots[i], t, this.states[i]);
    applyDeadlocks(m, t, this.states);
    this.table.draw(t, this.states);
    this.gantt.draw(t, this.follow);
    this.updateDom(m, t);
  }

  /**
   * Updates slider, time text and the robot state rows (only what changed).
   *
   * @param {ReturnType<typeof buildModel>} m the loaded trace
   * @param {number} t
   */
  updateDom(m, t) {
    if (Math.abs(parseFloat(this.slider.value) - t) > 1e-9) this.slider.value = String(t);
    const text = `${t.toFixed(1)} s / ${fmtClock(m.duration)}`;
    if (text !== this.lastTimeText) {
      this.timeText.textContent = text;
      this.lastTimeText = text;
      this.weldsDoneText.textContent = String(upperBound(m.weldSegEnds, t));
      const clock = fmtClock(t);
      this.slider.setAttribute('aria-valuetext', `${clock} of ${fmtClock(m.duration)}`);
      if (document.activeElement !== this.timeInput) this.timeInput.value = clock;
      this.events.setTime(t);
    }
    for (let i = 0; i < this.states.length; i++) {
      const s = this.states[i];
      const r = m.robots[i];
      const weld = s.motion >= 0 && r.motions[s.motion].weld != null ? String(r.motions[s.motion].weld) : '';
      const st = stateText(s);
      const key = `${st}|${weld}`;
      const row = this.rowCache[i];
      if (row.key === key) continue;
      row.key = key;
      row.chip.style.borderColor = frameColor(s);
      row.state.textContent = st;
      row.state.className = s.deadlock ? 'st-deadlock' : s.phase === 'wait' ? 'st-wait' : '';
      row.weld.textContent = weld;
    }
  }

  /** The robot positions at the current time, {id: [x, y]}. */
  positions() {
    const out = {};
    if (!this.model) return out;
    const s = newState();
    for (const r of this.model.robots) {
      robotStateAt(r, this.time, s);
      out[r.id] = [s.x, s.y];
    }
    return out;
  }

  /** Stops the loop and detaches listeners. */
  dispose() {
    this.disposed = true;
    this.pause();
    if (this.raf) cancelAnimationFrame(this.raf);
    this.resizeObserver.disconnect();
    window.removeEventListener('keydown', this.onKey);
    if (appState.player === this) appState.player = null;
  }
}

/**
 * The start of a re-planned trace, in words: t0, the welds done before and the robots down then.
 *
 * @param {ReturnType<typeof buildModel>} m
 */
function replanInfo(m) {
  const down = m.robots
    .filter((r) => r.downUntil > m.t0)
    .map((r) => `${r.id} ${r.downUntil === Infinity ? 'for good' : `until ${fmtClock(r.downUntil)}`}`);
  return el(
    'p',
    { id: 'replan-info', class: 'replan-info' },
    `Re-planned from t0 = ${fmtClock(m.t0)}: ${m.doneBefore.length} welds done before`,
    down.length ? `; down: ${down.join(', ')}` : '; no robot down',
    '.',
  );
}

/**
 * A short summary of a trace model (used by hooks and loadTrace).
 *
 * @param {ReturnType<typeof buildModel>} m
 */
function traceSummary(m) {
  return {
    name: m.name,
    robots: m.robots.length,
    welds: m.welds.length,
    motions: m.robots.reduce((n, r) => n + r.n, 0),
    occupancy: m.occupancy.length,
    regions: m.regions.length,
    waits: m.waits.length,
    deadlocks: m.deadlocks.length,
    execution: m.execution,
    interlocks: m.interlocks.length,
    makespan: m.makespan,
    duration: m.duration,
    t0: m.t0,
    events: m.events.length,
    bottleneck: m.figures.filter((f) => f.bottleneck).map((f) => f.id),
    warnings: m.warnings.slice(),
  };
}
