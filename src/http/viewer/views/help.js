// @ts-check
// The keyboard help overlay (`?`): every shortcut of the playback.
import { el } from '../util/dom.js';

/** The shortcuts, as the player's key handler implements them. */
export const SHORTCUTS = [
  ['Space', 'play / pause (on a focused button: press the button)'],
  ['← / →', 'step back / forward by 0.5 % of the run'],
  ['Home / End', 'go to the start / the end'],
  ['w', 'next wait'],
  ['d', 'next deadlock'],
  ['e', 'previous wait or deadlock'],
  ['?', 'show / hide this help'],
  ['Esc', 'close this help'],
];

/** The overlay, hidden until `?` is pressed. */
export function helpOverlay() {
  const box = el(
    'div',
    { class: 'help-overlay', id: 'help-overlay', role: 'dialog', 'aria-label': 'keyboard shortcuts', hidden: true },
    el(
      'div',
      { class: 'help-card' },
      el('h3', null, 'Keyboard shortcuts'),
      el(
        'table',
        null,
        el(
          'tbody',
          null,
          SHORTCUTS.map(([k, v]) => el('tr', null, el('th', null, el('kbd', null, k)), el('td', null, v))),
        ),
      ),
      el('p', { class: 'muted' }, 'Gantt: click to seek, wheel to zoom, shift+wheel or drag to pan.'),
      el(
        'button',
        {
          type: 'button',
          onclick: () => {
            box.hidden = true;
          },
        },
        'Close',
      ),
    ),
  );
  return box;
}
