"""Typed errors of the client: one class per way a call can go wrong, so scripts can catch
exactly what they handle (a 409 on cancel, an unreachable server) and let the rest propagate."""


class ShearjamError(Exception):
    """Base class of every error this package raises."""


class ApiError(ShearjamError):
    """The server answered with an HTTP error; `field` names the offending input when it says."""

    def __init__(self, status, message, field=None, method=None, path=None):
        self.status = status
        self.message = message
        self.field = field
        self.method = method
        self.path = path
        where = f"{method} {path}: " if method else ""
        named = f" (field {field})" if field else ""
        super().__init__(f"{where}HTTP {status}: {message}{named}")


class BadRequest(ApiError):
    """400: the request (a spec, a filter, a fit) was refused; `field` says which part."""


class Unauthorized(ApiError):
    """401: the server needs a token (SHEARJAM_TOKEN_FILE / --token-file) or refused it."""


class NotFound(ApiError):
    """404: no such job, task or result (yet)."""


class Conflict(ApiError):
    """409: the job is in a state that does not allow the call (cancel a finished job, ...)."""


class PayloadTooLarge(ApiError):
    """413: a batch or body beyond the server's limits."""


class ServerError(ApiError):
    """5xx: the server failed or has the feature switched off (fits disabled: 503)."""


class ConnectionFailed(ShearjamError):
    """The server could not be reached, even after the retries with backoff."""

    def __init__(self, url, reason, attempts):
        self.url = url
        self.reason = reason
        self.attempts = attempts
        super().__init__(f"cannot reach {url} after {attempts} attempts: {reason}")


class UnexpectedReply(ShearjamError):
    """The server answered 2xx with something this client does not understand."""


class WaitTimeout(ShearjamError):
    """wait() gave up before the campaign finished; `counts` is the last status count."""

    def __init__(self, campaign, seconds, counts):
        self.campaign = campaign
        self.counts = counts
        super().__init__(f"campaign {campaign} not finished after {seconds:g} s ({format_counts(counts)})")


class CampaignError(ShearjamError):
    """A campaign file or sweep that cannot be expanded; `field` names the part."""

    def __init__(self, message, field=None):
        self.field = field
        super().__init__(f"{field}: {message}" if field else message)


_BY_STATUS = {400: BadRequest, 401: Unauthorized, 404: NotFound, 409: Conflict, 413: PayloadTooLarge}


def api_error(status, message, field=None, method=None, path=None):
    """The ApiError subclass for an HTTP status."""
    cls = _BY_STATUS.get(status, ServerError if status >= 500 else ApiError)
    return cls(status, message, field, method, path)


def format_counts(counts):
    return " ".join(f"{k}={v}" for k, v in counts.items())
