"""The page of ``antroute serve`` (``antroute/web``): ``/``, its icon and its static files."""

from __future__ import annotations

from importlib import resources

from fastapi import APIRouter
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

router = APIRouter()
WEB = resources.files("antroute") / "web"


@router.get("/", include_in_schema=False)
async def index() -> FileResponse:
    with resources.as_file(WEB / "index.html") as page:
        return FileResponse(page, media_type="text/html")


@router.get("/favicon.ico", include_in_schema=False)
async def favicon() -> FileResponse:
    # the page links its icon; this answers the browsers and tools that ask for it anyway
    with resources.as_file(WEB / "favicon.svg") as icon:
        return FileResponse(icon, media_type="image/svg+xml")


def static_files() -> StaticFiles:
    """The page's files, which the application mounts at ``/static``."""
    with resources.as_file(WEB) as folder:
        return StaticFiles(directory=folder)
