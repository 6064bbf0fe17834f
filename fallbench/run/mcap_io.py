"""Episode export to MCAP (JSON messages), viewable in Foxglove with the robot's URDF.

Topics written by :func:`write_episode_mcap` (all ``message_encoding="json"``, schemas
``jsonschema``; log and publish times are ``time_s`` in nanoseconds):

- ``/tf`` (``foxglove.FrameTransforms``): one transform per URDF link, parent ``world``,
  child the link name, so Foxglove's URDF layer can pose every link directly.
- ``/com`` (``foxglove.PoseInFrame``): the CoM position in ``world`` (identity orientation).
- ``/energy`` (``fallbench.Energy``): ``ke_com_J``, ``ke_full_J``, ``pe_J``.
- ``/contacts`` (``fallbench.ContactForces``): ground normal force in N of *every* link (a
  fixed key set, so Foxglove plot paths such as ``/contacts.forces_N.l_hand`` always
  resolve), plus ``total_N`` and ``push_N`` (norm of the applied push force).
- ``/joint_torques`` (``fallbench.JointTorques``, when the record has actuator torques):
  per joint, the largest ``|torque|`` in N m since the previous frame
  (``abs_torque_Nm.<joint>``).
- ``/robot_description`` (``std_msgs/String``): one message with the URDF text at the first
  time stamp, for Foxglove's URDF layer "topic" source.
- ``/imu`` (``fallbench.IMU``, when the record has the IMU series of
  :func:`fallbench.metrics.episode.derive_imu`): the accelerometer reading in the IMU frame
  (``specific_force_B``, m/s^2, +g up at rest), its norm, the gravity-free acceleration
  in the world frame (``acc_W``) and the tilt from vertical (``tilt_deg``), sampled at
  the frame times (the accelerations are already 10 ms averages).

``/tf``, ``/com`` and ``/energy`` are sampled every ``frame_period_s`` (the first sample of
each period, plus the last step of the episode). ``/contacts`` uses the same time stamps, but
each value is the *maximum* over all steps since the previous frame, so short impact peaks
survive the downsampling. Frames whose link poses are not finite (a diverged episode) are
left out of ``/tf``; other non-finite numbers are written as JSON ``null``.

The URDF is also attached as ``robot.urdf`` (``application/xml``), and ``rec.meta`` is stored
as the metadata record ``episode`` (strings kept, other values JSON-encoded). Runs pass
the robot's display URDF (:attr:`fallbench.core.robot.Robot.display_urdf_path`: its own
visuals, mesh paths made ``file://``, ``package://`` kept for Foxglove's package path),
not the visual-less copy the engines load.
"""

from __future__ import annotations

import io
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import orjson
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from fallbench.core.recording import EpisodeRecord, frame_indices
from fallbench.fileio import atomic_write_bytes

_SEP = (",", ":")
_TIME = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999},
    },
}
_VEC3 = {
    "title": "foxglove.Vector3",
    "type": "object",
    "properties": {k: {"type": "number"} for k in "xyz"},
}
_QUAT = {
    "title": "foxglove.Quaternion",
    "type": "object",
    "properties": {k: {"type": "number"} for k in "xyzw"},
}
FRAME_TRANSFORMS_SCHEMA: dict[str, Any] = {
    "title": "foxglove.FrameTransforms",
    "description": "An array of FrameTransform messages",
    "type": "object",
    "properties": {
        "transforms": {
            "type": "array",
            "items": {
                "title": "foxglove.FrameTransform",
                "type": "object",
                "properties": {
                    "timestamp": _TIME,
                    "parent_frame_id": {"type": "string"},
                    "child_frame_id": {"type": "string"},
                    "translation": _VEC3,
                    "rotation": _QUAT,
                },
            },
        },
    },
}
POSE_IN_FRAME_SCHEMA: dict[str, Any] = {
    "title": "foxglove.PoseInFrame",
    "description": "A timestamped pose for an object or reference frame in 3D space",
    "type": "object",
    "properties": {
        "timestamp": _TIME,
        "frame_id": {"type": "string"},
        "pose": {
            "title": "foxglove.Pose",
            "type": "object",
            "properties": {"position": _VEC3, "orientation": _QUAT},
        },
    },
}
ENERGY_SCHEMA: dict[str, Any] = {
    "title": "fallbench.Energy",
    "description": "Kinetic (CoM and full) and potential energy of the robot, J",
    "type": "object",
    "properties": {
        "timestamp": _TIME,
        "ke_com_J": {"type": ["number", "null"]},
        "ke_full_J": {"type": ["number", "null"]},
        "pe_J": {"type": ["number", "null"]},
    },
}
_NUM3 = {"type": "array", "items": {"type": ["number", "null"]}}
IMU_SCHEMA: dict[str, Any] = {
    "title": "fallbench.IMU",
    "description": "The IMU link's accelerometer (specific force, IMU frame, m/s^2), its "
                   "norm, the world-frame acceleration without gravity, and the tilt (deg)",
    "type": "object",
    "properties": {
        "timestamp": _TIME,
        "specific_force_B": _NUM3,
        "specific_force_norm": {"type": ["number", "null"]},
        "acc_W": _NUM3,
        "tilt_deg": {"type": ["number", "null"]},
    },
}
STRING_SCHEMA: dict[str, Any] = {
    "title": "std_msgs/String",
    "type": "object",
    "properties": {"data": {"type": "string"}},
}


def _contact_schema(link_names: list[str]) -> dict[str, Any]:
    num = {"type": ["number", "null"]}
    return {
        "title": "fallbench.ContactForces",
        "description": "Ground normal force per link in N (max over the frame window)",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "total_N": num,
            "push_N": num,
            "forces_N": {"type": "object", "properties": {name: num for name in link_names}},
        },
    }


def _torque_schema(joint_names: list[str]) -> dict[str, Any]:
    num = {"type": ["number", "null"]}
    return {
        "title": "fallbench.JointTorques",
        "description": "Actuator torque per joint in N m: the largest |torque| over the "
                       "frame window (the PD output clipped to the effort limit)",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "abs_torque_Nm": {"type": "object",
                              "properties": {name: num for name in joint_names}},
        },
    }


def _nullable(values: np.ndarray) -> list:
    """``values.tolist()`` with non-finite entries replaced by ``None``."""
    out = values.tolist()
    if np.isfinite(values).all():
        return out
    bad = ~np.isfinite(values)
    arr = np.asarray(out, dtype=object)
    arr[bad] = None
    return arr.tolist()


def _json_default(obj: Any) -> Any:
    return obj.tolist() if isinstance(obj, (np.ndarray, np.generic)) else str(obj)


def _stringify(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, default=_json_default)


def write_episode_mcap(
    path: str | Path, rec: EpisodeRecord, urdf_path: str | Path, *,
    frame_period_s: float = 0.01,
) -> None:
    """Write one episode as an MCAP file (atomically: tmp file, then rename).

    Args:
        path: Output ``.mcap`` path.
        rec: Episode with its derived arrays filled (:meth:`Kinematics.derive`).
        urdf_path: URDF of the robot, attached and published on ``/robot_description``.
        frame_period_s: Sampling period of the downsampled topics, s (<= 0: every step).
    """
    atomic_write_bytes(path, episode_mcap_bytes(rec, urdf_path, frame_period_s=frame_period_s))


def episode_mcap_bytes(rec: EpisodeRecord, urdf_path: str | Path, *,
                       frame_period_s: float = 0.01) -> bytes:
    """One episode as the bytes of an MCAP file (see :func:`write_episode_mcap`)."""
    urdf_text = Path(urdf_path).read_text()
    links = list(rec.link_names)
    time_s = np.asarray(rec["time_s"], dtype=float)
    idx = frame_indices(time_s, frame_period_s)
    t_ns = np.rint(np.maximum(time_s[idx], 0.0) * 1e9).astype(np.int64).tolist()

    link_pos = np.round(np.asarray(rec["link_pos_W"])[idx], 7)
    link_quat = np.round(np.asarray(rec["link_quat_xyzw"])[idx], 7)
    tf_ok = (np.isfinite(link_pos).all(axis=(1, 2)) & np.isfinite(link_quat).all(axis=(1, 2)))
    tf_ok = tf_ok.tolist()
    link_pos_l, link_quat_l = link_pos.tolist(), link_quat.tolist()
    com_l = _nullable(np.round(np.asarray(rec["com_pos_W"])[idx], 7))
    energy = np.round(np.stack([rec["ke_com_J"], rec["ke_full_J"], rec["pe_J"]], axis=1)[idx], 6)
    energy_l = _nullable(energy)

    # Contacts: max over each window (idx[j-1], idx[j]], so every step counts exactly once.
    force = np.asarray(rec["contact_force_N"], dtype=float)
    push = np.linalg.norm(np.asarray(rec["push_force_W"], dtype=float), axis=1)
    starts = np.concatenate([[0], idx[:-1] + 1]) if len(idx) else np.zeros(0, np.int64)
    if len(idx):
        force_max = np.fmax.reduceat(force, starts, axis=0)
        total_max = np.fmax.reduceat(np.nansum(force, axis=1), starts)
        push_max = np.fmax.reduceat(push, starts)
    else:
        force_max, total_max, push_max = np.zeros((0, len(links))), np.zeros(0), np.zeros(0)
    force_l = _nullable(np.round(force_max, 4))
    total_l = _nullable(np.round(total_max, 4))
    push_l = _nullable(np.round(push_max, 4))

    joints = list(rec.joint_names)
    tau = (np.abs(np.asarray(rec["joint_torque_Nm"], dtype=float))
           if "joint_torque_Nm" in rec else np.zeros((0, len(joints))))
    has_torque = len(idx) > 0 and len(tau) == len(time_s) and np.isfinite(tau).any()
    if has_torque:
        torque_l = _nullable(np.round(np.fmax.reduceat(tau, starts, axis=0), 4))

    has_imu = "imu_specific_force_B" in rec and len(rec["imu_specific_force_B"]) == len(time_s)
    if has_imu:
        f_B = np.asarray(rec["imu_specific_force_B"], dtype=float)[idx]
        imu_f_l = _nullable(np.round(f_B, 5))
        imu_norm_l = _nullable(np.round(np.linalg.norm(f_B, axis=1), 5))
        imu_acc_l = _nullable(np.round(np.asarray(rec["imu_acc_W"], dtype=float)[idx], 5))
        imu_tilt_l = _nullable(np.round(np.asarray(rec["imu_tilt_deg"], dtype=float)[idx], 5))

    stream = io.BytesIO()
    writer = Writer(stream, compression=CompressionType.ZSTD)
    writer.start(profile="", library="fallbench")

    def channel(topic: str, schema: dict[str, Any]) -> int:
        sid = writer.register_schema(
            name=schema["title"], encoding="jsonschema",
            data=json.dumps(schema, separators=_SEP).encode())
        return writer.register_channel(topic=topic, message_encoding="json",
                                       schema_id=sid)

    ch_tf = channel("/tf", FRAME_TRANSFORMS_SCHEMA)
    ch_com = channel("/com", POSE_IN_FRAME_SCHEMA)
    ch_energy = channel("/energy", ENERGY_SCHEMA)
    ch_contacts = channel("/contacts", _contact_schema(links))
    ch_urdf = channel("/robot_description", STRING_SCHEMA)
    ch_imu = channel("/imu", IMU_SCHEMA) if has_imu else None
    ch_torque = channel("/joint_torques", _torque_schema(joints)) if has_torque else None

    seq = 0

    def emit(ch: int, t: int, msg: dict[str, Any]) -> None:
        nonlocal seq
        writer.add_message(channel_id=ch, log_time=t, data=orjson.dumps(msg),
                           publish_time=t, sequence=seq)
        seq += 1

    if t_ns:
        emit(ch_urdf, t_ns[0], {"data": urdf_text})
    for j, t in enumerate(t_ns):
        stamp = {"sec": t // 1_000_000_000, "nsec": t % 1_000_000_000}
        if tf_ok[j]:
            pos_j, quat_j = link_pos_l[j], link_quat_l[j]
            transforms = []
            for i, name in enumerate(links):
                p, q = pos_j[i], quat_j[i]
                transforms.append({
                    "timestamp": stamp, "parent_frame_id": "world",
                    "child_frame_id": name,
                    "translation": {"x": p[0], "y": p[1], "z": p[2]},
                    "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
                })
            emit(ch_tf, t, {"transforms": transforms})
        c = com_l[j]
        emit(ch_com, t, {
            "timestamp": stamp, "frame_id": "world",
            "pose": {"position": {"x": c[0], "y": c[1], "z": c[2]},
                     "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        })
        e = energy_l[j]
        emit(ch_energy, t, {"timestamp": stamp, "ke_com_J": e[0], "ke_full_J": e[1],
                            "pe_J": e[2]})
        emit(ch_contacts, t, {
            "timestamp": stamp, "total_N": total_l[j], "push_N": push_l[j],
            "forces_N": dict(zip(links, force_l[j], strict=True)),
        })
        if ch_torque is not None:
            emit(ch_torque, t, {"timestamp": stamp,
                                "abs_torque_Nm": dict(zip(joints, torque_l[j], strict=True))})
        if ch_imu is not None:
            emit(ch_imu, t, {"timestamp": stamp, "specific_force_B": imu_f_l[j],
                             "specific_force_norm": imu_norm_l[j],
                             "acc_W": imu_acc_l[j], "tilt_deg": imu_tilt_l[j]})

    t0 = t_ns[0] if t_ns else 0
    writer.add_attachment(create_time=time.time_ns(), log_time=t0, name="robot.urdf",
                          media_type="application/xml", data=urdf_text.encode())
    writer.add_metadata("episode", {str(k): _stringify(v) for k, v in rec.meta.items()})
    writer.add_metadata("robot", {
        "link_names": json.dumps(links),
        "joint_names": json.dumps(list(rec.joint_names)),
        "timestep_s": repr(float(rec.timestep_s)),
        "mass_kg": repr(float(rec.mass_kg)),
        "frame_period_s": repr(float(frame_period_s)),
    })
    writer.finish()
    return stream.getvalue()


def read_mcap(path: str | Path) -> dict[str, Any]:
    """Summarise an MCAP file: message counts, schema names, attachments, metadata.

    Returns:
        ``{"topics": {topic: count}, "schemas": {topic: schema_name},
        "attachments": [name], "metadata": {name: dict}, "first": {topic: message}}``,
        where ``first`` holds the JSON-decoded first message of each JSON topic.
    """
    topics: dict[str, int] = {}
    schemas: dict[str, str] = {}
    first: dict[str, Any] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        if summary is not None:
            for ch in summary.channels.values():
                topics.setdefault(ch.topic, 0)
                schema = summary.schemas.get(ch.schema_id)
                schemas[ch.topic] = schema.name if schema is not None else ""
        for schema, ch, msg in reader.iter_messages(log_time_order=False):
            topics[ch.topic] = topics.get(ch.topic, 0) + 1
            if ch.topic not in schemas:
                schemas[ch.topic] = schema.name if schema is not None else ""
            if ch.topic not in first and ch.message_encoding == "json":
                first[ch.topic] = json.loads(msg.data)
        attachments = [a.name for a in reader.iter_attachments()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return {"topics": topics, "schemas": schemas, "attachments": attachments,
            "metadata": metadata, "first": first}
