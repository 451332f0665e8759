// @ts-check
import { ApiError, api, problemOf } from './client.js';

/**
 * Reads a Server-Sent Events stream through fetch (so the Authorization
 * header is sent) and calls onEvent({event, data, id}) for every frame.
 * Resolves when the server ends the stream.
 */
export async function readEventStream(path, { lastEventId, signal, onEvent, onRetry }) {
  const headers = { Accept: 'text/event-stream', 'Cache-Control': 'no-cache' };
  if (lastEventId != null && lastEventId !== '') headers['Last-Event-ID'] = String(lastEventId);
  const res = await api(path, { headers, raw: true, signal });
  if (!res.ok) throw await problemOf(res);
  if (!res.body) throw new ApiError(res.status, { title: 'No stream', detail: 'The response has no body.' });
  const reader = res.body.getReader();
  const decoder = new TextDecoder();
  let buf = '';
  let event = '';
  let data = [];
  let id = null;
  /** Handles one line of the stream, per the SSE parsing rules. */
  const line = (l) => {
    if (l === '') {
      if (data.length) onEvent({ event: event || 'message', data: data.join('\n'), id });
      event = '';
      data = [];
      return;
    }
    if (l[0] === ':') return;
    const c = l.indexOf(':');
    const field = c < 0 ? l : l.slice(0, c);
    let value = c < 0 ? '' : l.slice(c + 1);
    if (value[0] === ' ') value = value.slice(1);
    if (field === 'event') event = value;
    else if (field === 'data') data.push(value);
    else if (field === 'id' && !value.includes('\0')) id = value;
    else if (field === 'retry' && /^\d+$/.test(value)) onRetry?.(Number(value));
  };
  try {
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buf += decoder.decode(value, { stream: true });
      let m;
      const re = /\r\n|\r|\n/g;
      let start = 0;
      while ((m = re.exec(buf)) !== null) {
        // A lone '\r' at the very end may be the first half of '\r\n'.
        if (m[0] === '\r' && m.index === buf.length - 1) break;
        line(buf.slice(start, m.index));
        start = m.index + m[0].length;
      }
      buf = buf.slice(start);
    }
    buf += decoder.decode();
    buf = buf.replace(/\r$/, '');
    if (buf) line(buf);
    line('');
  } finally {
    reader.releaseLock?.();
  }
}
