"""JSON over HTTP with urllib: bearer token, typed errors, and retries with capped exponential
backoff when the server cannot be reached (restarting, or not up yet).

A call is retried only where repeating it is harmless: reads, and job submission (the server
deduplicates it), on any connection failure; other writes (cancel, requeue, fits) only when the
connection was refused, i.e. the request never arrived."""
import errno
import http.client
import json
import random
import socket
import time
import urllib.error
import urllib.parse
import urllib.request

from .errors import ConnectionFailed, UnexpectedReply, api_error

# Failures in which the request cannot have reached the server.
_NOT_SENT = (ConnectionRefusedError, socket.gaierror)


class Transport:
    def __init__(self, url, token=None, timeout=60.0, retries=6, backoff=0.5, max_backoff=10.0,
                 on_retry=None):
        if not url.startswith(("http://", "https://")):
            url = "http://" + url
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout
        self.retries = retries
        self.backoff = backoff
        self.max_backoff = max_backoff
        # Called as on_retry(attempt, delay, error) before each retry (progress output, tests).
        self.on_retry = on_retry

    def request(self, method, path, body=None, query=None, idempotent=None, raw=False):
        """Returns the decoded JSON reply (or the bytes with raw=True); raises ApiError
        subclasses for HTTP errors and ConnectionFailed when every attempt failed to connect."""
        if idempotent is None:
            idempotent = method in ("GET", "HEAD")
        if query:
            q = {k: _query_value(v) for k, v in query.items() if v is not None}
            if q:
                path = f"{path}?{urllib.parse.urlencode(q)}"
        data = None if body is None else json.dumps(body).encode()
        attempt = 0
        while True:
            attempt += 1
            try:
                return self._once(method, path, data, raw)
            except (urllib.error.URLError, OSError, http.client.HTTPException) as e:
                reason = getattr(e, "reason", e)
                not_sent = isinstance(reason, _NOT_SENT) or getattr(reason, "errno", None) == errno.ECONNREFUSED
                if attempt > self.retries or not (idempotent or not_sent):
                    raise ConnectionFailed(self.url, str(reason), attempt) from e
                delay = min(self.max_backoff, self.backoff * 2 ** (attempt - 1))
                delay *= 0.75 + 0.5 * random.random()  # jitter: many clients do not retry in step
                if self.on_retry:
                    self.on_retry(attempt, delay, reason)
                time.sleep(delay)

    def _once(self, method, path, data, raw):
        req = urllib.request.Request(self.url + path, data=data, method=method)
        if data is not None:
            req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as r:
                payload = r.read()
                status = r.status
        except urllib.error.HTTPError as e:
            text = e.read()
            try:
                err = json.loads(text)
            except ValueError:
                err = None
            if not isinstance(err, dict):
                err = {"error": text.decode(errors="replace").strip()[:300] or e.reason}
            raise api_error(e.code, err.get("error") or e.reason, err.get("field"), method, path) from None
        if raw:
            return payload
        if not payload:
            return {}
        try:
            return json.loads(payload)
        except ValueError:
            raise UnexpectedReply(f"{method} {path}: HTTP {status} reply is not JSON: {payload[:200]!r}") from None


def _query_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)
