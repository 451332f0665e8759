"""The OpenAPI document's schemas against real documents and the real
server: every example layout and plan in the given directory validates
against `Layout` and `Plan`, and for each interference block the schema and
the running server (`POST /v1/layouts`) agree on whether it is valid.

    python schema_examples.py openapi/openapi.json examples http://127.0.0.1:PORT
"""

import copy
import json
import pathlib
import sys
import urllib.error
import urllib.request

import jsonschema
from referencing import Registry, Resource
from referencing.jsonschema import DRAFT202012


def validator(doc, name):
    registry = Registry().with_resource("urn:weldpath", Resource.from_contents(doc, default_specification=DRAFT202012))
    schema = {"$ref": f"urn:weldpath#/components/schemas/{name}"}
    return jsonschema.Draft202012Validator(schema, registry=registry)


def server_accepts(url, document):
    request = urllib.request.Request(
        f"{url}/v1/layouts", data=json.dumps(document).encode(), headers={"Content-Type": "application/json"}
    )
    try:
        with urllib.request.urlopen(request) as response:
            return response.status == 201
    except urllib.error.HTTPError as e:
        if e.code != 422:
            sys.exit(f"POST /v1/layouts answered {e.code}: {e.read()[:300]!r}")
        return False


def main():
    doc = json.loads(pathlib.Path(sys.argv[1]).read_text())
    layout, plan = validator(doc, "Layout"), validator(doc, "Plan")
    checked = 0
    for path in sorted(pathlib.Path(sys.argv[2]).glob("*.json")):
        value = json.loads(path.read_text())
        is_plan = path.name.endswith(".plan.json")
        errors = list((plan if is_plan else layout).iter_errors(value))
        if errors:
            sys.exit(f"{path}: {errors[0].message} at {list(errors[0].absolute_path)}")
        checked += 1
    base = json.loads((pathlib.Path(sys.argv[2]) / "tiny-wait.json").read_text())
    cases = [
        {"enabled": False},
        {"enabled": False, "delta_along": 5},
        {"enabled": True, "delta_along": 50, "delta_across": 50},
        {"delta_along": 50, "delta_across": 50},
        {"enabled": True},
        {"enabled": None, "delta_along": 50},
        {},
        {"enabled": True, "delta_along": None, "delta_across": 50},
    ]
    verdicts = set()
    for interference in cases:
        document = copy.deepcopy(base)
        document["interference"] = interference
        schema, server = layout.is_valid(document), server_accepts(sys.argv[3], document)
        if schema != server:
            sys.exit(f"interference {interference}: the schema says valid={schema}, the server {server}")
        verdicts.add(server)
    assert verdicts == {True, False}, "the cases cover both verdicts"
    print(f"{checked} example documents validate; the schema and the server agree on {len(cases)} interference blocks")


if __name__ == "__main__":
    main()
