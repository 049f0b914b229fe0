"""Per-step measured states from a ROS 2 bag (MCAP or SQLite storage), through `rosbags`.

A robot's driver publishes, after each plan step, the grasp it measured as a
`std_msgs/msg/String` whose `data` is one `MeasuredState` document (docs/schemas/
measured-state.schema.json) on MEASURED_TOPIC; optionally one message on OUTCOME_TOPIC,
`{"outcome": "dropped", "drop_step": 3, "overlap": {"left": 0.7, "right": 0.6}}`, says how the
trial ended. One bag is one trial. A bad message is an InputError naming the bag, the topic
and the message's index; nothing is written.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from vftwin.errors import InputError
from vftwin.robot.records import plan_sha256, trial_record
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.robot import RobotTrial
from vftwin.schemas.validate import parse
from vftwin.storage import parse_json_text

MEASURED_TOPIC = "/vftwin/measured_state"
OUTCOME_TOPIC = "/vftwin/outcome"
STRING_TYPE = "std_msgs/msg/String"
OUTCOME_KEYS = ("outcome", "drop_step", "overlap", "notes")


def _reader(bag: Path) -> Any:
    try:
        from rosbags.highlevel import AnyReader
    except ImportError:  # pragma: no cover - a core dependency
        raise InputError("reading ROS 2 bags needs rosbags: pip install rosbags") from None
    return AnyReader([bag])


def read_bag_messages(bag: Path, topics: tuple[str, ...]) -> dict[str, list[str]]:
    """The `data` of every std_msgs/String message on the topics, in bag time order."""
    from rosbags.highlevel import AnyReaderError

    if not bag.exists():
        raise InputError("no such bag", str(bag))
    out: dict[str, list[str]] = {t: [] for t in topics}
    try:
        with _reader(bag) as reader:
            conns = [c for c in reader.connections if c.topic in topics]
            for c in conns:
                if c.msgtype != STRING_TYPE:
                    raise InputError(f"topic {c.topic} carries {c.msgtype}, expected "
                                     f"{STRING_TYPE} (one JSON document a message)", str(bag))
            for conn, _t, raw in reader.messages(connections=conns):
                out[conn.topic].append(reader.deserialize(raw, conn.msgtype).data)
    except AnyReaderError as e:
        raise InputError(f"not a readable ROS 2 bag ({e})", str(bag)) from None
    return out


def _json(text: str, where: str) -> Any:
    try:
        return parse_json_text(text)
    except ValueError as e:
        raise InputError(f"not a JSON document ({str(e).splitlines()[0]})", where) from None


def import_bag(bag: Path | str, task: str, *, plan: Path | None = None,
               outcome: str | None = None, drop_step: int | None = None,
               measured_topic: str = MEASURED_TOPIC, outcome_topic: str = OUTCOME_TOPIC,
               notes: str = "") -> RobotTrial:
    """One trial record from a bag: its measured states as `steps`, its outcome from the
    outcome topic or from the arguments (an argument and the bag disagreeing is an error)."""
    bag = Path(bag)
    msgs = read_bag_messages(bag, (measured_topic, outcome_topic))
    steps = []
    for i, text in enumerate(msgs[measured_topic]):
        where = f"{bag}:{measured_topic}[{i}]"
        steps.append(parse(MeasuredState, _json(text, where), where))
    if not steps:
        raise InputError(f"no messages on {measured_topic}", str(bag))
    fields: dict[str, Any] = {}
    if len(msgs[outcome_topic]) > 1:
        raise InputError(f"{len(msgs[outcome_topic])} messages on {outcome_topic}, expected one",
                         str(bag))
    if msgs[outcome_topic]:
        where = f"{bag}:{outcome_topic}[0]"
        doc = _json(msgs[outcome_topic][0], where)
        if not isinstance(doc, dict):
            raise InputError("expected an object", where)
        bad = [k for k in doc if k not in OUTCOME_KEYS]
        if bad:
            raise InputError(f"unknown key {bad[0]!r} (known: {', '.join(OUTCOME_KEYS)})", where)
        fields.update(doc)
    for key, given in (("outcome", outcome), ("drop_step", drop_step)):
        if given is not None:
            if key in fields and fields[key] != given:
                raise InputError(f"--{key.replace('_', '-')} {given} but the bag's "
                                 f"{outcome_topic} says {fields[key]}", str(bag))
            fields[key] = given
    if "outcome" not in fields:
        raise InputError(f"no outcome: the bag has no {outcome_topic} message; give --outcome",
                         str(bag))
    if notes:
        fields["notes"] = notes
    if plan is not None:
        fields["plan"] = {"file": str(plan), "sha256": plan_sha256(plan)}
    try:
        return trial_record(task=task, steps=[s.public() for s in steps], **fields)
    except InputError as e:
        raise InputError(str(e), str(bag)) from None


def write_bag(bag: Path | str, states: list[dict[str, Any]], outcome: dict[str, Any] | None,
              storage: str = "mcap") -> None:
    """A ROS 2 bag with the measured states (and the outcome) as a driver would record it:
    for tests and for a lab's tooling to see the expected layout."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    String = ts.types[STRING_TYPE]
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(Path(bag), version=8, storage_plugin=plugin) as w:
        cm = w.add_connection(MEASURED_TOPIC, STRING_TYPE, typestore=ts)
        co = w.add_connection(OUTCOME_TOPIC, STRING_TYPE, typestore=ts)
        t = 1_000_000_000
        for s in states:
            t += 100_000_000
            w.write(cm, t, ts.serialize_cdr(String(data=json.dumps(s)), STRING_TYPE))
        if outcome is not None:
            w.write(co, t + 1, ts.serialize_cdr(String(data=json.dumps(outcome)), STRING_TYPE))
