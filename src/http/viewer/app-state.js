// @ts-check
// The viewer's one piece of shared mutable state, in place of module globals:
// the API token and its prompt, the page and player on screen, the job page's
// chart state for the hooks, and the frame-time ring buffer.
import { TOKEN_KEY } from './constants.js';

/**
 * @typedef {object} Page
 * @property {() => void} dispose stops the page's timers, streams and listeners
 * @property {import('./views/player.js').Player} [player] the page's player, if it has one
 * @property {(text: string) => void} [setName] shows the loaded trace's name
 * @property {() => number} [rows] job rows listed
 * @property {(trace: unknown) => any} [load] loads a trace (file mode)
 * @property {(a: unknown, b: unknown) => Promise<any>} [loadPair] loads two traces (compare page)
 * @property {(doc: unknown) => Promise<any>} [loadDrift] loads a drift document (drift page)
 * @property {() => any} [state] the compare page's state
 */

/**
 * @typedef {object} AppState
 * @property {string | null} token the bearer token, kept in sessionStorage
 * @property {Promise<string> | null} tokenPrompt the open token dialog, shared by all callers
 * @property {boolean} authDeclined the user declined to give a token
 * @property {import('./views/player.js').Player | null} player the player on screen
 * @property {Page | null} page the page on screen
 * @property {any} jobView the job page's chart state, for the hooks
 * @property {number[]} frameTimes draw times of the last animation frames, ms
 * @property {boolean} standalone the page is the self-contained file (`weldpath viewer --out`): no server
 * @property {unknown} fileTrace the trace last opened in file mode, for its robot sheet
 * @property {unknown} compareTrace the second trace of a file-mode comparison
 */

/** @type {AppState} */
export const appState = {
  token: sessionStorage.getItem(TOKEN_KEY) || null,
  tokenPrompt: null,
  authDeclined: false,
  player: null,
  page: null,
  jobView: null,
  frameTimes: [],
  standalone: document.documentElement.hasAttribute('data-standalone'),
  fileTrace: null,
  compareTrace: null,
};
