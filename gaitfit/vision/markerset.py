"""VideoMarkerSet: a video marker set (configs/markersets/video_*.toml), validated when it is read.

Keys: `markers` (names), `links` (overlay skeleton), `[groups]` (rigid groups, top of
the body first), `[detection]`, `[template]` (standing x, y metres per marker, for
automatic labels), `[depth_m]` (depth behind the calibrated plane), `[model]` (the fit
marker set: model point = marker + offset in its segment's frame, see
gaitfit.vision.landmarks) and `[events]` (the feet's heel and forefoot markers), and for
a landmark set (one marker per landmark, e.g. video_sagittal): `near_side` (whole-body
automatic labels) and `[synthesis]` (how `gaitfit render` makes landmarks a lab trial
lacks: lab marker-set point definitions). Pure Python + numpy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from gaitfit.errors import InputError

SIDES = ("R", "L")
MODEL_KEYS = {"landmark", "axis", "offset_m", "offset_sd_m"}


@dataclass(frozen=True)
class ModelPointDef:
    """Model point = landmark + offset_m (along axis[0] -> axis[1], to its left) in the image plane."""
    name: str
    landmark: str
    axis: tuple[str, str]
    offset_m: tuple[float, float]
    offset_sd_m: float


@dataclass(frozen=True)
class VideoMarkerSet:
    name: str
    names: tuple[str, ...]
    groups: tuple[tuple[int, ...], ...]
    template: dict
    links: tuple
    detection: dict
    marker_diameter_m: float
    path: str
    near_side: str = ""
    depth_m: dict = field(default_factory=dict)
    synthesis: dict = field(default_factory=dict)
    model: dict = field(default_factory=dict)
    events: dict = field(default_factory=dict)

    def __getitem__(self, key: str):
        """Mapping-style access (ms["names"]) kept for the callers written against the dict form."""
        return getattr(self, key)

    def get(self, key: str, default=None):
        return getattr(self, key, default)

    @property
    def is_landmark_set(self) -> bool:
        return bool(self.near_side)

    def side_of(self, name: str) -> str:
        return name.split(".", 1)[0]

    def depths(self) -> tuple[float, ...]:
        """Depth behind the calibrated plane of every marker, in `names` order (0 unless stated)."""
        return tuple(float(self.depth_m.get(n, 0.0)) for n in self.names)


def _expand(table: dict) -> dict:
    out = {}
    for raw, spec in table.items():
        for side in (SIDES if "{S}" in raw else ("",)):
            name = raw.replace("{S}", side)
            out.setdefault(name, _sub(spec, side))
    return out


def _sub(v, side):
    if isinstance(v, str):
        return v.replace("{S}", side)
    if isinstance(v, list):
        return [_sub(x, side) for x in v]
    if isinstance(v, dict):
        return {k: _sub(x, side) for k, x in v.items()}
    return v


def _model(p, table: dict, names) -> dict:
    out = {}
    for name, spec in _expand(table).items():
        unknown = set(spec) - MODEL_KEYS
        if unknown or not MODEL_KEYS - {"offset_sd_m"} <= set(spec):
            raise InputError(f"{p}: [model.{name!r}] expects keys {sorted(MODEL_KEYS)}, found {sorted(spec)}")
        used = [spec["landmark"], *spec["axis"]]
        bad = [n for n in used if n not in names]
        if bad or len(spec["axis"]) != 2 or len(spec["offset_m"]) != 2:
            raise InputError(f"{p}: [model.{name!r}]: landmark and a 2-marker axis from 'markers' and a 2-vector "
                             f"offset_m expected; unknown markers {bad}, axis {spec['axis']}, offset {spec['offset_m']}")
        out[name] = ModelPointDef(name, spec["landmark"], tuple(spec["axis"]),
                                  tuple(float(v) for v in spec["offset_m"]), float(spec.get("offset_sd_m", 0.01)))
    return out


def _groups(p, data, names):
    groups = []
    for g, members in data.get("groups", {}).items():
        missing = [n for n in members if n not in names]
        if missing:
            raise InputError(f"{p}: group {g!r} names markers not in 'markers': {missing}")
        groups.append(tuple(names.index(n) for n in members))
    return tuple(groups)


def _template(p, data, names) -> dict:
    template = data.get("template", {})
    bad = [n for n in template if n not in names]
    if bad:
        raise InputError(f"{p}: [template] names markers not in 'markers': {bad}")
    try:
        template = {n: tuple(float(v) for v in xy) for n, xy in template.items()}
    except (TypeError, ValueError):
        raise InputError(f"{p}: [template] values must be [x, y] metres") from None
    if any(len(xy) != 2 for xy in template.values()):
        raise InputError(f"{p}: [template] values must be [x, y] metres")
    return template


def video_markerset_from_dict(p, data: dict) -> VideoMarkerSet:
    """Validate a parsed video marker set TOML (p: its path, for messages)."""
    names = data.get("markers")
    if not isinstance(names, list) or not names or len(set(names)) != len(names):
        raise InputError(f"{p}: expected 'markers' = a list of distinct names, found {names!r}")
    for a, b in data.get("links", []):
        if a not in names or b not in names:
            raise InputError(f"{p}: link {a!r}-{b!r} names a marker not in 'markers'")
    near = str(data.get("near_side", ""))
    if near not in ("", *SIDES):
        raise InputError(f"{p}: near_side must be R or L, found {near!r}")
    depth = {str(k): float(v) for k, v in data.get("depth_m", {}).items()}
    bad = [n for n in depth if n not in names] + [n for n, v in depth.items() if not -1 < v < 2]
    if bad:
        raise InputError(f"{p}: [depth_m] entries must be markers of the set with -1 < depth < 2 m: {bad}")
    model = _model(p, data.get("model", {}), names)
    return VideoMarkerSet(name=str(data.get("name", getattr(p, "stem", p))), names=tuple(names),
                          groups=_groups(p, data, names), template=_template(p, data, names),
                          links=tuple(tuple(x) for x in data.get("links", [])),
                          detection=dict(data.get("detection", {})),
                          marker_diameter_m=float(data.get("marker_diameter_m", 0.014)), path=str(p),
                          near_side=near, depth_m=depth, synthesis=_expand(data.get("synthesis", {})),
                          model=model, events=dict(data.get("events", {})))
