// @ts-check
// What a caught value says, whatever was thrown.

/**
 * Whether a caught value is the abort of a fetch or a stream.
 *
 * @param {unknown} err
 * @returns {boolean}
 */
export function isAbort(err) {
  return typeof err === 'object' && err !== null && 'name' in err && err.name === 'AbortError';
}

/**
 * The message of a caught value.
 *
 * @param {unknown} err
 * @returns {string}
 */
export function errorMessage(err) {
  return err instanceof Error ? err.message : String(err);
}
