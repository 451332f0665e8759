// @ts-check
// JSDoc shapes of the API's answers that the viewer reads (openapi/openapi.json
// is the contract; these name only the members the viewer uses). Types only:
// the module exports nothing at run time.

/**
 * @typedef {object} JobProgress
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
 * @property {JobProgress | null} progress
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

export {};
