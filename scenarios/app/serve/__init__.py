"""``bahis serve``: one process holding the world, the knowledge base, the reasoner and any
number of dialogue sessions, behind HTTP (a JSON API, a read-only SPARQL 1.1 Protocol endpoint,
a Server-Sent-Events stream) and a live page.

`Service` is the framework-free core (one lock, so every read sees whole updates);
`scenarios.app.serve.web.make_app` puts it behind Starlette.
"""

from scenarios.app.serve.service import RequestError, Service, ServiceConfig

__all__ = ["RequestError", "Service", "ServiceConfig"]
