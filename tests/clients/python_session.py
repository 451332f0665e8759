"""A full session against the real service through the client that
openapi-python-client generates from openapi/openapi.json (.ci/run).

Usage: python_session.py BASE_URL EXAMPLES_DIR, with the generated package
`weldpath_client` on PYTHONPATH. Every call goes through the typed client and
every answer is checked to be the declared model, not a raw dictionary.
"""

import json
import sys
import time
import uuid

from weldpath_client import Client
from weldpath_client.api.jobs import (
    cancel_job,
    get_job,
    job_baseline_trace_csv,
    job_trace_chrome,
    job_trace_csv,
    job_trace_json,
    list_jobs,
    submit_job,
)
from weldpath_client.api.layouts import create_layout, get_layout, list_layouts
from weldpath_client.api.progress import job_events, job_result, list_generations
from weldpath_client.api.robust import job_pareto, job_schedule, job_schedule_trace_json
from weldpath_client.api.simulate import compare, simulate, simulate_trace_chrome, simulate_trace_csv, simulate_trace_json
from weldpath_client.models import (
    ChromeTrace,
    CompareRequest,
    Comparison,
    GenerationPage,
    Job,
    JobPage,
    JobParameters,
    SolveResult,
    JobStatus,
    Layout,
    LayoutDetail,
    LayoutInfo,
    LayoutPage,
    Objective,
    ParetoFront,
    Plan,
    Problem,
    ProblemType,
    RobustResult,
    Robustness,
    Schedule,
    SimulateRequest,
    SubmitJob,
    Summary,
    TraceFile,
)

CSV_HEADER = "robot,weld,kind,start,end,from_x,from_y,to_x,to_y,wait_before,waited_for,deadlock"
FINISHED = {JobStatus.SUCCEEDED, JobStatus.FAILED, JobStatus.CANCELLED}


def expect(value, model):
    """The answer, checked to be the declared model."""
    assert isinstance(value, model), f"expected {model.__name__}, got {type(value).__name__}: {value!r}"
    return value


def wait_finished(client, job_id, timeout_s=120.0):
    started = time.monotonic()
    while True:
        job = expect(get_job.sync(job_id, client=client), Job)
        if job.status in FINISHED:
            return job
        assert time.monotonic() - started < timeout_s, f"job {job_id} did not finish: {job.status}"
        time.sleep(0.05)


def main(base_url, examples):
    client = Client(base_url=base_url, raise_on_unexpected_status=True, timeout=60.0)
    layout_doc = json.load(open(f"{examples}/tiny-deadlock.json"))
    plan_doc = json.load(open(f"{examples}/tiny-deadlock.plan.json"))
    layout = Layout.from_dict(layout_doc)

    # Layouts: store, fetch typed, page through.
    stored = [expect(create_layout.sync(client=client, body=layout), LayoutInfo) for _ in range(3)]
    detail = expect(get_layout.sync(stored[0].id, client=client), LayoutDetail)
    assert isinstance(detail.layout, Layout) and detail.layout.robots[0].id == layout.robots[0].id
    first = expect(list_layouts.sync(client=client, page_size=2), LayoutPage)
    assert len(first.items) == 2 and isinstance(first.items[0], LayoutInfo) and first.next_page_token
    rest = expect(list_layouts.sync(client=client, page_size=2, page_token=first.next_page_token), LayoutPage)
    assert {i.id for i in first.items + rest.items} == {s.id for s in stored}

    # A job with an Idempotency-Key: the repeat gives the same job.
    body = SubmitJob(layout_id=stored[0].id, parameters=JobParameters(population=6, generations=8, seed=3))
    key = uuid.uuid4().hex
    job = expect(submit_job.sync(client=client, body=body, idempotency_key=key), Job)
    again = submit_job.sync_detailed(client=client, body=body, idempotency_key=key)
    assert again.status_code == 200 and expect(again.parsed, Job).id == job.id
    job = wait_finished(client, job.id)
    assert job.status == JobStatus.SUCCEEDED, job

    # Pages of jobs, generations and the typed result.
    other = expect(submit_job.sync(client=client, body=SubmitJob(layout=layout, parameters=JobParameters(
        population=4, generations=3, seed=1))), Job)
    wait_finished(client, other.id)
    page = expect(list_jobs.sync(client=client, page_size=1), JobPage)
    assert len(page.items) == 1 and isinstance(page.items[0], Job) and page.next_page_token
    page2 = expect(list_jobs.sync(client=client, page_size=1, page_token=page.next_page_token), JobPage)
    assert page2.items[0].id != page.items[0].id
    generations = expect(list_generations.sync(job.id, client=client, limit=3), GenerationPage)
    assert [g.generation for g in generations.items] == [0, 1, 2], generations
    rest = expect(list_generations.sync(job.id, client=client, from_=generations.next_from), GenerationPage)
    assert rest.items and rest.items[0].generation == 3
    result = expect(job_result.sync(job.id, client=client), SolveResult)
    assert isinstance(result.plan, Plan) and result.seed == 3 and result.robots

    # Traces: native, Chrome and CSV, for the job, its baseline and any plan.
    trace = expect(job_trace_json.sync(job.id, client=client), TraceFile)
    assert trace.format_ == "weldpath-trace" and trace.summary.objective == result.objective
    chrome = expect(job_trace_chrome.sync(job.id, client=client), ChromeTrace)
    assert any(e.ph.value == "X" for e in chrome.trace_events)
    csv = expect(job_trace_csv.sync(job.id, client=client), str)
    assert csv.splitlines()[0] == CSV_HEADER and len(csv.splitlines()) == len(trace.motions) + 1
    assert expect(job_baseline_trace_csv.sync(job.id, client=client), str).startswith(CSV_HEADER)
    request = SimulateRequest(layout_id=stored[0].id, plan=Plan.from_dict(plan_doc))
    summary = expect(simulate.sync(client=client, body=request), Summary)
    assert summary.robots and summary.makespan > 0
    direct = expect(simulate_trace_json.sync(client=client, body=request), TraceFile)
    assert direct.summary.makespan == summary.makespan
    expect(simulate_trace_chrome.sync(client=client, body=request), ChromeTrace)
    assert expect(simulate_trace_csv.sync(client=client, body=request), str).startswith(CSV_HEADER)
    both = CompareRequest(layout=layout, plans=[Plan.from_dict(plan_doc), result.plan])
    comparison = expect(compare.sync(client=client, body=both), Comparison)
    assert isinstance(comparison.summaries[0], Summary)

    # The event stream of a finished job: its progress and the final status.
    events = expect(job_events.sync(job.id, client=client, last_event_id=5), str)
    assert "event: progress" in events and "event: status" in events, events
    status = [line for line in events.splitlines() if line.startswith("data: ") and '"status"' in line][-1]
    assert Job.from_dict(json.loads(status[6:])).status == JobStatus.SUCCEEDED

    # Cancel a long job.
    long = SubmitJob(layout_id=stored[0].id, parameters=JobParameters(
        population=4, generations=10_000_000, stagnation_generations=10_000_000, time_limit_s=120.0, seed=1))
    running = expect(submit_job.sync(client=client, body=long), Job)
    answer = cancel_job.sync_detailed(running.id, client=client)
    assert answer.status_code == 202 and expect(answer.parsed, Job).id == running.id
    assert wait_finished(client, running.id).status == JobStatus.CANCELLED

    # A typed 422.
    bad = SubmitJob(layout=layout, parameters=JobParameters(population=1))
    problem = expect(submit_job.sync(client=client, body=bad), Problem)
    assert problem.status == 422 and problem.type_ == ProblemType.VALIDATION_ERROR, problem
    assert problem.errors[0].path == "/parameters/population", problem

    # A robust job's front, a schedule and its trace.
    robust = SubmitJob(layout=layout, parameters=JobParameters(
        population=6, generations=4, seed=2, objective=Objective.ROBUST, final_samples=20))
    rjob = wait_finished(client, expect(submit_job.sync(client=client, body=robust), Job).id)
    assert rjob.status == JobStatus.SUCCEEDED, rjob
    front = expect(job_pareto.sync(rjob.id, client=client), ParetoFront)
    assert front.items and front.robustness == Robustness.SLACK
    rresult = expect(job_result.sync(rjob.id, client=client), RobustResult)
    assert rresult.front_size == len(front.items)
    schedule = expect(job_schedule.sync(rjob.id, 0, client=client), Schedule)
    assert isinstance(schedule.plan, Plan)
    expect(job_schedule_trace_json.sync(rjob.id, 0, client=client), TraceFile)
    print(f"python client session: ok ({len(front.items)} front points, {len(trace.motions)} motions)")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
