"""``antroute serve``: the live planning page and its JSON API (FastAPI on granian; install the
``serve`` extra). :func:`create_app` makes the ASGI application of a :class:`ServeConfig`."""

from antroute.serve.app import ServeConfig, create_app

__all__ = ["ServeConfig", "create_app"]
