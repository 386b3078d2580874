"""Keep-out zones and the arm's capsules as a plain dict and back (what trajectory files record).

``{"zones": [{"type": "sphere", "name": ..., "center": [x, y, z], "radius": r}, ...],
"link_radius": [upper, fore], "elbow_only": false}``; types and fields as the shapes'
(``plane``: point, normal; ``sphere``: center, radius; ``box``: center, size, rotation (3x3
rows); ``cylinder``: center, radius, height or null). Metres, world frame.
"""

from __future__ import annotations

from ..errors import ArmangleError, InvalidArgumentError
from .body import ArmBody
from .shapes import SHAPE_TYPES

__all__ = ["keep_out_description", "keep_out_from_description"]

#: The fields each type records.
_FIELDS = {"plane": ("point", "normal"), "sphere": ("center", "radius"), "box": ("center", "size", "rotation"),
           "cylinder": ("center", "radius", "height")}


def _value(v):
    return v.tolist() if hasattr(v, "tolist") else v


def keep_out_description(shapes, body: ArmBody) -> dict:
    """The plain dict of keep-out ``shapes`` and the ``body`` checked against them."""
    zones = []
    for s in shapes:
        kind = next(k for k, cls in SHAPE_TYPES.items() if isinstance(s, cls))
        zones.append({"type": kind, "name": s.name, **{f: _value(getattr(s, f)) for f in _FIELDS[kind]}})
    return {"zones": zones, "link_radius": [body.upper, body.fore], "elbow_only": body.elbow_only}


def keep_out_from_description(d) -> tuple:
    """(shapes, body) of a description; :class:`InvalidArgumentError` naming the bad part."""
    if not isinstance(d, dict) or not isinstance(d.get("zones"), list):
        raise InvalidArgumentError("keep_out must be a table with a list of zones", argument="keep_out")
    shapes = []
    for i, z in enumerate(d["zones"]):
        if not isinstance(z, dict) or z.get("type") not in SHAPE_TYPES:
            raise InvalidArgumentError(f"keep_out.zones[{i}] must be a table whose type is one of {', '.join(SHAPE_TYPES)}",
                                       argument="keep_out")
        cls, fields = SHAPE_TYPES[z["type"]], _FIELDS[z["type"]]
        try:
            shapes.append(cls(name=z.get("name", z["type"]), **{f: z[f] for f in fields if f in z}))
        except (ArmangleError, TypeError) as exc:
            raise InvalidArgumentError(f"keep_out.zones[{i}]: {exc}", argument="keep_out") from exc
    radius = d.get("link_radius")
    try:
        body = ArmBody(*radius, elbow_only=d.get("elbow_only", False))
    except (ArmangleError, TypeError) as exc:
        raise InvalidArgumentError(f"keep_out.link_radius must be [upper, fore] metres: {exc}", argument="keep_out") from exc
    return tuple(shapes), body
