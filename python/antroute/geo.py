"""Geography: cell coordinates to WGS-84 through a local east-north projection (azimuthal
equidistant, centred on the scenario's `map.geo_origin`), with pyproj."""

from __future__ import annotations

from functools import lru_cache
from typing import Any


@lru_cache(maxsize=32)
def _transformers(lat0: float, lon0: float) -> tuple[Any, Any]:
    from pyproj import CRS, Transformer

    local = CRS.from_proj4(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84")
    wgs84 = CRS.from_epsg(4326)
    return (
        Transformer.from_crs(local, wgs84, always_xy=True),
        Transformer.from_crs(wgs84, local, always_xy=True),
    )


class GeoFrame:
    """The projection of one geo-referenced scenario (its JSON definition)."""

    def __init__(self, scenario: dict[str, Any]):
        m = scenario["map"]
        if m.get("geo_origin") is None:
            raise ValueError(
                f"{scenario['name']}: map.geo_origin: the scenario is not geo-referenced; add "
                "geo_origin = [latitude, longitude] to its [map] table for exports in degrees"
            )
        self.lat0, self.lon0 = m["geo_origin"]
        self.cell_km = m["cell_km"]
        self.cruise_alt_m = m.get("cruise_alt_m", 100.0)
        self.alt_reference = m.get("alt_reference", "relative")
        self._to_geo, self._from_geo = _transformers(self.lat0, self.lon0)

    def to_latlon(self, x_cells: float, y_cells: float) -> tuple[float, float]:
        """[latitude, longitude] of a point in cell units."""
        lon, lat = self._to_geo.transform(
            x_cells * self.cell_km * 1e3, y_cells * self.cell_km * 1e3
        )
        return lat, lon

    def from_latlon(self, lat: float, lon: float) -> tuple[float, float]:
        """Cell units of a latitude and longitude."""
        x, y = self._from_geo.transform(lon, lat)
        return x / 1e3 / self.cell_km, y / 1e3 / self.cell_km

    def circle(self, cx: float, cy: float, r: float, n: int = 72) -> list[tuple[float, float]]:
        """A circle in cell units as a closed ring of [latitude, longitude]."""
        import math

        ring = [
            self.to_latlon(
                cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)
            )
            for k in range(n)
        ]
        return [*ring, ring[0]]
