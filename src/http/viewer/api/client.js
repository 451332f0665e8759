// @ts-check
import { askToken } from './auth.js';
import { appState } from '../app-state.js';
import { fill, saveBlob } from '../util/dom.js';
import { obj } from '../util/num.js';
import { errorBox } from '../views/widgets.js';
import { errorMessage, isAbort } from '../util/error.js';

/** An HTTP error carrying the RFC 9457 problem details. */
export class ApiError extends Error {
  /** Builds the error from a status and a (possibly partial) problem object. */
  constructor(status, problem = {}) {
    super(problem.detail || problem.title || `HTTP ${status}`);
    this.status = status;
    this.title = problem.title || `HTTP ${status}`;
    this.detail = problem.detail || '';
    this.type = problem.type || '';
    this.errors = Array.isArray(problem.errors) ? problem.errors : [];
  }
}

/** Reads the problem body of a failed response (JSON or text). */
export async function problemOf(res) {
  let body = {};
  try {
    const text = await res.text();
    try {
      body = JSON.parse(text);
    } catch {
      body = { title: `${res.status} ${res.statusText}`.trim(), detail: text.slice(0, 300) };
    }
  } catch {
    /* empty body */
  }
  return new ApiError(res.status, obj(body));
}

/**
 * Calls the API on this origin with the bearer token. On 401 it asks for the
 * token (one dialog shared by all callers) and retries. `raw` returns the
 * Response itself (for streams); otherwise the parsed JSON body.
 *
 * @typedef {object} ApiOptions
 * @property {string} [method] HTTP method, GET by default
 * @property {unknown} [body] a JSON value, or a string sent as is
 * @property {Record<string, string>} [headers] extra request headers
 * @property {boolean} [raw] return the Response itself
 * @property {AbortSignal} [signal] aborts the request
 *
 * @param {string} path
 * @param {ApiOptions} [options]
 * @returns {Promise<any>}
 */
export async function api(path, { method = 'GET', body, headers = {}, raw = false, signal } = {}) {
  for (let attempt = 0; attempt < 4; attempt++) {
    const h = new Headers(headers);
    if (appState.token) h.set('Authorization', `Bearer ${appState.token}`);
    /** @type {string | undefined} */
    const payload = body == null ? undefined : typeof body === 'string' ? body : JSON.stringify(body);
    if (payload != null && !h.has('Content-Type')) h.set('Content-Type', 'application/json');
    if (!h.has('Accept')) h.set('Accept', 'application/json, application/problem+json');
    let res;
    try {
      res = await fetch(path, { method, headers: h, body: payload, signal });
    } catch (err) {
      if (isAbort(err)) throw err;
      // fetch rejects only when no answer came at all.
      throw new ApiError(0, {
        title: 'The server cannot be reached',
        detail: `No answer from ${location.host || 'the server'} (${errorMessage(err)}). Is weldpath serve running? The page retries by itself where it can.`,
      });
    }
    if (res.status === 401) {
      await askToken(appState.token ? 'The server rejected the token. Enter it again.' : null);
      continue;
    }
    if (raw) return res;
    if (!res.ok) throw await problemOf(res);
    if (res.status === 204) return null;
    const text = await res.text();
    if (!text) return null;
    try {
      return JSON.parse(text);
    } catch {
      throw new ApiError(res.status, { title: 'Bad response', detail: 'The server sent something that is not JSON.' });
    }
  }
  throw new ApiError(401, { title: 'Unauthorized', detail: 'The API token was not accepted.' });
}

/** Downloads a trace through fetch (so the bearer token is sent) and saves it as a file. */
export async function downloadTrace(path, name, msg) {
  try {
    const res = await api(path, { raw: true, headers: { Accept: '*/*' } });
    if (!res.ok) throw await problemOf(res);
    saveBlob(await res.blob(), name);
  } catch (err) {
    fill(msg, errorBox(err, 'Download failed'));
  }
}

// JSDoc shapes of the API's answers that the viewer reads (openapi/openapi.json
// is the contract; these name only the members the viewer uses).

/**
 * @typedef {object} Progress
 * @property {number} generation
 * @property {number} best_objective
 * @property {number} best_makespan
 * @property {number} best_deadlocks
 * @property {number} evaluations
 * @property {number} elapsed_s
 * @property {number} [front_size]
 * @property {number} [hypervolume]
 */

/**
 * @typedef {object} Job
 * @property {string} id
 * @property {string} status queued, running, succeeded, failed or cancelled
 * @property {string | null} layout_id
 * @property {Record<string, unknown> & { generations?: number, objective?: string }} parameters
 * @property {string} created_at
 * @property {string | null} started_at
 * @property {string | null} finished_at
 * @property {Progress | null} progress
 * @property {string | null} [stop_reason] generations, time_limit, stagnation, target or cancelled
 * @property {string} [error]
 */

/**
 * @typedef {object} Generation
 * @property {number} generation
 * @property {number} elapsed_s
 * @property {number} evaluations
 * @property {number} best_objective
 * @property {number} best_makespan
 * @property {number} best_deadlocks
 * @property {number} mean_objective
 * @property {number} worst_objective
 * @property {number[] | null} ranked
 * @property {[number, number][]} [front]
 * @property {number} [front_size]
 * @property {number} [hypervolume]
 */

/**
 * @typedef {object} MonteCarlo
 * @property {number} samples
 * @property {number} nominal_makespan
 * @property {number} mean_makespan
 * @property {number} p95_makespan
 * @property {number} mean_added_wait
 * @property {number} deadlock_probability
 */

/**
 * @typedef {object} FrontPoint
 * @property {number} [index]
 * @property {number} makespan
 * @property {number} deadlocks
 * @property {number} robustness
 * @property {number} [objective]
 * @property {MonteCarlo} [monte_carlo]
 */

/**
 * @typedef {object} JobResult
 * @property {string} [mode] `robust` for a Pareto result
 * @property {string} [robustness]
 * @property {number} [front_size]
 * @property {number} [hypervolume]
 * @property {FrontPoint} [fastest]
 * @property {FrontPoint} [knee]
 * @property {FrontPoint} [most_robust]
 * @property {number} [objective]
 * @property {number} [makespan]
 * @property {number} [deadlocks]
 * @property {number} [lower_bound]
 * @property {number | null} [gap]
 * @property {number | null} [improvement]
 * @property {{ source?: string, objective?: number, makespan?: number, deadlocks?: number }} [baseline]
 * @property {number} [generations]
 * @property {number} [evaluations]
 * @property {number} [elapsed_s]
 * @property {string} [stop_reason]
 * @property {number} [seed]
 * @property {unknown[]} [robots]
 */
