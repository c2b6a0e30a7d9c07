"""Foxglove well-known schemas and messages for the 3-D view of a log (NumPy only).

``foxglove.PoseInFrame`` (the robot pose) and ``foxglove.SceneUpdate`` (obstacles, the
start set ``S``, the target set ``T`` and the tube box ``c(t) +- w(t)``), JSON-encoded
with JSON Schemas written from Foxglove's published definitions, in the frame
``world``. :mod:`stt.mcaplog` writes them beside the numeric series, so a reader who
opens a log in Foxglove sees the scene.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .task import Polytope, Task

__all__ = ["FRAME_ID", "pose_in_frame_schema", "scene_update_schema", "static_scene", "tube_scene", "robot_pose"]

FRAME_ID = "world"

# Scene geometry (metres) and colours (RGBA in [0, 1]).
_OBSTACLE_HEIGHT = 0.3
_SET_HEIGHT = 0.01
_TUBE_HEIGHT = 0.05
_LINE_THICKNESS = 0.03
_COLORS = {
    "obstacle": (0.85, 0.25, 0.2, 0.9),
    "start": (0.2, 0.45, 1.0, 0.3),
    "target": (0.2, 0.8, 0.3, 0.3),
    "tube": (1.0, 0.6, 0.0, 0.35),
}


def _obj(title: str, description: str, properties: dict) -> dict:
    return {"title": title, "description": description, "type": "object", "properties": properties}


def _num(description: str) -> dict:
    return {"type": "number", "description": description}


def _typed(kind: str, description: str) -> dict:
    return {"type": kind, "description": description}


def _array(items: dict, description: str) -> dict:
    return {"type": "array", "items": items, "description": description}


def _time(description: str, *, signed_sec: bool = False) -> dict:
    sec = {"type": "integer"} if signed_sec else {"type": "integer", "minimum": 0}
    return {
        "type": "object",
        "title": "duration" if signed_sec else "time",
        "properties": {"sec": sec, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}},
        "description": description,
    }


def _vector3(description: str) -> dict:
    return _obj("foxglove.Vector3", description, {a: _num(f"{a} coordinate length") for a in "xyz"})


def _point3() -> dict:
    return _obj(
        "foxglove.Point3",
        "A point representing a position in 3D space",
        {a: _num(f"{a} coordinate position") for a in "xyz"},
    )


def _pose(description: str) -> dict:
    return _obj(
        "foxglove.Pose",
        description,
        {
            "position": _vector3("Point denoting position in 3D space"),
            "orientation": _obj(
                "foxglove.Quaternion",
                "Quaternion denoting orientation in 3D space",
                {a: _num(f"{a} value") for a in "xyzw"},
            ),
        },
    )


def _color(description: str) -> dict:
    names = {"r": "Red", "g": "Green", "b": "Blue", "a": "Alpha"}
    return _obj("foxglove.Color", description, {k: _num(f"{v} value between 0 and 1") for k, v in names.items()})


def _enum(title: str, description: str, options: tuple[tuple[str, int, str], ...]) -> dict:
    return {
        "title": title,
        "description": description,
        "oneOf": [{"title": name, "const": value, "description": text} for name, value, text in options],
    }


def _indices() -> dict:
    return _array({"type": "integer", "minimum": 0}, "Indices into the `points` and `colors` attribute arrays")


def _primitive(title: str, description: str, properties: dict) -> dict:
    return _obj(f"foxglove.{title}", description, properties)


def _scene_entity_schema() -> dict:
    """``foxglove.SceneEntity`` as Foxglove publishes it (JSON Schema flavour)."""
    solid = {"pose": _pose("Position of the center and orientation"), "size": _vector3("Size along each axis")}
    primitives = {
        "arrows": _primitive(
            "ArrowPrimitive",
            "A primitive representing an arrow",
            {
                "pose": _pose("Position of the arrow's tail and orientation of the arrow"),
                "shaft_length": _num("Length of the arrow shaft"),
                "shaft_diameter": _num("Diameter of the arrow shaft"),
                "head_length": _num("Length of the arrow head"),
                "head_diameter": _num("Diameter of the arrow head"),
                "color": _color("Color of the arrow"),
            },
        ),
        "cubes": _primitive(
            "CubePrimitive",
            "A primitive representing a cube or rectangular prism",
            {**solid, "color": _color("Color of the cube")},
        ),
        "spheres": _primitive(
            "SpherePrimitive",
            "A primitive representing a sphere or ellipsoid",
            {**solid, "color": _color("Color of the sphere")},
        ),
        "cylinders": _primitive(
            "CylinderPrimitive",
            "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
            {
                **solid,
                "bottom_scale": _num(
                    "0-1, ratio of the diameter of the cylinder's bottom face (min z) to the bottom of the bounding box"
                ),
                "top_scale": _num(
                    "0-1, ratio of the diameter of the cylinder's top face (max z) to the top of the bounding box"
                ),
                "color": _color("Color of the cylinder"),
            },
        ),
        "lines": _primitive(
            "LinePrimitive",
            "A primitive representing a series of points connected by lines",
            {
                "type": _enum(
                    "foxglove.LineType",
                    "Drawing primitive to use for lines",
                    (
                        ("LINE_STRIP", 0, "Connected line segments: 0-1, 1-2, ..., (n-1)-n"),
                        ("LINE_LOOP", 1, "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0"),
                        ("LINE_LIST", 2, "Individual line segments: 0-1, 2-3, 4-5, ..."),
                    ),
                ),
                "pose": _pose("Origin of lines relative to reference frame"),
                "thickness": _num("Line thickness"),
                "scale_invariant": _typed(
                    "boolean", "Whether `thickness` is in screen pixels (true) or world units (false)"
                ),
                "points": _array(_point3(), "Points along the line"),
                "color": _color("Solid color to use for the whole line"),
                "colors": _array(_color("A color in RGBA format"), "Per-point colors"),
                "indices": _indices(),
            },
        ),
        "triangles": _primitive(
            "TriangleListPrimitive",
            "A primitive representing a set of triangles or a surface tiled by triangles",
            {
                "pose": _pose("Origin of triangles relative to reference frame"),
                "points": _array(_point3(), "Vertices to use for triangles, interpreted as a list of triples"),
                "color": _color("Solid color to use for the whole shape"),
                "colors": _array(_color("A color in RGBA format"), "Per-vertex colors"),
                "indices": _indices(),
            },
        ),
        "texts": _primitive(
            "TextPrimitive",
            "A primitive representing a text label",
            {
                "pose": _pose("Position of the center of the text box and orientation of the text"),
                "billboard": _typed("boolean", "Whether the text should always face the camera"),
                "font_size": _num("Font size (height of one line of text)"),
                "scale_invariant": _typed(
                    "boolean", "Whether `font_size` is in screen pixels (true) or world units (false)"
                ),
                "color": _color("Color of the text"),
                "text": _typed("string", "Text"),
            },
        ),
        "models": _primitive(
            "ModelPrimitive",
            "A primitive representing a 3D model file loaded from an external URL or embedded data",
            {
                "pose": _pose("Origin of model relative to reference frame"),
                "scale": _vector3("Scale factor to apply to the model along each axis"),
                "color": _color("Solid color to use for the whole model if `override_color` is true"),
                "override_color": _typed(
                    "boolean",
                    "Whether to use the color specified in `color` instead of any materials embedded in the original model",
                ),
                "url": _typed("string", "URL pointing to model file"),
                "media_type": _typed("string", "Model type, e.g. model/gltf-binary"),
                "data": {"type": "string", "contentEncoding": "base64", "description": "Embedded model"},
            },
        ),
    }
    key_value = _obj(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        {"key": _typed("string", "Key"), "value": _typed("string", "Value")},
    )
    return _obj(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
        {
            "timestamp": _time("Timestamp of the entity"),
            "frame_id": _typed("string", "Frame of reference"),
            "id": _typed(
                "string", "Identifier for the entity; it replaces any prior entity on the same topic with the same id"
            ),
            "lifetime": _time("Length of time after which the entity is removed; zero means forever", signed_sec=True),
            "frame_locked": _typed(
                "boolean", "Whether the entity follows the frame `frame_id` (true) or stays in the fixed frame (false)"
            ),
            "metadata": _array(key_value, "Additional user-provided metadata associated with the entity"),
            **{
                key: _array(item, f"{item['title'].removeprefix('foxglove.')} list") for key, item in primitives.items()
            },
        },
    )


def scene_update_schema() -> dict:
    deletion = _obj(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        {
            "timestamp": _time("Timestamp of the deletion"),
            "type": _enum(
                "foxglove.SceneEntityDeletionType",
                "Type of deletion action to perform",
                (
                    ("MATCHING_ID", 0, "Delete the existing entity on the same topic that has the provided `id`"),
                    ("ALL", 1, "Delete all existing entities on the same topic"),
                ),
            ),
            "id": _typed("string", "Identifier which must match if `type` is `MATCHING_ID`."),
        },
    )
    return {
        **_obj(
            "foxglove.SceneUpdate",
            "An update to the entities displayed in a 3D scene",
            {
                "deletions": _array(deletion, "Scene entities to delete"),
                "entities": _array(_scene_entity_schema(), "Scene entities to add or replace"),
            },
        ),
        "$comment": "Follows https://github.com/foxglove/schemas",
    }


def pose_in_frame_schema() -> dict:
    return {
        **_obj(
            "foxglove.PoseInFrame",
            "A timestamped pose for an object or reference frame in 3D space",
            {
                "timestamp": _time("Timestamp of pose"),
                "frame_id": _typed("string", "Frame of reference for pose position and orientation"),
                "pose": _pose("Pose in 3D space"),
            },
        ),
        "$comment": "Follows https://github.com/foxglove/schemas",
    }


def _stamp(ns: int) -> dict:
    sec, nsec = divmod(ns, 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _pose_dict(x: float, y: float, z: float, yaw: float = 0.0) -> dict:
    """Pose at ``(x, y, z)`` rotated by ``yaw`` about +z (quaternion ``(0, 0, sin yaw/2, cos yaw/2)``)."""
    half = 0.5 * yaw
    return {
        "position": {"x": x, "y": y, "z": z},
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)},
    }


def _rgba(name: str) -> dict:
    return dict(zip("rgba", _COLORS[name], strict=True))


def _cube(center, size, z_size: float, color: str) -> dict:
    return {
        "pose": _pose_dict(float(center[0]), float(center[1]), 0.5 * z_size),
        "size": {"x": float(size[0]), "y": float(size[1]), "z": z_size},
        "color": _rgba(color),
    }


def _line_loop(vertices: np.ndarray, color: str) -> dict:
    return {
        "type": 1,  # LINE_LOOP
        "pose": _pose_dict(0.0, 0.0, 0.0),
        "thickness": _LINE_THICKNESS,
        "scale_invariant": False,
        "points": [{"x": float(px), "y": float(py), "z": 0.0} for px, py in vertices],
        "color": _rgba(color),
        "colors": [],
        "indices": [],
    }


def _entity(ns: int, entity_id: str, *, cubes=(), lines=(), metadata: Mapping[str, str] | None = None) -> dict:
    return {
        "timestamp": _stamp(ns),
        "frame_id": FRAME_ID,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [{"key": k, "value": v} for k, v in (metadata or {}).items()],
        "arrows": [],
        "cubes": list(cubes),
        "spheres": [],
        "cylinders": [],
        "lines": list(lines),
        "triangles": [],
        "texts": [],
        "models": [],
    }


def _as_box(poly: Polytope) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lower, upper)`` when ``poly`` is an axis-aligned box given by one face per side."""
    a, b = poly.A_array, poly.b_array
    m = a.shape[1]
    if a.shape[0] != 2 * m or np.any(np.count_nonzero(a, axis=1) != 1):
        return None
    axis = np.argmax(np.abs(a), axis=1)
    coef = a[np.arange(len(b)), axis]
    lower, upper = np.full(m, np.nan), np.full(m, np.nan)
    for k, c, bound in zip(axis, coef, b / np.abs(coef), strict=True):
        if c > 0:
            upper[k] = bound
        else:
            lower[k] = -bound
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)) or np.any(lower >= upper):
        return None
    return lower, upper


def _obstacle_entity(k: int, poly: Polytope, workspace) -> dict:
    """A cube for a box obstacle, else a line loop through its vertices (clipped to the workspace)."""
    meta = {"name": poly.name}
    box = _as_box(poly)
    if box is not None:
        lower, upper = box
        return _entity(
            0,
            f"obstacle/{k}",
            cubes=[_cube((lower + upper) / 2, upper - lower, _OBSTACLE_HEIGHT, "obstacle")],
            metadata=meta,
        )
    vertices = poly.vertices_2d(clip=workspace)
    lines = [_line_loop(vertices, "obstacle")] if len(vertices) >= 3 else []
    return _entity(0, f"obstacle/{k}", lines=lines, metadata=meta)


def static_scene(task: Task) -> dict:
    """Scene at ``t = 0``: obstacles, start set ``S`` and target set ``T``, lifetime 0 (forever)."""
    entities = [_obstacle_entity(k, poly, task.workspace) for k, poly in enumerate(task.obstacles)]
    for entity_id, box, color in (("start_set", task.start, "start"), ("target_set", task.target, "target")):
        entities.append(_entity(0, entity_id, cubes=[_cube(box.center, 2 * box.half_width, _SET_HEIGHT, color)]))
    return {"deletions": [], "entities": entities}


def tube_scene(ns: int, center: np.ndarray, half_width: np.ndarray) -> dict:
    """The tube box ``c +- w`` at one sample; the entity id ``tube`` replaces the previous box."""
    return {
        "deletions": [],
        "entities": [_entity(ns, "tube", cubes=[_cube(center, 2 * half_width, _TUBE_HEIGHT, "tube")])],
    }


def robot_pose(ns: int, state: np.ndarray) -> dict:
    yaw = float(state[2]) if state.size > 2 else 0.0
    return {
        "timestamp": _stamp(ns),
        "frame_id": FRAME_ID,
        "pose": _pose_dict(float(state[0]), float(state[1]), 0.0, yaw),
    }
