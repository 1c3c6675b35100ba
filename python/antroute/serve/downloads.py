"""``POST /api/export``: a result JSON as a mission file, as ``antroute export`` writes it."""

from __future__ import annotations

import json
from typing import Literal

from fastapi import APIRouter, HTTPException, Query, Request
from fastapi.responses import Response

from antroute.serve.server import bad

router = APIRouter()

#: The formats of `POST /api/export`: `antroute export`'s, and the result JSON itself.
EXPORT_FORMATS = ("qgc-plan", "wpl", "kml", "geojson", "csv", "json")
#: The file name suffix and media type of each export.
EXPORT_FILES = {
    "qgc-plan": ("plan", "application/json"),
    "wpl": ("waypoints", "text/plain"),
    "kml": ("kml", "application/vnd.google-earth.kml+xml"),
    "geojson": ("geojson", "application/geo+json"),
    "csv": ("csv", "text/csv"),
    "json": ("json", "application/json"),
}


def _not_json(constant: str) -> None:
    raise ValueError(f"{constant} is not a JSON number (JSON has no NaN or Infinity)")


@router.post("/api/export", summary="A result JSON as a mission file, as `antroute export` writes")
async def export_route(
    request: Request,
    format: Literal["qgc-plan", "wpl", "kml", "geojson", "csv", "json"] = Query(),
    path: Literal["lattice", "trajectory"] | None = None,
    every_point: bool = False,
    allow_infeasible: bool = False,
    max_deviation_m: float | None = None,
) -> Response:
    from antroute.io import export

    try:
        result = json.loads(await request.body(), parse_constant=_not_json)
    except (ValueError, RecursionError) as e:  # JSONDecodeError, UnicodeDecodeError too
        raise HTTPException(400, {"message": f"<result>: not a result JSON: {e}"}) from None
    if not isinstance(result, dict) or "scenario_definition" not in result:
        raise HTTPException(
            400, {"message": "<result>: not a result of `antroute plan` or `antroute fly`"}
        )
    name = str(result.get("scenario", "route"))
    suffix, media = EXPORT_FILES[format]
    try:
        # every format, the result JSON too, is checked as `antroute export` checks it
        mission = export.prepare(
            result,
            source="<result>",
            path=path,
            every_point=every_point,
            max_deviation_m=(
                export.DEFAULT_MAX_DEVIATION_M if max_deviation_m is None else max_deviation_m
            ),
            allow_infeasible=allow_infeasible,
        )
        if format == "json":
            text = json.dumps(result, indent=2, allow_nan=False) + "\n"
        else:
            text = export.WRITERS[format](mission)
    except ValueError as e:
        raise bad(e) from None
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)[:80] or "route"
    return Response(
        text,
        media_type=media,
        headers={"Content-Disposition": f'attachment; filename="{safe}.{suffix}"'},
    )
