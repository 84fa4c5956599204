"""Twelve parametric families of industrial parts, one per kind of the paper's test objects.

The paper's dataset is CAD models of the ABC dataset (GraspFactory, Section 3.1; Appendix A shows
a subset); its test objects are the pieces of a swivel caster and its fasteners (Section 4.1:
hanger, bearing, top plate, wheel, base, axle, elbow joint, kingpin bolt, strut, kingpin nut,
shoulder screw, axle nut, hollow cylinder), and its real-robot parts add brackets and mounts.
Each family here is one kind: a builder (CSG in manifold3d, millimetres) that takes the part's
dimensions, a design space of drawn quantities (:class:`~.space.Dim`: ranges, counts, flags,
choices, each with its basis) and the rules a draw must keep (walls, ligaments, features that
must not meet). The thirteen default objects (``data/objects/``) are points of these families,
built by the same builders (:data:`DEFAULT_OBJECTS`).

The ISO tables below are the standards' nominal values as they are commonly tabulated (taken
from such tables, not from the standards' text); every other range is an estimate or a stated
choice, as its ``basis`` says.

Graspable by construction: every family has a thin dimension whose range ends at or below 60 mm
(its ``grip``), and every part drawn has an extent of at most :data:`GRIP_MAX_MM` along one of
its axes, across the whole part (a draw that breaks it is drawn again, as is one larger than
:data:`MAX_EXTENT_MM` or smaller than :data:`MIN_EXTENT_MM`): the Franka Panda hand opens 80 mm
and the Robotiq 2F-85 85 mm, and the collision check wants the pads ``collide.clearance`` (5 mm)
clear on each side.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from manifold3d import CrossSection, Manifold

from . import FAMILY_NAMES
from .csg import SEG, box, cone, cyl, hex_prism, polygon
from .space import MIN_WALL_MM, Dim

#: a part's largest extent lies between these, mm: the default objects' 1 to 20 cm
MIN_EXTENT_MM, MAX_EXTENT_MM = 10.0, 200.0
#: a part's smallest extent along its own axes is at most this, mm: the Panda's 80 mm opening less
#: twice collide.clearance (5 mm), so that both hands close across the whole part that way
GRIP_MAX_MM = 70.0

W = MIN_WALL_MM


@dataclass(frozen=True)
class Family:
    """One kind of part: its name (the manifest's ``class``), what it is, which of its dimensions
    keeps it graspable, its design space, and the three functions that make a part of it."""

    name: str
    kind: str           # the paper's kind it stands for
    what: str
    grip: str           # the thin dimension that keeps it within the hands' opening
    space: tuple[Dim, ...]
    params: Callable[[dict], Any]        # drawn values -> the builder's dimensions (mm)
    check: Callable[[Any], str | None]   # why these dimensions do not make a sound part, or None
    build: Callable[[Any], Manifold]


def _chamfer_body(across_flats: float, h: float, bottom: bool, top: bool) -> Manifold:
    """A solid of revolution that, intersected with a hexagonal prism of height ``h``, chamfers its
    corners at 30 degrees (as a nut's or a bolt head's), from 0.95 of the flats' radius."""
    r0 = 0.95 * across_flats / 2
    rc = across_flats / 2 / math.cos(math.pi / 6) + 0.5
    rise = (rc - r0) * math.tan(math.pi / 6)
    # every end of the body reaches 1 mm past the prism's (a chamfer's cone continued), so that no
    # face of the intersection is coplanar
    back = 1.0 / math.tan(math.pi / 6)  # the cone's radius 1 mm beyond the end face
    pts = [(0.0, -1.0)]
    pts += [(r0 - back, -1.0), (rc, rise)] if bottom else [(rc, -1.0)]
    pts += [(rc, h - rise), (r0 - back, h + 1.0)] if top else [(rc, h + 1.0)]
    pts += [(0.0, h + 1.0)]
    return polygon(pts).revolve(SEG * 2)


# --- plate ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Plate:
    """A flat plate (the default: the caster's swivel top plate, 90 x 90 x 6 with four slots)."""

    length: float = 90.0      # x
    width: float = 90.0       # y
    thickness: float = 6.0    # z
    holes: int = 4            # 0, 2 (on the x axis) or 4 (near the corners)
    hole_d: float = 9.0
    slot: float = 6.0         # slot length along x between its end holes' centres; 0: round holes
    hole_x: float = 35.0      # hole (slot) centres from the plate's centre
    hole_y: float = 35.0
    centre_d: float = 13.0    # centre hole; 0: none
    chamfer: float = 0.0      # corner chamfer (each leg of the cut); 0: square corners


def build_plate(p: Plate) -> Manifold:
    t = p.thickness
    if p.chamfer > 0:
        x, y, c = p.length / 2, p.width / 2, p.chamfer
        plate = polygon([(-x + c, -y), (x - c, -y), (x, -y + c), (x, y - c), (x - c, y), (-x + c, y),
                         (-x, y - c), (-x, -y + c)]).extrude(t)
    else:
        plate = box(p.length, p.width, t).translate([0, 0, t / 2])
    h = 2 * t + 8  # the through-cutters' length
    hole = cyl(h, p.hole_d / 2, center=True)
    cutter = hole
    if p.slot > 0:
        cutter = hole + hole.translate([p.slot, 0, 0]) + box(p.slot, p.hole_d, h).translate([p.slot / 2, 0, 0])
    spots = {4: [(sx, sy) for sx in (-1, 1) for sy in (-1, 1)], 2: [(-1, 0), (1, 0)]}.get(p.holes, [])
    for sx, sy in spots:
        plate = plate - cutter.translate([sx * p.hole_x - p.slot / 2, sy * p.hole_y, 0])
    if p.centre_d > 0:
        plate = plate - cyl(h, p.centre_d / 2, center=True)
    return plate


PLATE_SPACE = (
    Dim("length", "length (x)", 50, 200),
    Dim("width", "width (y)", 40, 160),
    Dim("thickness", "thickness (z): the grip", 3, 12),
    Dim("holes", "bolt holes: none, two on the long axis, or four near the corners", unit="choice", choices=(0, 2, 4)),
    Dim("hole_d", "bolt hole diameter", 4.5, 13.5, basis="ISO 273 medium clearance holes, M4 to M12"),
    Dim("slotted", "the holes are slots along x", unit="flag", p=0.4),
    Dim("slot", "slot length (between its end holes' centres)", 3, 15),
    Dim("edge", "hole centre to the nearest edges, x hole diameter", 0.8, 2.0, unit="ratio"),
    Dim("centre_hole", "a centre hole", unit="flag", p=0.5),
    Dim("centre_d", "centre hole diameter", 6, 30),
    Dim("chamfered", "the four corners chamfered", unit="flag", p=0.4),
    Dim("chamfer", "corner chamfer (each leg of the cut)", 3, 15),
)


def plate_params(v: dict) -> Plate:
    slot = v["slot"] if v["slotted"] else 0.0
    e = v["edge"] * v["hole_d"]
    return Plate(length=v["length"], width=v["width"], thickness=v["thickness"], holes=v["holes"],
                 hole_d=v["hole_d"], slot=slot, hole_x=v["length"] / 2 - e - slot / 2, hole_y=v["width"] / 2 - e,
                 centre_d=v["centre_d"] if v["centre_hole"] else 0.0, chamfer=v["chamfer"] if v["chamfered"] else 0.0)


def plate_check(p: Plate) -> str | None:
    r, cr, s = p.hole_d / 2, p.centre_d / 2, p.slot / 2
    if cr + W > min(p.length, p.width) / 2:
        return "centre hole too large"
    if p.chamfer > min(p.length, p.width) / 3:
        return "chamfer too large"
    if p.holes:
        if p.length / 2 - (p.hole_x + s) < r + W or (p.holes == 4 and p.width / 2 - p.hole_y < r + W):
            return "holes too near the edges"
        inner = p.hole_x - s - r
        if p.holes == 2 and inner < (cr + W if cr else W / 2):
            return "holes meet (or meet the centre hole)"
        if p.holes == 4:
            if inner < W / 2 or p.hole_y - r < W / 2:
                return "holes meet"
            if cr and math.hypot(p.hole_x - s, p.hole_y) - r - cr < W:
                return "holes meet the centre hole"
            if p.chamfer and (p.length / 2 + p.width / 2 - p.chamfer - (p.hole_x + s) - p.hole_y) / math.sqrt(2) < r + W:
                return "holes meet the chamfers"
    return None


# --- bracket ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Bracket:
    """An angle bracket: two legs at right angles, holes in each, an optional gusset."""

    leg_a: float        # along x (lying)
    leg_b: float        # along z (standing)
    width: float        # y
    thickness: float
    holes_a: int        # 0, 1 (on the centre line) or 2 (at +-width/4)
    holes_b: int
    hole_d: float
    gusset: float = 0.0     # the gusset's legs from the inner corner's mid-thickness; 0: none
    gusset_t: float = 0.0
    chamfer: float = 0.0    # the legs' free corners; 0: square


def _bracket_holes(p: Bracket, leg: float, n: int) -> list[tuple[float, float]]:
    """(distance from the corner, y) of a leg's holes: centred on the leg's free span."""
    start = p.thickness / 2 + p.gusset if (p.gusset and n == 1) else p.thickness
    along = (start + leg - (p.chamfer if n == 2 else 0.0)) / 2
    return [(along, 0.0)] if n == 1 else [(along, -p.width / 4), (along, p.width / 4)] if n == 2 else []


def build_bracket(p: Bracket) -> Manifold:
    t, w, a, b = p.thickness, p.width, p.leg_a, p.leg_b
    solid = polygon([(0, 0), (a, 0), (a, t), (t, t), (t, b), (0, b)]).extrude(w).rotate([90, 0, 0]).translate([0, w / 2, 0])
    if p.gusset > 0:
        g = p.gusset
        rib = polygon([(t / 2, t / 2), (t / 2 + g, t / 2), (t / 2, t / 2 + g)]).extrude(p.gusset_t)
        solid = solid + rib.rotate([90, 0, 0]).translate([0, p.gusset_t / 2, 0])
    if p.chamfer > 0:
        c, y = p.chamfer, w / 2
        plan_a = polygon([(-1, -y - 1), (a - c - 1, -y - 1), (a + 1, -y + c + 1), (a + 1, y - c - 1), (a - c - 1, y + 1),
                          (-1, y + 1)]).extrude(b + 2).translate([0, 0, -1])
        plan_b = polygon([(-y - 1, -1), (y + 1, -1), (y + 1, b - c - 1), (y - c - 1, b + 1), (-y + c + 1, b + 1),
                          (-y - 1, b - c - 1)]).extrude(a + 2).rotate([90, 0, 90]).translate([-1, 0, 0])
        solid = solid ^ plan_a ^ plan_b
    hole = cyl(3 * t, p.hole_d / 2, center=True)
    for x, y in _bracket_holes(p, a, p.holes_a):
        solid = solid - hole.translate([x, y, t / 2])
    for z, y in _bracket_holes(p, b, p.holes_b):
        solid = solid - hole.rotate([0, 90, 0]).translate([t / 2, y, z])
    return solid


BRACKET_SPACE = (
    Dim("leg_a", "lying leg's length, from the outer corner", 25, 120),
    Dim("leg_b", "standing leg's length, from the outer corner", 25, 120),
    Dim("width", "width (y): a grip", 15, 60),
    Dim("thickness", "sheet thickness: the grip", 2.5, 8),
    Dim("holes_a", "holes in the lying leg (2: side by side)", 0, 2, unit="count"),
    Dim("holes_b", "holes in the standing leg", 0, 2, unit="count"),
    Dim("hole_d", "hole diameter", 4.5, 11, basis="ISO 273 medium clearance holes, M4 to M10"),
    Dim("gusseted", "a triangular gusset in the inner corner", unit="flag", p=0.4),
    Dim("gusset", "gusset's legs, x the shorter leg", 0.3, 0.6, unit="ratio"),
    Dim("gusset_t", "gusset thickness", 2, 8),
    Dim("chamfered", "the legs' free corners chamfered", unit="flag", p=0.4),
    Dim("chamfer", "corner chamfer, x width", 0.1, 0.3, unit="ratio"),
)


def bracket_params(v: dict) -> Bracket:
    g = v["gusset"] * min(v["leg_a"], v["leg_b"]) if v["gusseted"] else 0.0
    return Bracket(leg_a=v["leg_a"], leg_b=v["leg_b"], width=v["width"], thickness=v["thickness"], holes_a=v["holes_a"],
                   holes_b=v["holes_b"], hole_d=v["hole_d"], gusset=g, gusset_t=v["gusset_t"] if g else 0.0,
                   chamfer=v["chamfer"] * v["width"] if v["chamfered"] else 0.0)


def bracket_check(p: Bracket) -> str | None:
    t, r = p.thickness, p.hole_d / 2
    if min(p.leg_a, p.leg_b) < t + 10:
        return "legs too short for their thickness"
    if p.gusset and (p.gusset_t > p.width - 2 * W or t / 2 + p.gusset > min(p.leg_a, p.leg_b) - W):
        return "gusset does not fit"
    if p.chamfer and p.chamfer > min(p.leg_a, p.leg_b) - t - W:
        return "chamfer reaches the corner"
    for leg, n in ((p.leg_a, p.holes_a), (p.leg_b, p.holes_b)):
        for along, y in _bracket_holes(p, leg, n):
            start = t / 2 + p.gusset if (p.gusset and n == 1) else t
            if along - r - start < W or leg - along - r < W:
                return "hole does not fit its leg"
            if n == 1 and r + W > p.width / 2:
                return "hole wider than its leg"
            if n == 2:
                if p.width / 4 - r < W:  # W/2 between the two holes' edges would do; W to the leg's edges
                    return "side-by-side holes meet or reach the edges"
                if p.gusset and p.width / 4 - r - p.gusset_t / 2 < W:
                    return "holes meet the gusset"
                if p.chamfer and (p.width / 2 + leg - p.chamfer - along - p.width / 4) / math.sqrt(2) < r + W:
                    return "holes meet the chamfers"
    return None


# --- wheel ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Wheel:
    """A wheel: rim, web and hub revolved (the default: the caster's 100 x 30 wheel)."""

    radius: float = 50.0
    width: float = 30.0
    bore_r: float = 8.0
    hub_r: float = 16.0     # the hub's outer radius
    rim_r: float = 38.0     # the rim's inner radius
    web: float = 10.0       # web thickness; the width: a solid disc
    sides: int = 2          # the web recessed from both faces (2) or one (1)
    holes: int = 0          # lightening holes through the web
    hole_d: float = 0.0
    chamfer: float = 0.0    # on the tread's edges; 0: none


def build_wheel(p: Wheel) -> Manifold:
    r, w = p.radius, p.width
    if p.chamfer > 0:
        c = p.chamfer
        profile = polygon([(p.bore_r, -w / 2), (r - c, -w / 2), (r, -w / 2 + c), (r, w / 2 - c), (r - c, w / 2),
                           (p.bore_r, w / 2)])
    else:
        profile = CrossSection.square([r - p.bore_r, w]).translate([p.bore_r, -w / 2])  # r from bore to radius
    if p.web < w:
        cw = p.rim_r - p.hub_r
        if p.sides == 2:
            ch = (w - p.web) / 2
            cut = (CrossSection.square([cw, ch]).translate([p.hub_r, p.web / 2]) +
                   CrossSection.square([cw, ch]).translate([p.hub_r, -w / 2]))
        else:
            cut = CrossSection.square([cw, w - p.web]).translate([p.hub_r, p.web - w / 2])
        profile = profile - cut
    solid = profile.revolve(SEG * 2)
    rho = (p.hub_r + p.rim_r) / 2
    for k in range(p.holes):
        a = 2 * math.pi * k / p.holes
        solid = solid - cyl(2 * w, p.hole_d / 2, center=True).translate([rho * math.cos(a), rho * math.sin(a), 0])
    return solid.rotate([90, 0, 0])


WHEEL_SPACE = (
    Dim("radius", "outer radius (diameter 50 to 160 mm)", 25, 80),
    Dim("width", "width along the axle: the grip", 12, 50),
    Dim("bore", "bore radius, x radius", 0.1, 0.3, unit="ratio"),
    Dim("hub", "hub's wall (hub radius less bore radius), x radius", 0.1, 0.25, unit="ratio"),
    Dim("rim", "rim's depth (radius less the rim's inner radius), x radius", 0.1, 0.3, unit="ratio"),
    Dim("recessed", "the web thinner than the rim (else a solid disc)", unit="flag", p=0.75),
    Dim("web", "web thickness, x width", 0.2, 0.6, unit="ratio"),
    Dim("sides", "web recessed from both faces (2) or one (1)", 1, 2, unit="count"),
    Dim("holed", "lightening holes through the web", unit="flag", p=0.4),
    Dim("holes", "lightening holes", 3, 6, unit="count"),
    Dim("hole_d", "hole diameter, x the web's radial span", 0.4, 0.8, unit="ratio"),
    Dim("chamfered", "the tread's edges chamfered", unit="flag", p=0.5),
    Dim("chamfer", "tread chamfer, x width", 0.05, 0.2, unit="ratio"),
)


def wheel_params(v: dict) -> Wheel:
    r, w = v["radius"], v["width"]
    bore = v["bore"] * r
    hub = bore + v["hub"] * r
    rim = r - v["rim"] * r
    return Wheel(radius=r, width=w, bore_r=bore, hub_r=hub, rim_r=rim, web=v["web"] * w if v["recessed"] else w,
                 sides=v["sides"], holes=v["holes"] if v["holed"] else 0,
                 hole_d=v["hole_d"] * (rim - hub) if v["holed"] else 0.0,
                 chamfer=v["chamfer"] * w if v["chamfered"] else 0.0)


def wheel_check(p: Wheel) -> str | None:
    if p.hub_r - p.bore_r < 2 * W or p.radius - p.rim_r < 2 * W or p.web < 2 * W:
        return "hub, rim or web too thin"
    if p.rim_r - p.hub_r < 4:
        return "no room for the web"
    if p.chamfer and (p.chamfer > p.width / 4 or p.radius - p.rim_r < p.chamfer + W):
        return "chamfer too large"
    if p.holes:
        rho = (p.hub_r + p.rim_r) / 2
        if p.hole_d < 2 or 2 * rho * math.sin(math.pi / p.holes) < p.hole_d + W:
            return "holes too small or meeting"
        if (p.rim_r - p.hub_r - p.hole_d) / 2 < W:
            return "holes reach the hub or the rim"
    return None


# --- bearing ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Bearing:
    """A ball bearing's envelope: one ring (the default: a 6202-like, 35 x 15 x 11 with seal recesses)."""

    outer_r: float = 17.5
    inner_r: float = 7.5
    width: float = 11.0
    seal_depth: float = 1.2     # seal recesses in both faces; 0: none
    seal_outer_r: float = 15.0
    seal_inner_r: float = 10.5
    flange_r: float = 0.0       # a flange on the outer ring at one face; 0: none
    flange_t: float = 0.0
    groove_w: float = 0.0       # a snap-ring groove in the outer ring near the other face; 0: none
    groove_depth: float = 0.0


def build_bearing(p: Bearing) -> Manifold:
    ring = cyl(p.width, p.outer_r) - cyl(p.width, p.inner_r).translate([0, 0, 0])
    if p.seal_depth > 0:
        recess = (cyl(p.seal_depth, p.seal_outer_r) - cyl(p.seal_depth, p.seal_inner_r))
        ring = ring - recess.translate([0, 0, p.width - p.seal_depth]) - recess
    if p.groove_w > 0:
        groove = cyl(p.groove_w, p.outer_r + 1) - cyl(p.groove_w, p.outer_r - p.groove_depth)
        ring = ring - groove.translate([0, 0, p.width - 2 * p.groove_w])
    if p.flange_t > 0:
        inner = (p.seal_outer_r if p.seal_depth > 0 else p.inner_r) / 2 + p.outer_r / 2
        ring = ring + (cyl(p.flange_t, p.flange_r) - cyl(p.flange_t, inner))
    return ring


BEARING_SPACE = (
    Dim("outer_d", "outer diameter", 16, 90, basis="ISO 15 deep-groove sizes 625 to 6210 (5 x 16 x 5 to 50 x 90 x 20)"),
    Dim("bore", "bore, x outer diameter", 0.3, 0.6, unit="ratio", basis="estimate spanning ISO 15's 625 to 6210"),
    Dim("width", "width, x outer diameter: the grip", 0.22, 0.35, unit="ratio",
        basis="estimate spanning ISO 15's 625 to 6210"),
    Dim("sealed", "seal recesses in both faces", unit="flag", p=0.6),
    Dim("seal_depth", "seal recess depth", 0.5, 1.5),
    Dim("seal_in", "recess's inner edge from the bore, x ring wall", 0.25, 0.35, unit="ratio"),
    Dim("seal_out", "recess's outer edge from the outside, x ring wall", 0.15, 0.25, unit="ratio"),
    Dim("flanged", "a flange on the outer ring", unit="flag", p=0.3),
    Dim("flange", "flange radius beyond the outer radius", 1.5, 4),
    Dim("flange_t", "flange thickness", 1, 3),
    Dim("grooved", "a snap-ring groove in the outer ring", unit="flag", p=0.3),
    Dim("groove_w", "groove width", 1, 2.5),
    Dim("groove_depth", "groove depth", 0.5, 1.5),
)


def bearing_params(v: dict) -> Bearing:
    od = v["outer_d"]
    r_out, r_in = od / 2, v["bore"] * od / 2
    wall = r_out - r_in
    sealed = v["sealed"]
    return Bearing(outer_r=r_out, inner_r=r_in, width=max(4.0, v["width"] * od),
                   seal_depth=v["seal_depth"] if sealed else 0.0,
                   seal_outer_r=r_out - v["seal_out"] * wall if sealed else 0.0,
                   seal_inner_r=r_in + v["seal_in"] * wall if sealed else 0.0,
                   flange_r=r_out + v["flange"] if v["flanged"] else 0.0, flange_t=v["flange_t"] if v["flanged"] else 0.0,
                   groove_w=v["groove_w"] if v["grooved"] else 0.0, groove_depth=v["groove_depth"] if v["grooved"] else 0.0)


def bearing_check(p: Bearing) -> str | None:
    if p.outer_r - p.inner_r < 3:
        return "ring too thin"
    if p.seal_depth and (p.seal_outer_r - p.seal_inner_r < 1 or p.width - 2 * p.seal_depth < 2 * W):
        return "seal recesses do not fit"
    if p.groove_w:
        gz = p.width - 2 * p.groove_w
        if gz < p.flange_t + W or (p.seal_depth and p.outer_r - p.groove_depth - p.seal_outer_r < W):
            return "groove does not fit"
    return None


# --- nut --------------------------------------------------------------------------------------------

#: ISO 4032 hex nuts: thread -> (across flats s, height m), mm
ISO_4032 = {"M6": (10, 5.2), "M8": (13, 6.8), "M10": (16, 8.4), "M12": (18, 10.8),
            "M16": (24, 14.8), "M20": (30, 18.0), "M24": (36, 21.5)}


@dataclass(frozen=True)
class Nut:
    """A hex nut, plain, chamfered, castle or flanged (the defaults: the kingpin nut and the axle's castle nut)."""

    across_flats: float = 19.0
    height: float = 10.0          # the hex
    bore_r: float = 6.0           # the nominal diameter's radius: the thread is not modelled
    chamfer: bool = False         # 30-degree chamfers on the hex's corners
    crown_h: float = 0.0          # a castle crown on top; 0: none
    crown_r: float = 0.0
    slots: int = 0                # slots across the crown (each cut makes two)
    slot_w: float = 0.0
    flange_r: float = 0.0         # a flange (washer face) under the hex; 0: none
    flange_t: float = 0.0


def build_nut(p: Nut) -> Manifold:
    total = p.flange_t + p.height + p.crown_h
    nut = hex_prism(p.across_flats, p.height)
    if p.chamfer:
        nut = nut ^ _chamfer_body(p.across_flats, p.height, bottom=p.flange_t == 0, top=p.crown_h == 0)
    if p.flange_t > 0:
        nut = nut.translate([0, 0, p.flange_t]) + cyl(p.flange_t, p.flange_r)
    if p.crown_h > 0:
        nut = nut + cyl(p.crown_h, p.crown_r).translate([0, 0, p.flange_t + p.height])
        slot = box(2 * total, p.slot_w, p.crown_h + 0.01).translate([0, 0, total - p.crown_h / 2])
        for k in range(p.slots):
            nut = nut - slot.rotate([0, 0, 180 / p.slots * k])
    return nut - cyl(2 * total + 10, p.bore_r, center=True)


NUT_SPACE = (
    Dim("size", "thread: across flats and height from ISO 4032", unit="choice", choices=tuple(ISO_4032),
        basis="ISO 4032's nominal s and m"),
    Dim("height", "height, x ISO 4032's (thin, regular, high nuts)", 0.8, 1.25, unit="ratio"),
    Dim("chamfered", "30-degree corner chamfers", unit="flag", p=0.6),
    Dim("castle", "a castle crown with slots (not with a flange)", unit="flag", p=0.3),
    Dim("crown_h", "crown height, x hex height", 0.35, 0.6, unit="ratio"),
    Dim("crown_r", "crown radius, x half the across-flats", 0.8, 0.9, unit="ratio"),
    Dim("slots", "cuts across the crown (2 slots each)", 2, 4, unit="count"),
    Dim("slot_w", "slot width, x thread diameter", 0.18, 0.3, unit="ratio"),
    Dim("flanged", "a flange under the hex", unit="flag", p=0.25),
    Dim("flange_r", "flange radius, x half the across-flats", 1.15, 1.4, unit="ratio"),
    Dim("flange_t", "flange thickness, x thread diameter", 0.15, 0.3, unit="ratio"),
)


def nut_params(v: dict) -> Nut:
    s, m = ISO_4032[v["size"]]
    d = float(v["size"][1:])
    h = v["height"] * m
    castle, flanged = v["castle"], v["flanged"] and not v["castle"]
    return Nut(across_flats=float(s), height=h, bore_r=d / 2, chamfer=v["chamfered"],
               crown_h=v["crown_h"] * h if castle else 0.0, crown_r=v["crown_r"] * s / 2 if castle else 0.0,
               slots=v["slots"] if castle else 0, slot_w=v["slot_w"] * d if castle else 0.0,
               flange_r=v["flange_r"] * s / 2 if flanged else 0.0, flange_t=v["flange_t"] * d if flanged else 0.0)


def nut_check(p: Nut) -> str | None:
    if p.crown_h and (p.crown_r - p.bore_r < W or p.slot_w < 1.0):
        return "crown too thin or slots too narrow"
    return None


# --- bolt -------------------------------------------------------------------------------------------

#: ISO 4017 hex head screws: thread -> (across flats s, head height k), mm
ISO_4017 = {"M6": (10, 4.0), "M8": (13, 5.3), "M10": (16, 6.4), "M12": (18, 7.5), "M16": (24, 10.0),
            "M20": (30, 12.5)}


@dataclass(frozen=True)
class Bolt:
    """A hex head bolt (the default: the M12 kingpin bolt, 19 mm hex head, 55 mm shank)."""

    across_flats: float = 19.0
    head_h: float = 8.0
    shank_r: float = 6.0
    shank_len: float = 55.0
    chamfer: bool = False       # 30-degree chamfers on the head's top corners
    flange_r: float = 0.0       # a flange (washer face) under the head; 0: none
    flange_t: float = 0.0
    thread_r: float = 0.0       # a thinner (threaded) end of the shank; 0: none
    thread_len: float = 0.0
    pin_r: float = 0.0          # a cross hole for a split pin near the end; 0: none


def build_bolt(p: Bolt) -> Manifold:
    head = hex_prism(p.across_flats, p.head_h)
    if p.chamfer:
        head = head ^ _chamfer_body(p.across_flats, p.head_h, bottom=True, top=False)
    z = p.head_h
    if p.flange_t > 0:
        head = head + cyl(p.flange_t, p.flange_r).translate([0, 0, z])
        z += p.flange_t
    if p.thread_len > 0:
        plain = p.shank_len - p.thread_len
        bolt = head + cyl(plain, p.shank_r).translate([0, 0, z]) + cyl(p.thread_len, p.thread_r).translate([0, 0, z + plain])
    else:
        bolt = head + cyl(p.shank_len, p.shank_r).translate([0, 0, z])
    if p.pin_r > 0:
        end_r = p.thread_r if p.thread_len > 0 else p.shank_r
        pin = cyl(2 * end_r + 4, p.pin_r, center=True).rotate([90, 0, 0])
        bolt = bolt - pin.translate([0, 0, z + p.shank_len - 2 * p.pin_r - W])
    return bolt


BOLT_SPACE = (
    Dim("size", "thread: across flats and head height from ISO 4017", unit="choice", choices=tuple(ISO_4017),
        basis="ISO 4017's nominal s and k"),
    Dim("length", "shank length, x thread diameter", 2, 8, unit="ratio"),
    Dim("chamfered", "30-degree chamfers on the head", unit="flag", p=0.6),
    Dim("flanged", "a flange under the head", unit="flag", p=0.25),
    Dim("flange_r", "flange radius, x half the across-flats", 1.15, 1.4, unit="ratio"),
    Dim("flange_t", "flange thickness, x thread diameter", 0.15, 0.3, unit="ratio"),
    Dim("threaded", "a thinner threaded end", unit="flag", p=0.5),
    Dim("thread_r", "threaded end's radius, x half the thread diameter (the minor diameter's share)", 0.8, 0.9,
        unit="ratio"),
    Dim("thread_len", "threaded end's length, x shank length", 0.3, 0.7, unit="ratio"),
    Dim("pinned", "a split-pin cross hole near the end", unit="flag", p=0.25),
    Dim("pin_d", "cross hole diameter, x thread diameter", 0.2, 0.3, unit="ratio"),
)


def bolt_params(v: dict) -> Bolt:
    s, k = ISO_4017[v["size"]]
    d = float(v["size"][1:])
    length = v["length"] * d
    return Bolt(across_flats=float(s), head_h=float(k), shank_r=d / 2, shank_len=length, chamfer=v["chamfered"],
                flange_r=v["flange_r"] * s / 2 if v["flanged"] else 0.0, flange_t=v["flange_t"] * d if v["flanged"] else 0.0,
                thread_r=v["thread_r"] * d / 2 if v["threaded"] else 0.0,
                thread_len=v["thread_len"] * length if v["threaded"] else 0.0,
                pin_r=v["pin_d"] * d / 2 if v["pinned"] else 0.0)


def bolt_check(p: Bolt) -> str | None:
    if p.pin_r:
        end_r = p.thread_r if p.thread_len > 0 else p.shank_r
        reach = 2 * p.pin_r + W + p.pin_r + W
        if p.pin_r < 0.75 or end_r - p.pin_r < W / 2 or (p.thread_len or p.shank_len) < reach:
            return "cross hole does not fit"
    return None


# --- screw ------------------------------------------------------------------------------------------

#: ISO 4762 socket head cap screws: thread -> (head diameter dk, head height k, socket s), mm
ISO_4762 = {"M5": (8.5, 5, 4), "M6": (10, 6, 5), "M8": (13, 8, 6), "M10": (16, 10, 8),
            "M12": (18, 12, 10), "M16": (24, 16, 14)}
#: ISO 7379 shoulder screws: shoulder diameter -> (thread diameter, head diameter, head height, socket), mm
ISO_7379 = {"6": (5, 10, 4.5, 3), "8": (6, 13, 5.5, 4), "10": (8, 16, 7, 5), "12": (10, 18, 8, 6), "16": (12, 24, 10, 8)}


@dataclass(frozen=True)
class Screw:
    """A screw with a cylindrical or countersunk head, optionally a shoulder (the default: the
    shoulder screw, 18 mm socket head, 12 x 40 mm shoulder, M10 x 14 thread)."""

    head: str = "socket"        # socket (hex socket), slotted (a slot) or countersunk (a cone, hex socket)
    head_r: float = 9.0
    head_h: float = 10.0
    drive: float = 8.0          # socket across flats, or slot width
    drive_depth: float = 6.0
    shoulder_r: float = 6.0     # 0 length: no shoulder
    shoulder_len: float = 40.0
    thread_r: float = 5.0
    thread_len: float = 14.0


def build_screw(p: Screw) -> Manifold:
    k = p.head_h
    if p.head == "countersunk":
        head = cone(k, p.shoulder_r if p.shoulder_len > 0 else p.thread_r, p.head_r)
    else:
        head = cyl(k, p.head_r)
    if p.head == "slotted":
        head = head - box(2 * p.head_r + 2, p.drive, p.drive_depth).translate([0, 0, k - p.drive_depth / 2 + 0.01])
    else:
        head = head - hex_prism(p.drive, p.drive_depth).translate([0, 0, k - p.drive_depth + 0.01])
    if p.shoulder_len > 0:
        return (head + cyl(p.shoulder_len, p.shoulder_r).translate([0, 0, -p.shoulder_len]) +
                cyl(p.thread_len, p.thread_r).translate([0, 0, -(p.shoulder_len + p.thread_len)]))
    return head + cyl(p.thread_len, p.thread_r).translate([0, 0, -p.thread_len])


SCREW_SPACE = (
    Dim("head", "head: socket (ISO 4762), slotted cheese (ISO 1207) or countersunk (ISO 10642)", unit="choice",
        choices=("socket", "slotted", "countersunk")),
    Dim("shouldered", "a shoulder screw (ISO 7379) instead of a cap screw", unit="flag", p=0.35),
    Dim("size", "cap screws' thread: head and socket from ISO 4762 (slotted and countersunk heads scaled from it)",
        unit="choice", choices=tuple(ISO_4762), basis="ISO 4762's nominal dk, k and s"),
    Dim("shoulder", "shoulder screws' shoulder diameter: thread, head and socket from ISO 7379", unit="choice",
        choices=tuple(ISO_7379), basis="ISO 7379's nominal sizes"),
    Dim("thread_len", "thread length, x thread diameter", 1.5, 8, unit="ratio"),
    Dim("shoulder_len", "shoulder length, x shoulder diameter", 1, 5, unit="ratio"),
    Dim("drive_depth", "socket or slot depth, x head height", 0.4, 0.6, unit="ratio"),
)


def screw_params(v: dict) -> Screw:
    head = v["head"]
    if v["shouldered"]:
        sd = float(v["shoulder"])
        d, dk, k, s = ISO_7379[v["shoulder"]]
        shoulder_r, shoulder_len = sd / 2, v["shoulder_len"] * sd
    else:
        d = float(v["size"][1:])
        dk, k, s = ISO_4762[v["size"]]
        shoulder_r, shoulder_len = 0.0, 0.0
    dk, k, drive = float(dk), float(k), float(s)
    if head == "slotted":  # ISO 1207 cheese head: about 1.6 d across, 0.65 d high, a slot 0.25 d wide (estimates)
        dk, k, drive = max(dk * 0.95, 1.6 * d), max(0.65 * d, 0.55 * k), max(0.25 * d, 0.8)
    elif head == "countersunk":  # ISO 10642: about 2 d across and 0.6 d high (estimates)
        dk, k = max(2.0 * d, 2 * shoulder_r + 2), max(0.6 * d, 2.0)
    return Screw(head=head, head_r=dk / 2, head_h=k, drive=drive, drive_depth=v["drive_depth"] * k,
                 shoulder_r=shoulder_r, shoulder_len=shoulder_len, thread_r=d / 2, thread_len=v["thread_len"] * d)


def screw_check(p: Screw) -> str | None:
    if p.head == "countersunk":
        r_low = p.shoulder_r if p.shoulder_len > 0 else p.thread_r
        z = p.head_h - p.drive_depth
        r_at = r_low + (p.head_r - r_low) * z / p.head_h
        if r_at - p.drive / math.sqrt(3) < W / 2:
            return "socket breaks through the countersunk head"
    elif p.drive / math.sqrt(3) > p.head_r - W:
        return "socket wider than the head"
    return None


# --- shaft ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Shaft:
    """A shaft or tube (the defaults: the axle, 15 x 64 mm with 12 mm journals and split-pin holes;
    and the hollow cylinder, a 40 / 30 x 60 mm spacer tube)."""

    radius: float = 7.5
    length: float = 64.0        # the body
    journal_r: float = 6.0      # a journal at each end; 0 length: none
    journal_len: float = 8.0
    pin_r: float = 1.5          # a cross hole in each journal; 0: none
    bore_r: float = 0.0         # an axial through bore; 0: none
    key_w: float = 0.0          # a keyway in the body; 0 length: none
    key_depth: float = 0.0
    key_len: float = 0.0


def build_shaft(p: Shaft) -> Manifold:
    jl = p.journal_len
    if jl > 0:
        body = cyl(p.length, p.radius).translate([0, 0, jl])
        ends = cyl(jl, p.journal_r) + cyl(jl, p.journal_r).translate([0, 0, jl + p.length])
        s = body + ends
    else:
        s = cyl(p.length, p.radius)
    if p.pin_r > 0:
        pin = cyl(2 * p.radius + 5, p.pin_r, center=True).rotate([90, 0, 0]).translate([0, 0, jl / 2])
        s = s - pin - pin.translate([0, 0, jl + p.length])
    if p.key_len > 0:
        s = s - box(2 * p.key_depth, p.key_w, p.key_len).translate([p.radius, 0, jl + p.length / 2])
    if p.bore_r > 0:
        s = s - cyl(p.length + 2 * jl, p.bore_r)
    return s


SHAFT_SPACE = (
    Dim("diameter", "body diameter: the grip", 8, 40),
    Dim("length", "body length", 30, 180),
    Dim("journalled", "a thinner journal at each end", unit="flag", p=0.5),
    Dim("journal_r", "journal radius, x body radius", 0.6, 0.85, unit="ratio"),
    Dim("journal_len", "journal length, x journal diameter", 0.5, 2, unit="ratio"),
    Dim("pinned", "a split-pin cross hole in each journal", unit="flag", p=0.5),
    Dim("pin_r", "cross hole radius, x journal radius", 0.15, 0.3, unit="ratio"),
    Dim("hollow", "an axial through bore (a tube)", unit="flag", p=0.3),
    Dim("bore_r", "bore radius, x the thinnest outer radius", 0.4, 0.75, unit="ratio"),
    Dim("keyed", "a keyway in the body", unit="flag", p=0.3),
    Dim("key_w", "keyway width, x body diameter", 0.25, 0.3, unit="ratio", basis="about DIN 6885's b = d / 4 (estimate)"),
    Dim("key_depth", "keyway depth, x body diameter", 0.1, 0.15, unit="ratio"),
    Dim("key_len", "keyway length, x body length", 0.3, 0.7, unit="ratio"),
)


def shaft_params(v: dict) -> Shaft:
    r = v["diameter"] / 2
    jr = v["journal_r"] * r if v["journalled"] else 0.0
    jl = v["journal_len"] * 2 * jr if v["journalled"] else 0.0
    keyed = v["keyed"]
    return Shaft(radius=r, length=v["length"], journal_r=jr, journal_len=jl,
                 pin_r=v["pin_r"] * jr if (v["pinned"] and jl) else 0.0,
                 bore_r=v["bore_r"] * (jr or r) if v["hollow"] else 0.0,
                 key_w=v["key_w"] * 2 * r if keyed else 0.0, key_depth=v["key_depth"] * 2 * r if keyed else 0.0,
                 key_len=v["key_len"] * v["length"] if keyed else 0.0)


def shaft_check(p: Shaft) -> str | None:
    if p.journal_len and (p.radius - p.journal_r < 1.0 or p.journal_len < 3):
        return "journal step too small"
    if p.pin_r and (p.pin_r < 0.75 or p.journal_len < 2 * p.pin_r + 2 * W):
        return "cross hole does not fit its journal"
    if p.bore_r:
        outer = min(p.journal_r if p.journal_len else p.radius, p.radius - p.key_depth)
        if outer - p.bore_r < W or (p.pin_r and p.journal_r - p.bore_r < 2 * p.pin_r):
            return "wall too thin around the bore"
    if p.key_len and p.key_w < 2:
        return "keyway too narrow"
    return None


# --- joint ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Joint:
    """A pipe elbow (the default: the elbow joint, OD 32 / ID 24, bend radius 40, 90 degrees, 20 mm legs)."""

    outer_r: float = 16.0
    inner_r: float = 12.0
    bend_r: float = 40.0
    angle: float = 90.0         # degrees
    leg_a: float = 20.0         # straight legs beyond the bend
    leg_b: float = 20.0
    socket_r: float = 0.0       # an enlarged socket at each leg's end; 0 length: none
    socket_len: float = 0.0


def build_joint(p: Joint) -> Manifold:
    """(outer solid) - (bore), each a bend plus two straight legs that reach 1 mm into the bend, so
    that no faces of the union are coplanar (coplanar seams give near-coincident vertices that
    float32 STL cannot keep apart)."""

    def solid(r: float, extra: float, socket: bool) -> Manifold:
        bend = CrossSection.circle(r, SEG).translate([p.bend_r, 0]).revolve(SEG * 2, p.angle)
        legs = []
        for length in (p.leg_a, p.leg_b):
            if legs and length == p.leg_a and not socket:
                legs.append(legs[0])  # the same leg twice, as the default elbow was built
                continue
            leg = cyl(length + 1 + extra, r).translate([0, 0, -1])
            if socket:
                leg = leg + cyl(p.socket_len, p.socket_r).translate([0, 0, length - p.socket_len])
            legs.append(leg)
        s1 = legs[0].rotate([90, 0, 0]).translate([p.bend_r, 0, 0])    # along -y from (bend_r, 0, 0)
        s2 = legs[1].rotate([0, -90, 0]).translate([0, p.bend_r, 0])   # along -x from (0, bend_r, 0)
        if p.angle != 90:
            s2 = s2.rotate([0, 0, p.angle - 90])                        # to the bend's other end
        return bend + s1 + s2

    return solid(p.outer_r, 0, p.socket_len > 0) - solid(p.inner_r, 1, False)


JOINT_SPACE = (
    Dim("outer_d", "pipe outer diameter: the grip", 12, 50),
    Dim("wall", "wall thickness", 1.5, 5),
    Dim("bend", "bend radius, x outer radius", 1.5, 3, unit="ratio"),
    Dim("angle", "bend angle", 30, 135, unit="deg"),
    Dim("leg_a", "first straight leg, x outer diameter", 0.2, 1.5, unit="ratio"),
    Dim("leg_b", "second straight leg, x outer diameter", 0.2, 1.5, unit="ratio"),
    Dim("socketed", "an enlarged socket at each end", unit="flag", p=0.35),
    Dim("socket", "socket radius beyond the outer radius", 1.5, 4),
    Dim("socket_len", "socket length, x the shorter leg", 0.5, 1, unit="ratio"),
)


def joint_params(v: dict) -> Joint:
    r = v["outer_d"] / 2
    a, b = v["leg_a"] * 2 * r, v["leg_b"] * 2 * r
    return Joint(outer_r=r, inner_r=r - v["wall"], bend_r=v["bend"] * r, angle=v["angle"], leg_a=a, leg_b=b,
                 socket_r=r + v["socket"] if v["socketed"] else 0.0,
                 socket_len=v["socket_len"] * min(a, b) if v["socketed"] else 0.0)


def joint_check(p: Joint) -> str | None:
    if p.inner_r < 0.5 * p.outer_r or p.outer_r - p.inner_r < W:
        return "wall too thick or too thin"
    if min(p.leg_a, p.leg_b) < 3:
        return "legs too short"
    if p.socket_len and (p.socket_len < 3 or p.bend_r - p.socket_r < W):
        return "socket does not fit"
    return None


# --- strut ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Strut:
    """A structural section with bolt holes at its ends (the default: the I-section strut, 150 x 30 x 30)."""

    section: str = "I"          # I, C (channel), T or box (a rectangular tube)
    length: float = 150.0       # x
    depth: float = 30.0         # z
    breadth: float = 30.0       # y
    flange_t: float = 3.0
    web_t: float = 3.0
    holes: int = 1              # holes at each end, through the flanges (along z)
    hole_d: float = 9.0
    hole_inset: float = 10.0    # the first hole's centre from the end
    hole_pitch: float = 0.0     # between a pair's centres


def build_strut(p: Strut) -> Manifold:
    length, h, b, tf, tw = p.length, p.depth, p.breadth, p.flange_t, p.web_t
    if p.section == "box":
        beam = box(length, b, h) - box(length + 2, b - 2 * tw, h - 2 * tf)
    else:
        flange = box(length, b, tf)
        if p.section == "T":
            beam = flange.translate([0, 0, (h - tf) / 2]) + box(length, tw, h - tf).translate([0, 0, -tf / 2])
        else:
            web = box(length, tw, h - 2 * tf)
            if p.section == "C":
                web = web.translate([0, -(b - tw) / 2, 0])
            beam = flange.translate([0, 0, (h - tf) / 2]) + flange.translate([0, 0, -(h - tf) / 2]) + web
    hole = cyl(h + 10, p.hole_d / 2, center=True)
    for k in range(p.holes):
        for sx in (1, -1):
            beam = beam - hole.translate([sx * (length / 2 - p.hole_inset - k * p.hole_pitch), 0, 0])
    return beam


STRUT_SPACE = (
    Dim("section", "cross-section", unit="choice", choices=("I", "C", "T", "box")),
    Dim("length", "length", 60, 200),
    Dim("depth", "section depth (z): a grip", 15, 50),
    Dim("breadth", "section breadth (y): a grip", 15, 50),
    Dim("flange_t", "flange (or tube wall) thickness", 2, 6),
    Dim("web_t", "web (or tube wall) thickness", 2, 6),
    Dim("holes", "bolt holes at each end", 0, 2, unit="count"),
    Dim("hole_d", "bolt hole diameter", 4.5, 11, basis="ISO 273 medium clearance holes, M4 to M10"),
    Dim("inset", "first hole's centre from the end, x hole diameter", 1, 2, unit="ratio"),
    Dim("pitch", "between a pair of holes, x hole diameter", 2.5, 4, unit="ratio"),
)


def strut_params(v: dict) -> Strut:
    d = v["hole_d"]
    return Strut(section=v["section"], length=v["length"], depth=v["depth"], breadth=v["breadth"],
                 flange_t=v["flange_t"], web_t=v["web_t"], holes=v["holes"], hole_d=d, hole_inset=v["inset"] * d,
                 hole_pitch=v["pitch"] * d if v["holes"] == 2 else 0.0)


def strut_check(p: Strut) -> str | None:
    if p.flange_t > p.depth / 4 or p.web_t > p.breadth / 4:
        return "walls too thick for the section"
    r = p.hole_d / 2
    if p.holes:
        room = {"C": p.breadth / 2 - p.web_t, "box": p.breadth / 2 - p.web_t}.get(p.section, p.breadth / 2)
        if r + W > room or p.hole_inset < r + W:
            return "holes do not fit the section"
        if p.holes == 2 and p.length / 2 - p.hole_inset - p.hole_pitch - r < p.length / 6:
            return "hole pairs too long for the strut"
    return None


# --- hanger -----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Hanger:
    """A caster fork: a top plate with two legs, an axle bore through both, a kingpin hole (the
    default: the caster's hanger, 60 mm between 5 mm legs 75 mm long)."""

    gap: float = 60.0           # between the legs' inner faces
    leg_t: float = 5.0
    leg_w: float = 40.0
    leg_len: float = 75.0
    top_w: float = 44.0
    top_t: float = 5.0
    bore_r: float = 7.5
    bore_z: float = 62.0        # the axle bore's centre below the top plate's underside
    axle_slot: float = 0.0      # the bore drawn out upward into a slot this long; 0: round
    king_r: float = 6.5         # 0: no kingpin hole
    rounded: bool = False       # the legs end in half-discs about the bore (leg_len = bore_z + leg_w / 2)


def build_hanger(p: Hanger) -> Manifold:
    top = box(p.gap + 2 * p.leg_t, p.top_w, p.top_t).translate([0, 0, p.top_t / 2])
    if p.rounded:
        end = cyl(p.leg_t, p.leg_w / 2, center=True).rotate([0, 90, 0]).translate([0, 0, -p.bore_z])
        leg = box(p.leg_t, p.leg_w, p.bore_z).translate([0, 0, -p.bore_z / 2]) + end
    else:
        leg = box(p.leg_t, p.leg_w, p.leg_len).translate([0, 0, -p.leg_len / 2])
    x = (p.gap + p.leg_t) / 2
    legs = leg.translate([-x, 0, 0]) + leg.translate([x, 0, 0])
    span = p.gap + 2 * p.leg_t + 20
    bore = cyl(span, p.bore_r, center=True).rotate([0, 90, 0])
    if p.axle_slot > 0:
        web = box(span, 2 * p.bore_r, p.axle_slot).translate([0, 0, p.axle_slot / 2])
        bore = bore + bore.translate([0, 0, p.axle_slot]) + web
    bore = bore.translate([0, 0, -p.bore_z])
    part = (top + legs) - bore
    if p.king_r > 0:
        part = part - cyl(2 * p.top_t + 10, p.king_r, center=True)
    return part


HANGER_SPACE = (
    Dim("gap", "between the legs (the wheel's width and clearance)", 20, 70),
    Dim("leg_t", "leg thickness: the grip", 3, 8),
    Dim("leg_w", "leg width (y)", 20, 50),
    Dim("leg_len", "leg length below the top plate", 40, 110),
    Dim("top_w", "top plate's width beyond the legs'", 0, 10),
    Dim("top_t", "top plate thickness", 3, 8),
    Dim("bore_d", "axle bore diameter", 6, 20),
    Dim("bore_end", "axle centre to the leg's end, x bore diameter", 1, 2, unit="ratio"),
    Dim("slotted", "the axle bore drawn out into a slot", unit="flag", p=0.25),
    Dim("axle_slot", "axle slot length", 3, 12),
    Dim("kingpin", "a kingpin hole in the top plate", unit="flag", p=0.7),
    Dim("king_d", "kingpin hole diameter", 8, 16),
    Dim("rounded", "the legs' ends rounded about the bore", unit="flag", p=0.4),
)


def hanger_params(v: dict) -> Hanger:
    bore_z = v["leg_len"] - v["bore_end"] * v["bore_d"]
    leg_len = bore_z + v["leg_w"] / 2 if v["rounded"] else v["leg_len"]
    return Hanger(gap=v["gap"], leg_t=v["leg_t"], leg_w=v["leg_w"], leg_len=leg_len, top_w=v["leg_w"] + v["top_w"],
                  top_t=v["top_t"], bore_r=v["bore_d"] / 2, bore_z=bore_z,
                  axle_slot=v["axle_slot"] if v["slotted"] else 0.0, king_r=v["king_d"] / 2 if v["kingpin"] else 0.0,
                  rounded=v["rounded"])


def hanger_check(p: Hanger) -> str | None:
    if p.bore_r + W > p.leg_w / 2 or p.leg_len - p.bore_z < p.bore_r + W:
        return "bore does not fit the legs"
    if p.bore_z - p.axle_slot - p.bore_r < W:
        return "bore reaches the top plate"
    if p.king_r and (p.king_r + W > p.top_w / 2 or p.king_r + W > p.gap / 2):
        return "kingpin hole too large"
    return None


# --- base -------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Base:
    """A swivel base: a disc (or square plate) with a raised raceway ring and a boss (the default:
    the caster's 80 mm base)."""

    radius: float = 40.0        # the disc's, or half the square's side
    thickness: float = 6.0
    square: bool = False
    race_r: float = 30.0        # the raceway ring's outer radius; 0 height: none
    race_in: float = 24.0
    race_h: float = 5.0
    boss_r: float = 11.0
    boss_h: float = 12.0        # from the disc's underside
    bore_r: float = 6.5
    holes: int = 0              # bolt holes on a pitch circle between the raceway and the edge
    hole_d: float = 0.0
    pitch_r: float = 0.0


def build_base(p: Base) -> Manifold:
    t = p.thickness
    disc = box(2 * p.radius, 2 * p.radius, t).translate([0, 0, t / 2]) if p.square else cyl(t, p.radius)
    race = cyl(p.race_h, p.race_r) - cyl(p.race_h, p.race_in) if p.race_h > 0 else None
    boss = cyl(p.boss_h, p.boss_r)
    body = disc + race.translate([0, 0, t]) + boss if race is not None else disc + boss
    cut = 2 * max(t + p.race_h, p.boss_h) + 6
    body = body - cyl(cut, p.bore_r, center=True)
    start = math.pi / 4 if (p.square and p.holes == 4) else 0.0
    for k in range(p.holes):
        a = start + 2 * math.pi * k / p.holes
        body = body - cyl(cut, p.hole_d / 2, center=True).translate([p.pitch_r * math.cos(a), p.pitch_r * math.sin(a), 0])
    return body


BASE_SPACE = (
    Dim("radius", "disc radius (or half the square's side)", 25, 80),
    Dim("thickness", "disc thickness: the grip at its edge", 3, 10),
    Dim("square", "a square plate instead of a disc", unit="flag", p=0.3),
    Dim("raceway", "a raised raceway ring", unit="flag", p=0.7),
    Dim("race_r", "raceway's outer radius, x radius", 0.55, 0.8, unit="ratio"),
    Dim("race_w", "raceway's radial width, x radius", 0.08, 0.2, unit="ratio"),
    Dim("race_h", "raceway height", 2, 8),
    Dim("boss_r", "boss radius, x radius", 0.15, 0.35, unit="ratio"),
    Dim("boss_h", "boss height above the disc", 2, 15),
    Dim("bore_r", "bore radius, x boss radius", 0.3, 0.7, unit="ratio"),
    Dim("holes", "bolt holes on a pitch circle", unit="choice", choices=(0, 3, 4, 6)),
    Dim("hole_d", "bolt hole diameter", 4.5, 11, basis="ISO 273 medium clearance holes, M4 to M10"),
)


def base_params(v: dict) -> Base:
    r = v["radius"]
    race = v["raceway"]
    race_r = v["race_r"] * r if race else 0.0
    boss_r = v["boss_r"] * r
    inner = race_r if race else boss_r
    return Base(radius=r, thickness=v["thickness"], square=v["square"], race_r=race_r,
                race_in=race_r - v["race_w"] * r if race else 0.0, race_h=v["race_h"] if race else 0.0,
                boss_r=boss_r, boss_h=v["thickness"] + v["boss_h"], bore_r=v["bore_r"] * boss_r, holes=v["holes"],
                hole_d=v["hole_d"] if v["holes"] else 0.0, pitch_r=(inner + r) / 2 if v["holes"] else 0.0)


def base_check(p: Base) -> str | None:
    if p.boss_r - p.bore_r < W or p.bore_r < 2:
        return "boss too thin"
    if p.race_h and (p.race_in - p.boss_r < W or p.race_r - p.race_in < 2 * W):
        return "raceway does not fit"
    if p.holes:
        r = p.hole_d / 2
        inner = p.race_r if p.race_h else p.boss_r
        if p.pitch_r - r - inner < W or p.radius - p.pitch_r - r < W:
            return "holes do not fit between the raceway and the edge"
        if 2 * p.pitch_r * math.sin(math.pi / p.holes) < p.hole_d + W:
            return "holes meet"
    return None


# --- the families and the default objects ------------------------------------------------------------

#: a generated part's dimensions are multiples of this (mm): sums and halves of such numbers are
#: exact in floating point (and in the STL's float32), so faces meant to meet (a shank on a head,
#: a web between flanges, a recess cut from a face) meet exactly and leave no sliver or gap
QUANTUM_MM = 1 / 128


def snap(dims: Any) -> Any:
    """``dims`` with every float field rounded to a multiple of :data:`QUANTUM_MM` (angles included)."""
    return replace(dims, **{f.name: round(getattr(dims, f.name) / QUANTUM_MM) * QUANTUM_MM
                            for f in fields(dims) if isinstance(getattr(dims, f.name), float)})


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("plate", "plates", "a flat plate with bolt holes or slots, a centre hole, chamfered corners", "thickness",
           PLATE_SPACE, plate_params, plate_check, build_plate),
    Family("bracket", "brackets", "an angle bracket with holes in both legs and a gusset", "thickness",
           BRACKET_SPACE, bracket_params, bracket_check, build_bracket),
    Family("wheel", "wheels", "a wheel: rim, recessed web with lightening holes, hub and bore", "width",
           WHEEL_SPACE, wheel_params, wheel_check, build_wheel),
    Family("bearing", "bearings", "a ball bearing's ring with seal recesses, a flange, a snap-ring groove", "width",
           BEARING_SPACE, bearing_params, bearing_check, build_bearing),
    Family("nut", "nuts", "a hex nut: plain, chamfered, castle or flanged", "across flats",
           NUT_SPACE, nut_params, nut_check, build_nut),
    Family("bolt", "bolts", "a hex head bolt with a chamfered head, a flange, a threaded end, a cross hole",
           "shank diameter", BOLT_SPACE, bolt_params, bolt_check, build_bolt),
    Family("screw", "screws", "a socket, slotted or countersunk head screw, with or without a shoulder",
           "head diameter", SCREW_SPACE, screw_params, screw_check, build_screw),
    Family("shaft", "shafts", "a shaft or tube with journals, split-pin holes, a keyway", "diameter",
           SHAFT_SPACE, shaft_params, shaft_check, build_shaft),
    Family("joint", "joints", "a pipe elbow of any angle with straight legs and sockets", "outer diameter",
           JOINT_SPACE, joint_params, joint_check, build_joint),
    Family("strut", "struts", "an I, C, T or box section with bolt holes at its ends", "depth or breadth",
           STRUT_SPACE, strut_params, strut_check, build_strut),
    Family("hanger", "hangers", "a caster fork: top plate, two legs, axle bore or slot, kingpin hole", "leg thickness",
           HANGER_SPACE, hanger_params, hanger_check, build_hanger),
    Family("base", "bases", "a swivel base: disc or square plate, raceway ring, boss, bolt holes", "thickness",
           BASE_SPACE, base_params, base_check, build_base),
)}

assert tuple(FAMILIES) == FAMILY_NAMES, "graspfactory.parts.FAMILY_NAMES lists the families in order"

#: the thirteen default objects (data/objects/): object id -> (family, its dimensions)
DEFAULT_OBJECTS: dict[str, tuple[str, Any]] = {
    "hanger": ("hanger", Hanger()),
    "bearing": ("bearing", Bearing()),
    "top_plate": ("plate", Plate()),
    "wheel": ("wheel", Wheel()),
    "base": ("base", Base()),
    "axle": ("shaft", Shaft()),
    "elbow_joint": ("joint", Joint()),
    "kingpin_bolt": ("bolt", Bolt()),
    "strut": ("strut", Strut()),
    "kingpin_nut": ("nut", Nut()),
    "shoulder_screw": ("screw", Screw()),
    "axle_nut": ("nut", Nut(across_flats=24.0, height=10.0, bore_r=7.5, crown_h=5.0, crown_r=10.0, slots=3, slot_w=4.0)),
    "hollow_cylinder": ("shaft", replace(Shaft(), radius=20.0, length=60.0, journal_r=0.0, journal_len=0.0, pin_r=0.0,
                                         bore_r=15.0)),
}


def build_default(object_id: str) -> Manifold:
    """One default object's solid, in millimetres."""
    family, dims = DEFAULT_OBJECTS[object_id]
    return FAMILIES[family].build(dims)
