#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_routes (tests/fuzz/corpus/routes/): raw HTTP/1.1 requests,
separated by lines "===", covering every route with valid and typical bad bodies. Rerun after
adding a route: /usr/bin/python3 tests/fuzz/make_route_seeds.py"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus", "routes")

SPEC = {"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": 1, "strain_transient": 0.1,
        "strain_measure": 0.2, "series_blocks": 4, "campaign": "c"}
QS = {"phi": 0.84, "method": "qs", "N": 16, "seed": 2, "strain_transient": 0.01,
      "strain_measure": 0.02, "series_blocks": 4, "qs": {"dgamma": 1e-3}, "campaign": "c"}
SUMMARY = {"S": 1e-3, "S_err": 1e-4, "P": 1e-2, "P_err": 1e-3, "z": 3.9, "steps": 100,
           "wall_seconds": 0.5, "samples": 4}


def req(method, path, body=None, headers=(), length=True, chunked=False):
    lines = [f"{method} {path} HTTP/1.1", "Host: 127.0.0.1"]
    lines += list(headers)
    data = b""
    if body is not None:
        data = body if isinstance(body, bytes) else (
            body.encode() if isinstance(body, str) else json.dumps(body).encode())
        lines.append("Content-Type: application/json")
        if chunked:
            lines.append("Transfer-Encoding: chunked")
            half = len(data) // 2
            parts = [data[:half], data[half:]]
            data = b"".join(b"%x\r\n%s\r\n" % (len(p), p) for p in parts if p) + b"0\r\n\r\n"
        elif length:
            lines.append(f"Content-Length: {len(data)}")
    return ("\r\n".join(lines) + "\r\n\r\n").encode() + data


LEASE = ["X-Lease: $LEASE"]
SEEDS = {
    "health_and_lists": [req("GET", "/api/health"), req("GET", "/api/jobs?status=queued&limit=5&offset=0&since=0"),
                         req("GET", "/api/jobs/1"), req("GET", "/api/points?format=csv&per=seed&mu=0"),
                         req("GET", "/api/fits?campaign=c"), req("GET", "/api/fit-models"),
                         req("GET", "/api/fit-tasks/1"), req("GET", "/nowhere")],
    "submit_one": [req("POST", "/api/jobs", SPEC), req("GET", "/api/jobs/1"), req("POST", "/api/jobs/1/cancel")],
    "submit_batch": [req("POST", "/api/jobs", {"jobs": [SPEC, QS]}), req("GET", "/api/jobs?campaign=c")],
    "submit_bad": [req("POST", "/api/jobs", {"jobs": [SPEC, {"phi": "x"}]}),
                   req("POST", "/api/jobs", "[[[[[[[[[[]]]]]]]]]]"),
                   req("POST", "/api/jobs", "{\"phi\": 0.85,"),
                   req("POST", "/api/jobs", {"jobs": [], "priority": 1})],
    "submit_chunked": [req("POST", "/api/jobs", SPEC, chunked=True)],
    "submit_lengthless": [req("POST", "/api/jobs", SPEC, length=False)],
    "worker_cycle": [req("POST", "/api/jobs", SPEC),
                     req("POST", "/api/worker/claim", {"worker": "w1"}),
                     req("POST", "/api/worker/jobs/$ID/heartbeat",
                         {"progress": 0.5, "running": {"strain": 0.1},
                          "series": [{"index": 0, "row": {"strain": 0.05, "S": 1e-3}}]}, LEASE),
                     req("PUT", "/api/worker/jobs/$ID/checkpoint", b"CHECKPOINT", LEASE),
                     req("GET", "/api/worker/jobs/$ID/checkpoint", None, LEASE),
                     req("PUT", "/api/worker/jobs/$ID/result", b"\x89HDF\r\n\x1a\nRESULT", LEASE),
                     req("POST", "/api/worker/jobs/$ID/complete",
                         {"summary": SUMMARY, "series": [{"strain": 0.1, "S": 1e-3}]}, LEASE),
                     req("GET", "/api/jobs/$ID/result.h5"), req("GET", "/api/jobs/$ID/series"),
                     req("GET", "/api/points"), req("GET", "/api/fits")],
    "worker_fail": [req("POST", "/api/jobs", QS),
                    req("POST", "/api/worker/claim", {"worker": "w2"}),
                    req("POST", "/api/worker/jobs/$ID/fail", {"error": "boom", "retry": True}, LEASE),
                    req("POST", "/api/worker/claim", {"worker": "w2"}),
                    req("POST", "/api/worker/jobs/$ID/fail", {"error": "boom", "retry": "yes"}, LEASE)],
    "worker_bad": [req("POST", "/api/worker/claim", {"worker": 5}),
                   req("POST", "/api/worker/claim", [1, 2]),
                   req("POST", "/api/worker/jobs/1/heartbeat", {"progress": "half"}, ["X-Lease: x"]),
                   req("POST", "/api/worker/jobs/99999999999999999999/complete", {"summary": {}}, ["X-Lease: x"]),
                   req("POST", "/api/worker/jobs/1/complete", {"summary": 1}),
                   req("POST", "/api/worker/jobs/1/release", {"reason": "signal", "checkpointed": True}, ["X-Lease: x"])],
    "fits": [req("POST", "/api/jobs", {"jobs": [SPEC, QS]}),
             req("POST", "/api/fits", {"campaign": "c", "model": "jammed_fraction"}),
             req("POST", "/api/fits", {"campaign": "c", "model": "scaling", "case": "A", "bootstrap": 10}),
             req("POST", "/api/fits", {"campaign": 1, "model": ["x"]}),
             req("GET", "/api/fit-tasks/1")],
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, reqs in SEEDS.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(b"\n===\n".join(reqs))


if __name__ == "__main__":
    main()
