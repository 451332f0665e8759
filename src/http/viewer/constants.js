// @ts-check
/** Frame colour of a robot per basic motion kind (the legend uses these). */
export const KIND_COLORS = {
  approach: '#42a5f5',
  descend: '#ab47bc',
  sense: '#26c6da',
  weld: '#ffee58',
  ascend: '#7e57c2',
  retreat: '#a1887f',
  service: '#e0e0e0',
  return: '#66bb6a',
};

export const WAIT_COLOR = '#ff9800';

export const DEADLOCK_COLOR = '#ff1744';

export const IDLE_COLOR = '#607d8b';

export const WELD_TODO_COLOR = '#7d8fa3';

export const WELD_DONE_COLOR = '#00e676';

export const WELD_ACTIVE_COLOR = '#b9f6ca';

/** Welds done before a re-planned trace's t0: the welded green, dimmed. */
export const WELD_DONE_BEFORE_ALPHA = 0.45;

/** Frame of a robot that is down (a re-planned trace's start state). */
export const DOWN_COLOR = '#9e9e9e';

/** Motion kinds during which the torch is down at the weld. */
export const TORCH_KINDS = new Set(['descend', 'sense', 'weld', 'ascend']);

export const SPEEDS = [1, 10, 50, 200, 1000];

export const DEFAULT_SPEED = 50;

/** How many frame times the ring buffer keeps. */
export const FRAME_SAMPLES = 300;

export const POLL_MS = 2000;

export const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);

export const TOKEN_KEY = 'weldpath.apiToken';
/** The version of the weldpath-trace format the viewer reads. */
export const TRACE_VERSION = 2;
/**
 * The event kinds of a trace's `events` list the viewer shows: waits and
 * deadlocks of the simulator, interlock waits of an interlocked execution.
 */
export const EVENT_KINDS = ['wait', 'deadlock', 'interlock_wait'];
/** Colour of interlock arrows and interlock waits: not the wait orange nor the deadlock red. */
export const INTERLOCK_COLOR = '#18ffff';
/** Colour of two robots in one region at once: not the deadlock red. */
export const OVERLAP_COLOR = '#e040fb';
/** Colour of the bottleneck robot's marks. */
export const BOTTLENECK_COLOR = '#ffd740';
