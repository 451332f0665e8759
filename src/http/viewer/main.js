// @ts-check
import { askToken } from './api/auth.js';
import { appState } from './app-state.js';
import './hooks.js';
import { route } from './router.js';
import { $ } from './util/dom.js';

// Cancel is a plain button so that Enter in the token field means "use token".
$('#token-cancel')?.addEventListener('click', () => $('#token-dialog').close('cancel'));
$('#auth-button')?.addEventListener('click', () => {
  appState.authDeclined = false;
  askToken(null).then(
    () => route(),
    () => {},
  );
});
if (appState.standalone)
  for (const a of document.querySelectorAll('a[data-nav=jobs], a.docs')) a.setAttribute('hidden', '');
window.addEventListener('hashchange', route);
route();
