// A client session written against the types openapi-typescript generates
// from openapi/openapi.json: .ci/run type-checks it with `tsc --strict`, then
// compiles it and runs it against the real binary (fetch only, Node 18+):
//   node session.js BASE_URL
import type { components, paths } from "./weldpath";

type Schemas = components["schemas"];
type Layout = Schemas["Layout"];
type Plan = Schemas["Plan"];
type SubmitJob = Schemas["SubmitJob"];
type Job = Schemas["Job"];
type JobPage = Schemas["JobPage"];
type SolveResult = Schemas["SolveResult"];
type RobustResult = Schemas["RobustResult"];
type Summary = Schemas["Summary"];
type TraceFile = Schemas["TraceFile"];
type ChromeTrace = Schemas["ChromeTrace"];
type ParetoFront = Schemas["ParetoFront"];
type Problem = Schemas["Problem"];

/** The JSON body of a 200 answer of `GET path`. */
type Ok<P extends keyof paths, M extends "get" | "post"> = paths[P][M] extends {
  responses: { 200: { content: { "application/json": infer T } } };
}
  ? T
  : never;

const base = process.argv[2] ?? "http://127.0.0.1:8080";

async function call<T>(method: "GET" | "POST", path: string, body?: unknown, headers: Record<string, string> = {}): Promise<T> {
  const r = await fetch(base + path, {
    method,
    headers: body === undefined ? headers : { "content-type": "application/json", ...headers },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  if (!r.ok) {
    const problem = (await r.json()) as Problem;
    throw new Error(`${method} ${path}: ${problem.status} ${problem.type}: ${problem.detail}`);
  }
  return (await r.json()) as T;
}

/** An inline layout: one robot, one weld. */
const layout: Layout = {
  name: "cell A",
  table: { width: 2000, height: 1000 },
  defaults: { travel_speed: 100, weld_speed: 10, descend_time: 0, sense_time: 0, ascend_time: 0, service_time: 0 },
  interference: { delta_along: 100, delta_across: 100 },
  robots: [{ id: "R1", home: [0, 0], reach: { min: [0, 0], max: [2000, 1000] } }],
  workpieces: [{ id: "P", origin: [0, 0], welds: [{ id: "W1", start: [1000, 0], end: [1000, 300] }] }],
};
const plan: Plan = { sequences: { R1: ["W1"] } };

function isRobust(r: SolveResult | RobustResult): r is RobustResult {
  return "mode" in r && r.mode === "robust";
}

async function finished(id: string): Promise<Job> {
  for (;;) {
    const job = await call<Ok<"/v1/jobs/{id}", "get">>("GET", `/v1/jobs/${id}`);
    if (job.status === "succeeded" || job.status === "failed" || job.status === "cancelled") return job;
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
}

async function main(): Promise<void> {
  const submit: SubmitJob = { layout, warm_start_plan: plan, parameters: { population: 4, generations: 5, seed: 7 } };
  const job = await call<Job>("POST", "/v1/jobs", submit, { "Idempotency-Key": "ts-session-1" });
  const done = await finished(job.id);
  const page = await call<JobPage>("GET", "/v1/jobs?page_size=1");
  const first: Job | undefined = page.items[0];
  const result = await call<SolveResult | RobustResult>("GET", `/v1/jobs/${done.id}/result`);
  if (isRobust(result)) throw new Error("a makespan job answered a robust result");
  const best: Plan = result.plan;
  const summary = await call<Summary>("POST", "/v1/simulate", { layout, plan: best });
  const trace = await call<TraceFile>("POST", "/v1/simulate/trace.json", { layout, plan: best });
  const chrome = await call<ChromeTrace>("GET", `/v1/jobs/${done.id}/trace.chrome.json`);
  const robust = await call<Job>("POST", "/v1/jobs", {
    layout,
    parameters: { population: 4, generations: 3, seed: 2, objective: "robust", final_samples: 10 },
  } satisfies SubmitJob);
  await finished(robust.id);
  const front = await call<ParetoFront>("GET", `/v1/jobs/${robust.id}/pareto`);
  const robustResult = await call<SolveResult | RobustResult>("GET", `/v1/jobs/${robust.id}/result`);
  const frontSize: number = isRobust(robustResult) ? robustResult.front_size : 0;
  console.log(
    `${done.status} ${first?.id ?? "-"}: makespan ${summary.makespan}, ${trace.motions.length} motions, ` +
      `${chrome.traceEvents.length} chrome events, front ${front.items.length}/${frontSize}`,
  );
}

main().catch((e: unknown) => {
  console.error(e);
  process.exit(1);
});
