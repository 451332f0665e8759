// Static mode of the browser test: serves the viewer directory the way the
// Rust server does (/viewer -> index.html, /viewer/* -> the assets), the
// sample trace at /sample.trace.json, and a small in-memory mock of the
// /v1 API (jobs, SSE events, generations, result, trace, Pareto front,
// schedules, problem+json errors, optional bearer auth). It lets the viewer
// be tested before, and independently of, the real service.

import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import path from 'node:path';

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
};

/**
 * The policy the real service sends on /viewer (the lead's security
 * middleware): the mock sends exactly this, so any inline script, inline style
 * attribute or foreign load in the viewer is a console error that fails the test.
 */
export const VIEWER_CSP =
  "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; " +
  "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/** A small deterministic PRNG (mulberry32). */
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** Synthetic generation records: a converging best, a ranked population, and (robust) a front. */
function makeGenerations(count, { seed, population = 40, robust = false, base = 3600 }) {
  const r = rng(seed);
  const out = [];
  let best = base + 3200;
  for (let g = 0; g <= count; g++) {
    best = Math.min(best, base + 3200 * Math.exp(-g / 7) + r() * 60);
    const ranked = [];
    for (let i = 0; i < population; i++)
      ranked.push(best + (i / population) ** 2 * (1500 + 2500 * Math.exp(-g / 12)) + r() * 40 * (i > 0));
    ranked.sort((a, b) => a - b);
    ranked[0] = best;
    const deadlocks = Math.max(0, Math.round(3 * Math.exp(-g / 5) - 0.3));
    const rec = {
      generation: g,
      elapsed_s: g * 0.35,
      evaluations: (g + 1) * population,
      best_objective: best + deadlocks * 1000,
      best_makespan: best,
      best_deadlocks: deadlocks,
      mean_objective: ranked.reduce((s, v) => s + v, 0) / population + deadlocks * 400,
      worst_objective: ranked[population - 1] + deadlocks * 1000,
      ranked: ranked.map((v) => Math.fround(v)),
    };
    if (robust) {
      const n = 3 + Math.min(6, Math.floor(g / 4));
      rec.front = Array.from({ length: n }, (_, i) => [
        best + i * (90 + 30 * r()),
        20 + i * 35 * (1 + g / 40) + r() * 10,
      ]);
      rec.hypervolume = 1e5 * (1 - Math.exp(-g / 9));
      delete rec.best_deadlocks;
    }
    out.push(rec);
  }
  return out;
}

/** The RFC 9457 problem body. */
function problem(status, title, detail, extra = {}) {
  return { type: `/problems/${title.toLowerCase().replace(/[^a-z]+/g, '-')}`, title, status, detail, ...extra };
}

/**
 * Starts the static + mock server on 127.0.0.1, port 0.
 * Returns {url, jobs: {done, robust, running, failed}, close()}.
 */
export async function startStaticServer({
  dir,
  tracePath,
  token = null,
  runningGenerations = 30,
  tickMs = 80,
  port: listenPort = 0,
  driftTracePath = null,
}) {
  const traceText = await readFile(tracePath, 'utf8');
  const trace = JSON.parse(traceText);
  // The drift playback's interlocked side: a trace with interlocks (the best plan's), else the same trace.
  const driftTrace = driftTracePath ? JSON.parse(await readFile(driftTracePath, 'utf8')) : trace;
  const makespan = trace.summary?.makespan ?? 3000;
  const now = Date.now();
  /** An ISO time dt ms from server start. */
  const iso = (dt) => new Date(now + dt).toISOString();
  /** Effective job parameters with overrides. */
  const params = (extra) => ({
    population: 40,
    generations: 30,
    time_limit_s: 60,
    stagnation_generations: 200,
    target_objective: null,
    lambda: 1000,
    seed: 42,
    strategy: 'memetic',
    local_search: true,
    threads: 1,
    ...extra,
  });

  const jobs = new Map();
  /** Adds a mock job. */
  const add = (job) => jobs.set(job.id, job);
  const doneGens = makeGenerations(30, { seed: 1, base: makespan * 0.8 });
  // Stopped by stagnation after 30 of 800 generations: listed as finished, with its stop reason.
  add({
    id: 'job-done-0001',
    status: 'succeeded',
    layout_id: 'lay-1',
    parameters: params({ generations: 800 }),
    created_at: iso(-600000),
    started_at: iso(-590000),
    finished_at: iso(-560000),
    gens: doneGens,
    stop_reason: 'stagnation',
    error: null,
  });
  const robustGens = makeGenerations(30, { seed: 2, robust: true, base: makespan * 0.8 });
  add({
    id: 'job-robust-0002',
    status: 'succeeded',
    layout_id: 'lay-1',
    parameters: params({ objective: 'robust' }),
    created_at: iso(-500000),
    started_at: iso(-490000),
    finished_at: iso(-450000),
    gens: robustGens,
    stop_reason: 'generations',
    error: null,
  });
  add({
    id: 'job-failed-0003',
    status: 'failed',
    layout_id: 'lay-2',
    parameters: params({}),
    created_at: iso(-400000),
    started_at: iso(-399000),
    finished_at: iso(-398000),
    gens: [],
    error: 'layout copy could not be read',
  });
  // Live jobs reveal one generation per tick from the first request on.
  const running = {
    id: 'job-running-0004',
    status: 'running',
    layout_id: 'lay-1',
    parameters: params({ generations: runningGenerations }),
    created_at: iso(-10000),
    started_at: iso(-9000),
    finished_at: null,
    gens: makeGenerations(runningGenerations, { seed: 3, base: makespan * 0.8 }),
    error: null,
    live: true,
    t0: null,
  };
  add(running);
  let created = 0;
  const sseConnections = [];
  /** The drift requests answered: path and query, in order. */
  const driftRequests = [];
  /**
   * A `weldpath-drift` document: the mock has no simulator, so A is the sample
   * trace run free, B the drift trace run interlocked, whatever the scenario;
   * the Monte Carlo figures are made up from their makespans.
   */
  const driftDoc = (q) => {
    const figures = (t, pDeadlock) => ({
      samples: Number(q.get('samples') ?? 500),
      p50_makespan: t.summary.makespan * 1.01,
      mean_makespan: t.summary.makespan * 1.015,
      p95_makespan: t.summary.makespan * 1.04,
      deadlock_probability: pDeadlock,
    });
    return {
      format: 'weldpath-drift',
      version: 1,
      seed: Number(q.get('seed') ?? 1),
      scenario: Number(q.get('scenario') ?? 0),
      distribution: q.get('distribution') ?? 'uniform',
      perturbation: Number(q.get('perturbation') ?? 0.1),
      free: { ...trace, execution: 'free' },
      interlocked: { ...driftTrace, execution: 'interlocked' },
      figures: { free: figures(trace, 0.25), interlocked: figures(driftTrace, 0) },
    };
  };

  /** How many generations of job are visible now (advances the running job). */
  const visible = (job) => {
    if (!job.live) return job.gens.length;
    if (job.t0 == null) job.t0 = Date.now();
    const n = Math.min(job.gens.length, Math.floor((Date.now() - job.t0) / tickMs));
    if (n > 0 && job.status === 'queued') {
      job.status = 'running';
      job.started_at = new Date().toISOString();
    }
    if (n === job.gens.length && job.status === 'running') {
      job.status = 'succeeded';
      job.stop_reason = 'generations';
      job.finished_at = new Date().toISOString();
    }
    return n;
  };
  /** The job body as the API returns it. */
  const body = (job) => {
    const n = visible(job);
    const last = job.gens[n - 1];
    const progress = last
      ? {
          generation: last.generation,
          best_objective: last.best_objective,
          best_makespan: last.best_makespan,
          best_deadlocks: last.best_deadlocks ?? 0,
          evaluations: last.evaluations,
          elapsed_s: last.elapsed_s,
        }
      : null;
    if (progress && last.front)
      Object.assign(progress, { front_size: last.front.length, hypervolume: last.hypervolume });
    return {
      id: job.id,
      status: job.status,
      layout_id: job.layout_id,
      parameters: job.parameters,
      created_at: job.created_at,
      started_at: job.started_at,
      finished_at: job.finished_at,
      progress,
      stop_reason: job.stop_reason ?? null,
      error: job.error,
    };
  };
  const pareto = Array.from({ length: 6 }, (_, i) => ({
    schedule_id: i,
    index: i,
    makespan: makespan * 0.82 + i * 120,
    deadlocks: 0,
    robustness: 25 + i * 40,
    monte_carlo: {
      samples: 500,
      nominal_makespan: makespan * 0.82 + i * 120,
      mean_makespan: makespan * 0.85 + i * 110,
      p95_makespan: makespan * 0.9 + i * 95,
      mean_added_wait: 60 - i * 8,
      deadlock_probability: Math.max(0, 0.3 - i * 0.06),
    },
  }));
  /** The result body of a finished job. */
  const result = (job) => {
    const last = job.gens[job.gens.length - 1];
    const baseline = {
      source: 'naive',
      objective: trace.summary?.objective ?? makespan,
      makespan,
      deadlocks: trace.summary?.deadlocks ?? 0,
    };
    const common = {
      lower_bound: makespan * 0.7,
      baseline,
      generations: last.generation,
      evaluations: last.evaluations,
      elapsed_s: last.elapsed_s,
      seed: 42,
      stop_reason: job.stop_reason ?? 'generations',
    };
    if (job.parameters.objective === 'robust') {
      /** A front point as the result's fastest/knee/most_robust. */
      const pick = (i) => ({ ...pareto[i], objective: pareto[i].makespan });
      return {
        mode: 'robust',
        robustness: 'slack',
        front_size: pareto.length,
        hypervolume: last.hypervolume,
        fastest: pick(0),
        knee: pick(2),
        most_robust: pick(5),
        front: pareto,
        ...common,
        plan: { sequences: {} },
      };
    }
    const ms = last.best_makespan;
    return {
      objective: last.best_objective,
      makespan: ms,
      deadlocks: last.best_deadlocks,
      gap: (ms - common.lower_bound) / common.lower_bound,
      improvement: 1 - ms / makespan,
      ...common,
      plan: { sequences: {} },
      robots: (trace.summary?.robots ?? []).map((r) => ({ ...r, travel_distance: 12345 })),
    };
  };

  /** Sends JSON (or problem+json when status >= 400). */
  const send = (res, status, value, headers = {}) => {
    const type = status >= 400 ? 'application/problem+json' : 'application/json';
    res.writeHead(status, { 'Content-Type': type, 'Cache-Control': 'no-store', ...headers });
    res.end(typeof value === 'string' ? value : JSON.stringify(value));
  };
  /** Reads a request body as text. */
  const readBody = (req) =>
    new Promise((resolve) => {
      let s = '';
      req.on('data', (c) => {
        s += c;
      });
      req.on('end', () => resolve(s));
    });

  /** Serves one static file of the viewer directory. */
  const serveFile = async (res, name) => {
    // Module paths may have folders (views/player.js); nothing may leave the directory.
    const rel = path.posix.normalize(name);
    if (rel.startsWith('..') || path.isAbsolute(rel)) return send(res, 404, problem(404, 'Not Found', `no asset ${name}`));
    const file = path.join(dir, rel);
    try {
      const data = await readFile(file);
      // A strict CSP, so that any inline script/style or foreign load in the
      // viewer shows up as a console error and fails the test.
      res.writeHead(200, {
        'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream',
        'Cache-Control': 'no-cache',
        'Content-Security-Policy': VIEWER_CSP,
        'X-Content-Type-Options': 'nosniff',
      });
      res.end(data);
    } catch {
      send(res, 404, problem(404, 'Not Found', `no asset ${name}`));
    }
  };

  /** Streams Server-Sent Events for a job, honouring Last-Event-ID. */
  const events = (req, res, job) => {
    res.writeHead(200, { 'Content-Type': 'text/event-stream', 'Cache-Control': 'no-store', Connection: 'keep-alive' });
    const last = req.headers['last-event-id'];
    sseConnections.push({ job: job.id, lastEventId: last ?? null });
    // New jobs drop their first stream after a few events, to exercise the
    // viewer's reconnect with Last-Event-ID.
    let budget = job.dropFirstStream ? 5 : Infinity;
    job.dropFirstStream = false;
    let next = last != null && /^\d+$/.test(last) ? Number(last) + 1 : 0;
    res.write(': weldpath mock\nretry: 500\n\n');
    const timer = setInterval(() => {
      const n = visible(job);
      while (next < n) {
        if (budget-- <= 0) {
          clearInterval(timer);
          res.end();
          return;
        }
        const g = job.gens[next];
        // CRLF line ends on purpose: the viewer's parser must accept all three kinds.
        res.write(`event: progress\r\nid: ${g.generation}\r\ndata: ${JSON.stringify(g)}\r\n\r\n`);
        next++;
      }
      if (job.status !== 'running' && job.status !== 'queued') {
        res.write(`event: status\ndata: ${JSON.stringify(body(job))}\n\n`);
        clearInterval(timer);
        res.end();
      }
    }, tickMs / 2);
    req.on('close', () => clearInterval(timer));
  };

  /** Routes one request. */
  const handle = async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    const p = url.pathname;
    if (req.method === 'GET' && (p === '/viewer' || p === '/viewer/' || p === '/index.html'))
      return serveFile(res, 'index.html');
    if (req.method === 'GET' && p.startsWith('/viewer/')) return serveFile(res, p.slice('/viewer/'.length));
    if (req.method === 'GET' && p === '/sample.trace.json') {
      res.writeHead(200, { 'Content-Type': 'application/json' });
      return res.end(traceText);
    }
    if (!p.startsWith('/v1/')) return send(res, 404, problem(404, 'Not Found', `no route ${p}`));
    if (token && req.headers.authorization !== `Bearer ${token}`)
      return send(res, 401, problem(401, 'Unauthorized', 'missing or wrong bearer token'), {
        'WWW-Authenticate': 'Bearer',
      });
    const parts = p.split('/').filter(Boolean).slice(1).map(decodeURIComponent);
    if (req.method === 'POST' && parts[0] === 'layouts' && parts.length === 1) {
      let layout;
      try {
        layout = JSON.parse(await readBody(req));
      } catch (e) {
        return send(res, 400, problem(400, 'Malformed JSON', e.message));
      }
      if (!Array.isArray(layout?.robots))
        return send(
          res,
          422,
          problem(422, 'Validation Error', 'the layout is invalid', {
            errors: [{ path: '/robots', message: 'required' }],
          }),
        );
      return send(
        res,
        201,
        {
          id: `lay-new-${++created}`,
          name: layout.name ?? 'layout',
          created_at: new Date().toISOString(),
          welds: layout.welds?.length ?? 0,
          robots: layout.robots.length,
        },
        { Location: `/v1/layouts/lay-new-${created}` },
      );
    }
    if (parts[0] !== 'jobs') return send(res, 404, problem(404, 'Not Found', `no route ${p}`));
    if (parts.length === 1 && req.method === 'POST') {
      const b = JSON.parse((await readBody(req)) || '{}');
      const id = `job-new-${String(++created).padStart(4, '0')}`;
      const parameters = params({ ...(b.parameters ?? {}), generations: runningGenerations });
      const gens = makeGenerations(runningGenerations, {
        seed: 10 + created,
        base: makespan * 0.8,
        robust: parameters.objective === 'robust',
      });
      add({
        id,
        status: 'queued',
        layout_id: b.layout_id ?? null,
        parameters,
        created_at: new Date().toISOString(),
        started_at: null,
        finished_at: null,
        gens,
        error: null,
        live: true,
        t0: null,
        dropFirstStream: true,
      });
      return send(res, 202, body(jobs.get(id)), { Location: `/v1/jobs/${id}` });
    }
    if (parts.length === 1) {
      const status = url.searchParams.get('status');
      const items = [...jobs.values()]
        .reverse()
        .filter((j) => !status || j.status === status)
        .map(body);
      return send(res, 200, { items, next_page_token: null });
    }
    const job = jobs.get(parts[1]);
    if (!job) return send(res, 404, problem(404, 'Not Found', `no job ${parts[1]}`));
    const rest = parts.slice(2).join('/');
    const finished = job.status === 'succeeded' || job.status === 'cancelled';
    if (req.method === 'POST' && rest === 'cancel') {
      if (job.status !== 'queued' && job.status !== 'running')
        return send(res, 409, problem(409, 'Conflict', 'the job has finished'));
      job.gens = job.gens.slice(0, Math.max(1, visible(job)));
      job.live = false;
      job.status = 'cancelled';
      job.stop_reason = job.started_at ? 'cancelled' : null;
      job.finished_at = new Date().toISOString();
      return send(res, 202, body(job));
    }
    if (req.method !== 'GET') return send(res, 405, problem(405, 'Method Not Allowed', req.method));
    if (rest === '') return send(res, 200, body(job));
    if (rest === 'events') return events(req, res, job);
    if (rest === 'generations') {
      const from = Number(url.searchParams.get('from') ?? 0);
      const limit = Math.min(100, Number(url.searchParams.get('limit') ?? 100));
      const items = job.gens
        .slice(0, visible(job))
        .filter((g) => g.generation >= from)
        .slice(0, limit);
      return send(res, 200, { items, next_page_token: null });
    }
    if (!finished) return send(res, 409, problem(409, 'Conflict', `job is ${job.status}`));
    if (rest === 'result') return send(res, 200, result(job));
    if (rest === 'trace') return send(res, 200, traceText);
    if (rest === 'pareto') {
      if (job.parameters.objective !== 'robust') return send(res, 409, problem(409, 'Conflict', 'not a robust job'));
      return send(res, 200, { items: pareto });
    }
    if (parts[2] === 'schedules' && parts[4] === 'trace' && Number(parts[3]) < pareto.length)
      return send(res, 200, traceText);
    if (rest === 'drift' || (parts[2] === 'schedules' && parts[4] === 'drift' && Number(parts[3]) < pareto.length)) {
      driftRequests.push(`${p}${url.search}`);
      return send(res, 200, driftDoc(url.searchParams));
    }
    return send(res, 404, problem(404, 'Not Found', `no route ${p}`));
  };

  const server = createServer((req, res) => {
    handle(req, res).catch((e) => send(res, 500, problem(500, 'Internal Server Error', String(e))));
  });
  await new Promise((resolve) => server.listen(listenPort, '127.0.0.1', resolve));
  const { port } = server.address();
  return {
    url: `http://127.0.0.1:${port}`,
    jobs: { done: 'job-done-0001', robust: 'job-robust-0002', failed: 'job-failed-0003', running: running.id },
    sseConnections,
    driftRequests,
    close: () =>
      new Promise((resolve) => {
        server.closeAllConnections?.();
        server.close(() => resolve());
      }),
  };
}

// Standalone: node static-server.mjs VIEWER_DIR TRACE_FILE [PORT] serves the
// viewer and the mock API for manual use (open http://127.0.0.1:PORT/viewer).
if (process.argv[1] && path.resolve(process.argv[1]) === path.resolve(new URL(import.meta.url).pathname)) {
  const [dir, tracePath, port] = process.argv.slice(2);
  if (!dir || !tracePath) {
    console.error('usage: node static-server.mjs VIEWER_DIR TRACE_FILE [PORT]');
    process.exit(2);
  }
  const srv = await startStaticServer({
    dir,
    tracePath,
    port: Number(port || 0),
    runningGenerations: 200,
    tickMs: 250,
  });
  console.log(`viewer: ${srv.url}/viewer   (mock API under ${srv.url}/v1)`);
}
