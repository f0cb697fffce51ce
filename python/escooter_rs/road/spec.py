"""The ``--road`` syntax shared by every command: one parser owning every road kind."""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import ParameterError
from .composite import Road
from .iso8608 import iso8608_from_spec
from .obstacles import OBSTACLE_DEFAULT_X_M, obstacle
from .profile import read_profile_csv

__all__ = ["parse_road", "ROAD_KINDS"]

#: The kinds ``--road`` accepts, in help order.
ROAD_KINDS = ("flat", "obstacle", "profile", "iso8608", "crg")


def _kv(parts: Sequence[str], spec: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for part in parts:
        if "=" not in part:
            raise ParameterError(
                f"invalid road {spec!r}: expected key=value, got {part!r}", "road", spec, "kind:NAME[,key=value...]"
            )
        k, v = part.split("=", 1)
        try:
            out[k.strip()] = float(v)
        except ValueError:
            raise ParameterError(
                f"invalid road {spec!r}: {k}={v!r} is not a number", "road", spec, "numeric values"
            ) from None
    return out


def parse_road(spec: str) -> Road:
    """Parse the ``--road`` syntax shared by every command.

    ``flat``; ``obstacle:A`` (also B, C; ``obstacle:A,x=5.0`` places it at
    5 m); ``profile:FILE.csv`` (``x_m,h_m``); ``iso8608:B[,seed=S,...]`` or
    ``iso8608:phi0=2e-6,w=2`` (see :func:`escooter_rs.road.iso8608.iso8608_from_spec`);
    ``crg:FILE.crg[,v=M]`` (an OpenCRG surface's longitudinal section at lateral offset v,
    :func:`escooter_rs.road.crg.read_crg_section`); several joined by ``+``.
    """
    road = Road()
    for term in spec.split("+"):
        term = term.strip()
        kind, _, rest = term.partition(":")
        if kind == "flat" and not rest:
            continue
        if kind == "obstacle":
            name, *opts = rest.split(",")
            kv = _kv(opts, spec)
            unknown = set(kv) - {"x"}
            if unknown:
                raise ParameterError(
                    f"invalid road {spec!r}: unknown option(s) {sorted(unknown)} (allowed: x)",
                    "road",
                    spec,
                    "obstacle:NAME[,x=M]",
                )
            road = road + obstacle(name, kv.get("x", OBSTACLE_DEFAULT_X_M))
        elif kind == "profile":
            if not rest:
                raise ParameterError(
                    f"invalid road {spec!r}: profile needs a file (profile:FILE.csv)", "road", spec, "profile:FILE.csv"
                )
            road = road + read_profile_csv(rest)
        elif kind == "iso8608":
            road = road + iso8608_from_spec(rest, spec).to_road()
        elif kind == "crg":
            from .crg import crg_from_spec  # the OpenCRG reader is an optional extra

            road = road + crg_from_spec(rest, spec).profile
        else:
            raise ParameterError(
                f"invalid road {spec!r}: unknown kind {kind!r} (known: {', '.join(ROAD_KINDS)})",
                "road",
                spec,
                " | ".join(ROAD_KINDS),
            )
    return road
