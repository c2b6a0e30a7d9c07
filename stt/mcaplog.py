"""Simulation logs as MCAP files (docs/design.md section 5 "MCAP"); imports ``mcap``, no CasADi.

The contract other people rely on:

* Time: ``log_time = publish_time`` = simulation time from 0 in integer nanoseconds,
  ``round(t * 1e9)``. Nothing depends on the wall clock, so the same inputs give a
  byte-identical file (fixed chunk size, fixed compression: zstd when ``zstandard`` is
  installed, else lz4, else none).
* Numeric series, JSON-encoded (message encoding ``json``) with a JSON Schema each
  (schema encoding ``jsonschema``), one message per :class:`~stt.simulate.SimulationLog`
  row: ``/robot/output`` ``{"y"}``, ``/robot/state`` ``{"x"}``, ``/control/u`` ``{"u"}``,
  ``/control/error`` ``{"e"}`` (the PPC's normalized error, eq. ``error_norm``),
  ``/tube`` ``{"lower", "upper"}`` (``rho_low = c - w``, ``rho_up = c + w`` of eq.
  ``stts_conditions``); ``/events`` ``{"t", "axis", "kind", "e"}``, one per tube exit,
  at the event time.
* Foxglove 3-D view (well-known JSON schemas ``foxglove.PoseInFrame`` and
  ``foxglove.SceneUpdate``, frame ``world``): ``/robot/pose`` per row (position
  ``(x1, x2, 0)``, heading ``x3`` as a quaternion); ``/scene`` with the obstacles, the
  start set ``S`` and the target set ``T`` at ``t = 0`` (lifetime 0 = forever) and, per
  row, the entity ``tube`` (the box ``c(t) +- w(t)``) replacing the previous one.
* A metadata record ``stt`` (method, controller, status, saturated, config,
  solver_stats, task, tube, versions; JSON strings where structured) and the config as
  the attachment ``config.yaml``.
* No NaN or Infinity: :func:`write_log` raises ``ValueError`` naming the topic or key.

Every reader makes one full pass with CRC checks on: the chunk CRCs, the data-section
CRC (the writer always stores one) and the summary CRC; a defect raises
:class:`~stt.errors.LogError`. ``mcap``'s seeking reader alone would not do: it reads
only the chunks it needs and never checks the data-section CRC.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import io
import json
import math
import platform
import struct
import zlib
from dataclasses import dataclass, field
from typing import Any, Mapping

import mcap
import numpy as np
import pandas as pd
import yaml
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Chunk, DataEnd, Footer, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType, Writer

from . import __version__, foxglove
from .atomic import atomic_path
from .errors import LogError
from .simulate import SimulationLog
from .task import Task

__all__ = [
    "write_log",
    "read_topic",
    "read_metadata",
    "read_log",
    "validate_log",
    "SERIES_TOPICS",
    "EVENTS_TOPIC",
    "POSE_TOPIC",
    "SCENE_TOPIC",
    "METADATA_NAME",
    "CONFIG_ATTACHMENT",
]

SERIES_TOPICS = ("/robot/output", "/robot/state", "/control/u", "/control/error", "/tube")
EVENTS_TOPIC = "/events"
POSE_TOPIC = "/robot/pose"
SCENE_TOPIC = "/scene"
METADATA_NAME = "stt"
CONFIG_ATTACHMENT = "config.yaml"

CHUNK_SIZE = 256 * 1024
_MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LENGTH = 1 + 8 + 8 + 8 + 4  # opcode, record length, summary_start, summary_offset_start, crc
_JSON_METADATA = ("config", "solver_stats", "task", "tube", "versions", "saturated")

# --------------------------------------------------------------------------- schemas


def _series_schema(name: str, description: str, fields: Mapping[str, tuple[int, str]]) -> dict:
    """JSON Schema of a numeric-series message: each field an array of ``n`` numbers."""
    return {
        "title": name,
        "description": description,
        "$comment": "stt MCAP log contract, docs/design.md section 5",
        "type": "object",
        "properties": {
            key: {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n, "description": text}
            for key, (n, text) in fields.items()
        },
        "required": list(fields),
        "additionalProperties": False,
    }


def _events_schema() -> dict:
    return {
        "title": "stt.Event",
        "description": "A simulation event: the output left the tube (|e_axis| >= 1) at time t",
        "$comment": "stt MCAP log contract, docs/design.md section 5",
        "type": "object",
        "properties": {
            "t": {"type": "number", "description": "Event time (s)"},
            "axis": {"type": "integer", "minimum": 0, "description": "Output axis, 0-based"},
            "kind": {"type": "string", "description": "Event kind, e.g. tube_exit"},
            "e": {"type": "number", "description": "Normalized error on that axis"},
        },
        "required": ["t", "axis", "kind", "e"],
        "additionalProperties": False,
    }


def _series_schemas(m: int, n: int) -> dict[str, tuple[str, dict]]:
    """Topic -> (schema name, JSON Schema) for the numeric series of an ``m``-output, ``n``-state run."""
    specs = {
        "/robot/output": ("stt.RobotOutput", "Robot output y (m)", {"y": (m, "Output y")}),
        "/robot/state": ("stt.RobotState", "Robot state x", {"x": (n, "State x")}),
        "/control/u": ("stt.ControlInput", "PPC command u, eq. control_scheme", {"u": (m, "Input u")}),
        "/control/error": ("stt.NormalizedError", "e = (y - c) / w, eq. error_norm", {"e": (m, "Normalized error")}),
        "/tube": (
            "stt.TubeBounds",
            "Tube bounds rho_low = c - w, rho_up = c + w, eq. stts_conditions",
            {"lower": (m, "Lower bound"), "upper": (m, "Upper bound")},
        ),
    }
    return {topic: (name, _series_schema(name, text, fields)) for topic, (name, text, fields) in specs.items()}


# --------------------------------------------------------------------------- messages


def _plain(obj):
    if isinstance(obj, (np.ndarray, np.generic)):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")


def _dumps(value, where: str) -> str:
    """Compact JSON with NaN and Infinity refused; errors name ``where``."""
    try:
        return json.dumps(value, allow_nan=False, separators=(",", ":"), default=_plain)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc} (MCAP logs carry no NaN or Infinity, docs/design.md section 5)") from None


def _require_finite(topic: str, t: np.ndarray, values: np.ndarray) -> None:
    bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"{topic}: row {k} (t = {t[k]} s) holds a non-finite value {values[k].tolist()}; "
            "MCAP logs carry no NaN or Infinity (docs/design.md section 5)"
        )


def _times_ns(t: np.ndarray) -> list[int]:
    if t.size and not (np.all(np.isfinite(t)) and t[0] >= 0 and np.all(np.diff(t) >= 0)):
        raise ValueError("log.t: sample times must be finite, >= 0 and non-decreasing")
    return [int(round(v * 1e9)) for v in t.tolist()]


def _check_shapes(log: SimulationLog, task: Task) -> tuple[int, int]:
    """``(m, n)`` of the log; rows must agree, and the 3-D scene needs a planar output."""
    if np.ndim(log.t) != 1 or np.ndim(log.x) != 2 or np.ndim(log.y) != 2:
        raise ValueError("log: expected t of shape (N,) and x, y of shape (N, n), (N, m)")
    rows = len(log.t)
    m, n = log.y.shape[1], log.x.shape[1]
    for name in ("x", "y", "u", "e", "c", "w"):
        arr = getattr(log, name)
        width = n if name == "x" else m
        if arr.ndim != 2 or arr.shape != (rows, width):
            raise ValueError(f"log.{name}: expected shape ({rows}, {width}), got {arr.shape}")
    if m != 2 or task.m != 2:
        raise ValueError(f"write_log: the Foxglove scene needs a planar output (m = 2), got m = {m}, task.m = {task.m}")
    return m, n


def _event_payload(k: int, event: Mapping[str, Any]) -> dict:
    payload = {"t": float(event["t"]), "axis": int(event["axis"]), "kind": str(event["kind"]), "e": float(event["e"])}
    if not (math.isfinite(payload["t"]) and payload["t"] >= 0 and math.isfinite(payload["e"])):
        raise ValueError(f"{EVENTS_TOPIC}: event {k} {dict(event)} has a non-finite or negative value")
    return payload


def _messages(log: SimulationLog, task: Task) -> list[tuple[int, str, bytes]]:
    """Every message as ``(log_time_ns, topic, JSON bytes)``, sorted by time (stable)."""
    t = np.asarray(log.t, dtype=float)
    times = _times_ns(t)
    series = {
        "/robot/output": {"y": log.y},
        "/robot/state": {"x": log.x},
        "/control/u": {"u": log.u},
        "/control/error": {"e": log.e},
        "/tube": {"lower": log.lower, "upper": log.upper},
    }
    for topic, fields in series.items():
        for values in fields.values():
            _require_finite(topic, t, np.asarray(values, dtype=float))
    _require_finite("/tube", t, np.hstack([log.c, log.w]))

    out: list[tuple[int, str, bytes]] = [(0, SCENE_TOPIC, _dumps(foxglove.static_scene(task), SCENE_TOPIC).encode())]
    for topic, fields in series.items():
        columns = {key: np.asarray(values, dtype=float).tolist() for key, values in fields.items()}
        for k, ns in enumerate(times):
            out.append((ns, topic, _dumps({key: rows[k] for key, rows in columns.items()}, topic).encode()))
    for k, ns in enumerate(times):
        out.append((ns, POSE_TOPIC, _dumps(foxglove.robot_pose(ns, log.x[k]), POSE_TOPIC).encode()))
        out.append((ns, SCENE_TOPIC, _dumps(foxglove.tube_scene(ns, log.c[k], log.w[k]), SCENE_TOPIC).encode()))
    for k, event in enumerate(log.events):
        payload = _event_payload(k, event)
        out.append((int(round(payload["t"] * 1e9)), EVENTS_TOPIC, _dumps(payload, EVENTS_TOPIC).encode()))
    out.sort(key=lambda item: item[0])
    return out


def _compression() -> tuple[CompressionType, str]:
    """zstd when ``zstandard`` is installed, else lz4, else none; the module is recorded in versions."""
    for module, kind in (("zstandard", CompressionType.ZSTD), ("lz4", CompressionType.LZ4)):
        if importlib.util.find_spec(module) is not None:
            return kind, module
    return CompressionType.NONE, ""


def _versions(compressor: str) -> dict:
    versions = {
        "stt": __version__,
        "numpy": np.__version__,
        "mcap": mcap.__version__,
        "python": platform.python_version(),
    }
    if compressor:
        versions[compressor] = importlib.metadata.version(compressor)
    return versions


def _metadata(log, *, method, task, tube, config, solver_stats, controller, compressor) -> dict[str, str]:
    values = {
        "config": config,
        "solver_stats": solver_stats or {},
        "task": task.to_dict(),
        "tube": tube.to_dict(),
        "versions": _versions(compressor),
        "saturated": bool(log.saturated),
    }
    record = {"method": str(method), "controller": str(controller), "status": log.status}
    record.update({key: _dumps(value, f"metadata {METADATA_NAME}.{key}") for key, value in values.items()})
    return record


def write_log(
    path,
    log: SimulationLog,
    *,
    method: str,
    task: Task,
    tube,
    config: dict,
    solver_stats: dict | None = None,
    controller: str = "unsaturated",
) -> None:
    """Write ``log`` as an MCAP file at ``path`` (docs/design.md section 5), atomically.

    Everything is encoded (and checked for NaN / Infinity) before the file is opened, so
    a ``ValueError`` leaves no file behind; the same inputs give byte-identical files.
    """
    m, n = _check_shapes(log, task)
    messages = _messages(log, task)
    kind, compressor = _compression()
    record = _metadata(
        log,
        method=method,
        task=task,
        tube=tube,
        config=config,
        solver_stats=solver_stats,
        controller=controller,
        compressor=compressor,
    )
    config_yaml = yaml.safe_dump(json.loads(record["config"]), sort_keys=False).encode()
    schemas = {
        **_series_schemas(m, n),
        EVENTS_TOPIC: ("stt.Event", _events_schema()),
        POSE_TOPIC: ("foxglove.PoseInFrame", foxglove.pose_in_frame_schema()),
        SCENE_TOPIC: ("foxglove.SceneUpdate", foxglove.scene_update_schema()),
    }
    with atomic_path(path) as tmp, open(tmp, "wb") as stream:
        writer = Writer(stream, chunk_size=CHUNK_SIZE, compression=kind, enable_data_crcs=True)
        writer.start(profile="", library=f"stt/{__version__} ({LIBRARY_IDENTIFIER})")
        channel_ids = {}
        for topic, (name, schema) in schemas.items():
            schema_id = writer.register_schema(name=name, encoding="jsonschema", data=json.dumps(schema).encode())
            channel_ids[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id)
        sequence = dict.fromkeys(channel_ids, 0)
        for ns, topic, data in messages:
            writer.add_message(channel_ids[topic], log_time=ns, data=data, publish_time=ns, sequence=sequence[topic])
            sequence[topic] += 1
        writer.add_metadata(METADATA_NAME, record)
        writer.add_attachment(
            create_time=0, log_time=0, name=CONFIG_ATTACHMENT, media_type="application/yaml", data=config_yaml
        )
        writer.finish()


# --------------------------------------------------------------------------- reading


@dataclass
class _Contents:
    """What one validated pass over an MCAP file found."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: dict[int, list[Message]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, Attachment] = field(default_factory=dict)
    n_chunks: int = 0

    def channel(self, path, topic: str) -> Channel:
        for channel in self.channels.values():
            if channel.topic == topic:
                return channel
        known = ", ".join(sorted(c.topic for c in self.channels.values())) or "none"
        raise LogError(path, f"topic {topic} not in log (topics: {known})")


def _read_bytes(path) -> bytes:
    from .inputs import InputError, read_bytes

    try:
        data = read_bytes(path, what="log")
    except InputError as exc:
        raise LogError(path, exc.reason) from None
    if not data:
        raise LogError(path, "empty file (not an MCAP file)")
    if data[: len(_MAGIC)] != _MAGIC:
        raise LogError(path, "not an MCAP file (bad magic)")
    return data


def _check_footer(path, data: bytes) -> None:
    """The file must end in footer + magic, and the summary CRC must match."""
    end = len(data) - len(_MAGIC)
    start = end - _FOOTER_LENGTH
    if start < len(_MAGIC) or data[end:] != _MAGIC or data[start] != 0x02:
        raise LogError(path, "truncated (no footer / summary)")
    length, summary_start, _, summary_crc = struct.unpack_from("<QQQI", data, start + 1)
    if length != _FOOTER_LENGTH - 9 or summary_start >= start:
        raise LogError(path, "truncated (no footer / summary)")
    if summary_start == 0:
        raise LogError(path, "no summary section")
    if summary_crc == 0 or zlib.crc32(data[summary_start : end - 4]) != summary_crc:
        raise LogError(path, "CRC mismatch in the summary section")


def _add_chunk(path, contents: _Contents, chunk: Chunk) -> None:
    index = contents.n_chunks
    contents.n_chunks += 1
    span = f"log time {chunk.message_start_time / 1e9:.6g}-{chunk.message_end_time / 1e9:.6g} s"
    try:
        records = breakup_chunk(chunk, validate_crc=True)
    except CRCValidationError:
        raise LogError(path, f"CRC mismatch in chunk {index} ({span})") from None
    except Exception as exc:  # decompression of damaged data fails in library-specific ways
        raise LogError(path, f"corrupt chunk {index} ({span}): {type(exc).__name__}: {exc}") from None
    for record in records:
        if isinstance(record, Schema):
            contents.schemas[record.id] = record
        elif isinstance(record, Channel):
            contents.channels[record.id] = record
        elif isinstance(record, Message):
            if record.channel_id not in contents.channels:
                raise LogError(path, f"chunk {index}: message on unknown channel {record.channel_id}")
            contents.messages.setdefault(record.channel_id, []).append(record)


def _scan(path, data: bytes) -> _Contents:
    """One linear pass with chunk and data-section CRC checks; records before ``DataEnd`` are collected."""
    contents = _Contents()
    data_end = None
    reader = StreamReader(io.BytesIO(data), emit_chunks=True, validate_crcs=True, record_size_limit=len(data))
    try:
        for record in reader.records:
            if data_end is not None:
                continue  # the summary section: checked by its CRC, cross-checked below
            if isinstance(record, Chunk):
                _add_chunk(path, contents, record)
            elif isinstance(record, Metadata):
                contents.metadata[record.name] = record.metadata
            elif isinstance(record, Attachment):
                contents.attachments[record.name] = record
            elif isinstance(record, DataEnd):
                data_end = record
            elif isinstance(record, Footer):
                break
    except LogError:
        raise
    except CRCValidationError:
        raise LogError(path, "CRC mismatch in the data section") from None
    except Exception as exc:  # any parse failure of a damaged record
        raise LogError(path, f"corrupt record in the data section ({type(exc).__name__}: {exc})") from None
    if data_end is None or data_end.data_section_crc == 0:
        raise LogError(path, "no data-section CRC (not written by stt, or damaged)")
    return contents


def _check_summary(path, data: bytes, contents: _Contents) -> None:
    """The summary (read by ``mcap``'s own reader) must describe what the data section holds."""
    summary = make_reader(io.BytesIO(data), validate_crcs=True).get_summary()
    stats = summary.statistics if summary is not None else None
    counts = {cid: len(msgs) for cid, msgs in contents.messages.items()}
    if (
        stats is None
        or stats.chunk_count != contents.n_chunks
        or stats.message_count != sum(counts.values())
        or {cid: n for cid, n in stats.channel_message_counts.items() if n} != counts
        or {cid: c.topic for cid, c in summary.channels.items()}
        != {cid: c.topic for cid, c in contents.channels.items()}
    ):
        raise LogError(path, "summary does not match the data section")


def _load(path) -> _Contents:
    data = _read_bytes(path)
    _check_footer(path, data)
    contents = _scan(path, data)
    _check_summary(path, data, contents)
    return contents


def _schema_columns(properties: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """Column name -> JSON type: nested objects dotted, fixed-length number arrays 1-based."""
    columns: dict[str, str] = {}
    for key, spec in properties.items():
        name = prefix + key
        if spec.get("type") == "object" and "properties" in spec:
            columns.update(_schema_columns(spec["properties"], name + "."))
        elif spec.get("type") == "array" and spec.get("items", {}).get("type") == "number" and "maxItems" in spec:
            columns.update({f"{name}{i}": "number" for i in range(1, spec["maxItems"] + 1)})
        else:
            columns[name] = spec.get("type", "object")
    return columns


def _is_number_list(value) -> bool:
    return (
        isinstance(value, list)
        and bool(value)
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    )


def _flatten(doc: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    row: dict[str, Any] = {}
    for key, value in doc.items():
        name = prefix + key
        if isinstance(value, dict):
            row.update(_flatten(value, name + "."))
        elif _is_number_list(value):
            row.update({f"{name}{i}": v for i, v in enumerate(value, start=1)})
        else:
            row[name] = value
    return row


_DTYPES = {"number": "float64", "integer": "int64", "boolean": "bool", "string": "object"}


def _event_column(name: str) -> str:
    return "t_event" if name == "t" else name


def _topic_frame(path, contents: _Contents, topic: str) -> pd.DataFrame:
    channel = contents.channel(path, topic)
    schema = contents.schemas.get(channel.schema_id)
    if schema is None or schema.encoding != "jsonschema" or channel.message_encoding != "json":
        raise LogError(path, f"topic {topic}: not a JSON channel with a JSON Schema")
    try:
        columns = _schema_columns(json.loads(schema.data)["properties"])
    except (ValueError, KeyError, TypeError, AttributeError):
        raise LogError(path, f"topic {topic}: schema {schema.name} is not a readable JSON Schema") from None
    names = {col: _event_column(col) for col in columns}
    rows, times = [], []
    for k, message in enumerate(contents.messages.get(channel.id, [])):
        try:
            row = _flatten(json.loads(message.data))
        except (ValueError, TypeError, AttributeError):
            raise LogError(path, f"topic {topic}: message {k} is not a JSON object") from None
        if row.keys() != columns.keys():
            raise LogError(path, f"topic {topic}: message {k} does not match schema {schema.name}")
        rows.append([row[col] for col in columns])
        times.append(message.log_time)
    frame = pd.DataFrame(rows, columns=[names[col] for col in columns])
    frame = frame.astype({names[col]: _DTYPES.get(kind, "object") for col, kind in columns.items()})
    ns = np.array(times, dtype=np.int64)
    frame.insert(0, "log_time_ns", ns)
    frame.insert(0, "t", ns / 1e9)
    return frame


def read_topic(path, topic: str) -> pd.DataFrame:
    """One row per message of ``topic``: ``t`` (s), ``log_time_ns`` and the flattened fields.

    Number arrays become 1-based columns (``/control/u`` -> ``u1, u2``; ``/tube`` ->
    ``lower1, lower2, upper1, upper2``), nested objects dotted names
    (``pose.position.x``); ``/events`` gives ``t_event, axis, kind, e`` (an empty frame
    with those columns when nothing happened). The whole file is CRC-checked first.
    """
    return _topic_frame(path, _load(path), topic)


def _decode_metadata(path, contents: _Contents) -> dict:
    record = contents.metadata.get(METADATA_NAME)
    if record is None:
        raise LogError(path, f"no metadata record {METADATA_NAME!r}")
    missing = [key for key in ("method", "controller", "status", *_JSON_METADATA) if key not in record]
    if missing:
        raise LogError(path, f"metadata record {METADATA_NAME!r} lacks {', '.join(missing)}")
    decoded: dict[str, Any] = dict(record)
    for key in _JSON_METADATA:
        try:
            decoded[key] = json.loads(record[key])
        except ValueError:
            raise LogError(path, f"metadata {METADATA_NAME}.{key} is not valid JSON") from None
    return decoded


def read_metadata(path) -> dict:
    """The ``stt`` metadata record, with config, solver_stats, task, tube, versions decoded."""
    return _decode_metadata(path, _load(path))


def _block(frame: pd.DataFrame, name: str) -> np.ndarray:
    cols = [c for c in frame.columns if c.startswith(name) and c[len(name) :].isdigit()]
    return frame[cols].to_numpy(dtype=float)


def _rebuild(path, contents: _Contents, meta: Mapping[str, Any]) -> SimulationLog:
    frames = {topic: _topic_frame(path, contents, topic) for topic in SERIES_TOPICS}
    reference = frames[SERIES_TOPICS[0]]["log_time_ns"].to_numpy()
    for topic, frame in frames.items():
        if not np.array_equal(frame["log_time_ns"].to_numpy(), reference):
            raise LogError(path, f"topic {topic} has other sample times than {SERIES_TOPICS[0]}")
    events = _topic_frame(path, contents, EVENTS_TOPIC)
    lower, upper = _block(frames["/tube"], "lower"), _block(frames["/tube"], "upper")
    return SimulationLog(
        t=reference / 1e9,
        x=_block(frames["/robot/state"], "x"),
        y=_block(frames["/robot/output"], "y"),
        u=_block(frames["/control/u"], "u"),
        e=_block(frames["/control/error"], "e"),
        c=(lower + upper) / 2.0,
        w=(upper - lower) / 2.0,
        events=[
            {"t": float(r.t_event), "axis": int(r.axis), "kind": str(r.kind), "e": float(r.e)}
            for r in events.itertuples(index=False)
        ],
        saturated=bool(meta["saturated"]),
    )


def read_log(path) -> tuple[SimulationLog, dict]:
    """The :class:`SimulationLog` rebuilt from the numeric topics (``c = (lower + upper) / 2``,
    ``w = (upper - lower) / 2``, events from ``/events``) and the decoded metadata."""
    contents = _load(path)
    meta = _decode_metadata(path, contents)
    return _rebuild(path, contents, meta), meta


def validate_log(path) -> None:
    """Full CRC pass plus the section 5 contract (topics, metadata, config attachment); raise
    :class:`LogError` on any defect."""
    contents = _load(path)
    for topic in (*SERIES_TOPICS, EVENTS_TOPIC, POSE_TOPIC, SCENE_TOPIC):
        contents.channel(path, topic)
    _rebuild(path, contents, _decode_metadata(path, contents))
    if CONFIG_ATTACHMENT not in contents.attachments:
        raise LogError(path, f"no attachment {CONFIG_ATTACHMENT!r}")
