// @ts-check
import { appState } from './app-state.js';
import { applyDeadlocks, newState, robotStateAt } from './model/robot-state.js';
import { route } from './router.js';
import { upperBound } from './util/num.js';

/**
 * The page on screen after switching to `hash` (when not there already).
 *
 * @param {string} hash
 * @returns {import('./app-state.js').Page}
 */
function pageAt(hash) {
  if (!appState.page || location.hash !== hash) {
    history.pushState(null, '', hash);
    route();
  }
  if (!appState.page) throw new Error(`no page is shown at ${hash}`);
  return appState.page;
}

/** Loads a trace into file mode (switching to #/file first when needed). */
function hookLoadTrace(trace) {
  const page = pageAt('#/file');
  const s = page.load ? page.load(trace) : page.player?.load(trace);
  if (!s) throw new Error('the file page has no player');
  page.setName?.(`loaded by script · ${s.robots} robots · ${s.welds} welds · ${s.motions} motions`);
  return s;
}

/** @type {any} */ (window).weldpathViewer = {
  /** The playback time, s. */
  currentTime: () => (appState.player ? appState.player.time : 0),
  /** The run's duration (makespan), s. */
  duration: () => (appState.player?.model ? appState.player.model.duration : 0),
  /** Robot positions at the current time, {id: [x, y]} in mm. */
  robotPositions: () => (appState.player ? appState.player.positions() : {}),
  /** Bars drawn in the Gantt's bar layer. */
  ganttBarCount: () => (appState.player?.model ? appState.player.gantt.barCount : 0),
  /** Draw time (ms) of the last ~300 animation frames. */
  frameTimes: () => appState.frameTimes.slice(),
  /** True once the table with its trace has been drawn. */
  tableDrawn: () => Boolean(appState.player?.model && appState.player.table.drawn && appState.player.tableCanvas.width > 50),
  /** Sets the playback time, s. */
  setTime: (t) => appState.player?.setTime(t),
  /** Loads a trace object (or JSON text) in file mode; returns its summary. */
  loadTrace: hookLoadTrace,
  /** Starts playback. */
  play: () => appState.player?.play(),
  /** Pauses playback. */
  pause: () => appState.player?.pause(),
  /** True while playing. */
  isPlaying: () => Boolean(appState.player?.playing),
  /** Sets the speed factor. */
  setSpeed: (x) => appState.player?.setSpeed(x),
  /** Jumps to the next wait; returns its start or null. */
  nextWait: () => appState.player?.nextWait() ?? null,
  /** Jumps to the next deadlock; returns its time or null. */
  nextDeadlock: () => appState.player?.nextDeadlock() ?? null,
  /** Summary of the loaded trace, or null. */
  traceSummary: () => appState.player?.summary() ?? null,
  /**
   * A re-planned trace's start as drawn: t0, the welds drawn done before it
   * (with their colour and alpha), the robots greyed in the last frame; null
   * for a trace without a start.
   */
  replanStart: () => {
    const p = appState.player;
    if (!p?.model?.replanned) return null;
    return { t0: p.model.t0, doneBefore: p.table.doneBeforeDrawn.slice(), down: p.table.downDrawn.slice() };
  },
  /** Finished weld segments at the current time. */
  weldsDone: () => (appState.player?.model ? upperBound(appState.player.model.weldSegEnds, appState.player.time) : 0),
  /** Robot states at the current time: {id: {phase, kind, waitingFor, deadlock}}. */
  robotStates: () => {
    const out = {};
    const p = appState.player;
    if (!p?.model) return out;
    const states = p.model.robots.map((r) => robotStateAt(r, p.time, newState()));
    applyDeadlocks(p.model, p.time, states);
    p.model.robots.forEach((r, i) => {
      const s = states[i];
      out[r.id] = {
        phase: s.phase,
        kind: s.kind,
        waitingFor: s.wait ? s.wait.partners : [],
        deadlock: Boolean(s.deadlock),
        down: s.down,
      };
    });
    return out;
  },
  /** Gantt: number of gap connectors and the slack. */
  ganttGaps: () =>
    appState.player?.model
      ? {
          shown: appState.player.showGaps,
          gaps: appState.player.model.gaps.length,
          slack: appState.player.model.slack,
          focus: appState.player.gantt.focusRegion,
          bars: document.querySelectorAll('#gap-bars .gap-row').length,
        }
      : null,
  /** Job rows shown on the jobs page. */
  jobsListed: () => (appState.page?.rows ? appState.page.rows() : 0),
  /** The job page's chart state. */
  jobChart: () =>
    appState.jobView
      ? {
          status: appState.jobView.job?.status ?? null,
          generations: appState.jobView.records.length,
          lastGeneration: appState.jobView.records.length ? appState.jobView.records[appState.jobView.records.length - 1].generation : null,
          ranked: appState.jobView.records.filter((r) => Array.isArray(r.ranked)).length,
          heatmapColumns: appState.jobView.heat?.columns ?? 0,
          result: Boolean(appState.jobView.result),
          robust: appState.jobView.robust,
          fronts: appState.jobView.records.filter((r) => Array.isArray(r.front)).length,
          paretoPoints: appState.jobView.finalPoints.length,
        }
      : null,
  /** Screen positions (CSS px in the canvas) of the final Pareto points. */
  paretoScreenPoints: () => (appState.jobView ? appState.jobView.finalPoints.map((p) => ({ x: p.x, y: p.y, index: p.point.index })) : []),
  /** Loads two traces into the file-mode compare page; resolves to its state. */
  loadCompare: async (a, b) => {
    const page = pageAt('#/file/compare');
    if (!page.loadPair) throw new Error('the compare page cannot load traces');
    return page.loadPair(a, b);
  },
  /** Loads a drift document into the file-mode drift page; resolves to its state. */
  loadDrift: async (doc) => {
    const page = pageAt('#/file/drift');
    if (!page.loadDrift) throw new Error('the drift page cannot load documents');
    return page.loadDrift(doc);
  },
  /** The compare page's state: shared time, both makespans, both players' times, the comparison, the drift playback. */
  compareState: () => (appState.page?.state ? appState.page.state() : null),
  /** The event list of the loaded trace: kind, time, robot, partners, duration. */
  events: () => {
    const model = appState.player?.model;
    if (!model) return [];
    return model.events.map((e) => ({
      kind: e.kind,
      time: e.time,
      robot: model.robots[e.robot].id,
      partners: e.partners,
      duration: e.duration,
    }));
  },
  /** The robot sheet's sections: robot id and weld count of each. */
  sheetSections: () =>
    [...document.querySelectorAll('#robot-sheets .sheet')].map((s) => ({
      robot: s.getAttribute('data-robot'),
      welds: s.querySelectorAll('tbody tr').length,
    })),
  /** The interlock arrows: the robot in focus, the trace's interlocks, arrows in the Gantt and on the table. */
  interlockArrows: () => appState.player?.interlockArrows() ?? null,
  /** Puts a robot's interlocks in focus by id (null: none). */
  focusInterlocks: (id) => {
    const p = appState.player;
    if (!p?.model) return null;
    const i = id == null ? null : p.model.robotIndex.get(String(id));
    p.setInterlockFocus(i ?? null);
    return p.interlockArrows();
  },
  /** The current route (hash). */
  route: () => location.hash,
};
