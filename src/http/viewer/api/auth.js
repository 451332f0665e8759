// @ts-check
import { ApiError } from './client.js';
import { appState } from '../app-state.js';
import { TOKEN_KEY } from '../constants.js';
import { $ } from '../util/dom.js';

/** Asks for the API token once (a shared promise); rejects when the user declines. */
export function askToken(message) {
  if (appState.authDeclined)
    return Promise.reject(
      new ApiError(401, { title: 'Unauthorized', detail: 'An API token is required. Use "Enter API token" above.' }),
    );
  if (!appState.tokenPrompt) {
    appState.tokenPrompt = showTokenDialog(message).finally(() => {
      appState.tokenPrompt = null;
    });
  }
  return appState.tokenPrompt;
}

/** Shows the token dialog; resolves when a token was entered and stored. */
function showTokenDialog(message) {
  return new Promise((resolve, reject) => {
    const dlg = $('#token-dialog');
    const input = $('#token-input');
    $('#token-message').textContent = message || 'This server needs an API token (Authorization: Bearer …).';
    input.value = '';
    /** Stores the token on OK; remembers a refusal on cancel/Escape. */
    const onClose = () => {
      dlg.removeEventListener('close', onClose);
      const token = input.value.trim();
      if (dlg.returnValue === 'ok' && token) {
        appState.token = token;
        sessionStorage.setItem(TOKEN_KEY, token);
        $('#auth-button').hidden = true;
        resolve(token);
      } else {
        appState.authDeclined = true;
        $('#auth-button').hidden = false;
        reject(new ApiError(401, { title: 'Unauthorized', detail: 'An API token is required.' }));
      }
    };
    dlg.addEventListener('close', onClose);
    dlg.showModal();
    input.focus();
  });
}
