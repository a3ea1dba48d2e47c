"""Python client of a shearjam server (standard library only).

    from shearjam_client import Client
    c = Client("http://127.0.0.1:8080", token=None)
    c.submit("campaigns/demo.json"); c.wait("demo")
    rows = c.points("demo", method="qs", mu=0)

See docs/client.md in the shearjam repository.
"""
from .campaign import expand, load as load_campaign
from .client import Client, read_token
from .errors import (ApiError, BadRequest, CampaignError, Conflict, ConnectionFailed, NotFound, PayloadTooLarge,
                     ServerError, ShearjamError, Unauthorized, UnexpectedReply, WaitTimeout)
from .records import Records

__version__ = "0.2.0"
__all__ = ["Client", "read_token", "expand", "load_campaign", "Records", "ShearjamError", "ApiError", "BadRequest",
           "Unauthorized", "NotFound", "Conflict", "PayloadTooLarge", "ServerError", "ConnectionFailed",
           "UnexpectedReply", "WaitTimeout", "CampaignError"]
