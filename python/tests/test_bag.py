"""ROS 2 bags (MCAP) against two independent implementations: bags srnpb writes are read back by
``mcap-ros2-support`` with the same poses and stamps (to the nanosecond), and bags written by it
and by ``rosbags`` are read by ``srnpb.read_bag`` bit for bit, every message type."""

from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer

import srnpb

# Stamps with all their nanoseconds: 2023-11-14, and 32 ms (plus a few ns) apart.
START = 1_700_000_000_123_456_789
STEP = 32_000_007

# The message definitions as rosbag2 embeds them, written out from the ROS 2 .msg files.
SEP = "=" * 80 + "\n"
TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
QUAT = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
POSE = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n"
POSE_COV = "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n"
VEC3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
TWIST = "MSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n"
TWIST_COV = "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n"
TRANSFORM = "MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n"
TF_STAMPED = (
    "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\n"
    "Transform transform\n"
)


def msgdef(own: str, *deps: str) -> str:
    return own + "".join(SEP + d for d in deps)


DEFS = {
    "geometry_msgs/msg/PoseStamped": msgdef("std_msgs/Header header\nPose pose\n", HEADER, TIME, POSE, POINT, QUAT),
    "geometry_msgs/msg/PoseWithCovarianceStamped": msgdef(
        "std_msgs/Header header\nPoseWithCovariance pose\n", HEADER, TIME, POSE_COV, POSE, POINT, QUAT
    ),
    "nav_msgs/msg/Odometry": msgdef(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        HEADER, TIME, POSE_COV, POSE, POINT, QUAT, TWIST_COV, TWIST, VEC3,
    ),
    "geometry_msgs/msg/PointStamped": msgdef("std_msgs/Header header\nPoint point\n", HEADER, TIME, POINT),
    "tf2_msgs/msg/TFMessage": msgdef(
        "geometry_msgs/TransformStamped[] transforms\n", TF_STAMPED, HEADER, TIME, TRANSFORM, VEC3, QUAT
    ),
    "std_msgs/msg/String": "string data\n",
}


def read_ros2(path: Path, topic: str) -> List[Any]:
    """The messages of ``topic``, decoded by mcap-ros2-support: (log time, message) pairs."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [(m.log_time, ros) for _, _, m, ros in reader.iter_decoded_messages(topics=[topic])]


def header(ns: int, frame: str = "map") -> Dict[str, Any]:
    return {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": frame}


def pose(x: float, y: float, yaw: float) -> Dict[str, Any]:
    return {
        "position": {"x": x, "y": y, "z": 0.25},
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)},
    }


def message(ty: str, ns: int, x: float, y: float, yaw: float) -> Dict[str, Any]:
    """One message of type ``ty`` placing the robot at x, y facing yaw at stamp ``ns``."""
    p = pose(x, y, yaw)
    cov = {"pose": p, "covariance": [0.01 * k for k in range(36)]}
    if ty == "geometry_msgs/msg/PoseStamped":
        return {"header": header(ns), "pose": p}
    if ty == "geometry_msgs/msg/PoseWithCovarianceStamped":
        return {"header": header(ns), "pose": cov}
    if ty == "nav_msgs/msg/Odometry":
        twist = {"linear": {"x": 0.3, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.1}}
        return {"header": header(ns), "child_frame_id": "base_link", "pose": cov,
                "twist": {"twist": twist, "covariance": [0.0] * 36}}
    if ty == "geometry_msgs/msg/PointStamped":
        return {"header": header(ns), "point": p["position"]}
    tf = {"translation": p["position"], "rotation": p["orientation"]}
    other = {"translation": {"x": 9.0, "y": 9.0, "z": 0.0}, "rotation": p["orientation"]}
    return {"transforms": [
        {"header": header(ns), "child_frame_id": "camera", "transform": other},
        {"header": header(ns), "child_frame_id": "base_link", "transform": tf},
    ]}


def walk(n: int = 120) -> Dict[str, Any]:
    """A curved walk: stamps (ns), positions with every bit used, headings in (-pi, pi]."""
    rng = np.random.default_rng(7)
    k = np.arange(n)
    x = 0.01 * k + rng.normal(0, 1e-3, n)
    y = 0.3 * np.sin(0.05 * k) + rng.normal(0, 1e-3, n)
    yaw = np.angle(np.exp(1j * 0.04 * k))
    return {"ns": START + STEP * k, "x": x, "y": y, "yaw": yaw}


TYPES = list(DEFS)[:5]


def write_with_mcap_ros2(path: Path, w: Dict[str, Any]) -> None:
    """Every pose type on its own topic (``/r/<n>``, TF on ``/tf``), by mcap-ros2-support."""
    with open(path, "wb") as f:
        writer = Writer(f)
        schemas = {ty: writer.register_msgdef(ty, text) for ty, text in DEFS.items()}
        for i in range(len(w["ns"])):
            ns = int(w["ns"][i])
            for n, ty in enumerate(TYPES):
                topic = "/tf" if ty.startswith("tf2") else f"/r/{n}"
                msg = message(ty, ns, float(w["x"][i]), float(w["y"][i]), float(w["yaw"][i]))
                writer.write_message(topic, schemas[ty], msg, log_time=ns, publish_time=ns)
        writer.finish()  # type: ignore[no-untyped-call]


def topic_of(ty: str) -> Dict[str, Any]:
    if ty.startswith("tf2"):
        return {"topic": "/tf", "child_frame": "base_link"}
    return {"topic": f"/r/{TYPES.index(ty)}"}


def check(traj: srnpb.Trajectory, w: Dict[str, Any], ty: str) -> None:
    """Positions bit for bit, stamps to the nanosecond, headings from the quaternion."""
    assert np.array_equal(traj.xy, np.column_stack([w["x"], w["y"]])), ty
    assert traj.meta["start_ns"] == START and traj.meta["frame"] == "map", ty
    assert np.array_equal(traj.t, (w["ns"] - START) / 1e9), ty
    if ty != "geometry_msgs/msg/PointStamped":
        np.testing.assert_allclose(traj.heading, np.unwrap(w["yaw"]), rtol=0, atol=1e-12, err_msg=ty)


@pytest.mark.parametrize("ty", TYPES)
def test_bags_written_by_mcap_ros2_are_read_bit_for_bit(tmp_path: Path, ty: str) -> None:
    w = walk()
    path = tmp_path / "all.mcap"
    write_with_mcap_ros2(path, w)
    check(srnpb.read_bag(path, **topic_of(ty)), w, ty)


def test_bags_written_by_rosbags_are_read_bit_for_bit(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as RosbagsWriter
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    w = walk()
    out = tmp_path / "rosbags"
    with RosbagsWriter(out, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        conns = {ty: writer.add_connection(topic_of(ty)["topic"], ty, typestore=store) for ty in TYPES}
        for i in range(len(w["ns"])):
            ns = int(w["ns"][i])
            sec, nsec = divmod(ns, 10**9)
            hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), frame_id="map")
            pt = T["geometry_msgs/msg/Point"](x=float(w["x"][i]), y=float(w["y"][i]), z=0.25)
            yaw = float(w["yaw"][i])
            q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
            p = T["geometry_msgs/msg/Pose"](position=pt, orientation=q)
            cov = T["geometry_msgs/msg/PoseWithCovariance"](pose=p, covariance=np.zeros(36))
            v = T["geometry_msgs/msg/Vector3"](x=float(w["x"][i]), y=float(w["y"][i]), z=0.25)
            twist = T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=v, angular=v), covariance=np.zeros(36)
            )
            tf = T["geometry_msgs/msg/TransformStamped"](
                header=hdr, child_frame_id="base_link", transform=T["geometry_msgs/msg/Transform"](translation=v, rotation=q)
            )
            msgs = {
                "geometry_msgs/msg/PoseStamped": T["geometry_msgs/msg/PoseStamped"](header=hdr, pose=p),
                "geometry_msgs/msg/PoseWithCovarianceStamped": T["geometry_msgs/msg/PoseWithCovarianceStamped"](
                    header=hdr, pose=cov
                ),
                "nav_msgs/msg/Odometry": T["nav_msgs/msg/Odometry"](
                    header=hdr, child_frame_id="base_link", pose=cov, twist=twist
                ),
                "geometry_msgs/msg/PointStamped": T["geometry_msgs/msg/PointStamped"](header=hdr, point=pt),
                "tf2_msgs/msg/TFMessage": T["tf2_msgs/msg/TFMessage"](transforms=[tf]),
            }
            for ty, msg in msgs.items():
                writer.write(conns[ty], ns, store.serialize_cdr(msg, ty))
    (bag,) = out.glob("*.mcap")
    for ty in TYPES:
        check(srnpb.read_bag(bag, **topic_of(ty)), w, ty)


def test_bags_written_by_srnpb_are_read_by_mcap_ros2_with_the_same_poses_and_stamps(tmp_path: Path) -> None:
    # mcap-ros2-support's bag, read by srnpb and written again: the poses and stamps come back.
    w = walk()
    theirs, ours = tmp_path / "theirs.mcap", tmp_path / "ours.mcap"
    write_with_mcap_ros2(theirs, w)
    traj = srnpb.read_bag(theirs, topic="/r/2")
    walker = srnpb.simulate_walk("circle", seed=0)
    srnpb.write_bag(ours, {"/robot": traj, "/walker": walker})
    for topic in ("/robot/pose", "/robot/odom"):
        got = read_ros2(ours, topic)
        assert [log for log, _ in got] == w["ns"].tolist()
        msgs = [m for _, m in got]
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs]
        assert stamps == w["ns"].tolist(), topic
        assert all(m.header.frame_id == "map" for m in msgs)
        poses = [m.pose.pose if topic.endswith("odom") else m.pose for m in msgs]
        assert np.array_equal([[p.position.x, p.position.y] for p in poses], traj.xy), topic
        q = [p.orientation for p in poses]
        yaw = [2 * math.atan2(o.z, o.w) for o in q]
        np.testing.assert_allclose(np.angle(np.exp(1j * np.array(yaw))), w["yaw"], rtol=0, atol=1e-12)
    # A simulated walk: its times, from the epoch, as stamps rounded to the nanosecond.
    sim = [m for _, m in read_ros2(ours, "/walker/pose")]
    sim_stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in sim])
    assert np.array_equal(sim_stamps, np.round(walker.t * 1e9).astype(np.int64))
    assert np.array_equal([[m.pose.position.x, m.pose.position.y] for m in sim], walker.xy)
    assert srnpb.read_bag(ours, topic="/walker/odom").xy.tobytes() == walker.xy.tobytes()


def labelled(tmp_path: Path) -> Path:
    """Two walks on /robot/odom, labelled "line" then "circle" on /robot/label."""
    path = tmp_path / "demo.mcap"
    with open(path, "wb") as f:
        writer = Writer(f)
        odom = writer.register_msgdef("nav_msgs/msg/Odometry", DEFS["nav_msgs/msg/Odometry"])
        text = writer.register_msgdef("std_msgs/msg/String", DEFS["std_msgs/msg/String"])
        ns = START
        for name in ("line", "circle"):
            writer.write_message("/robot/label", text, {"data": name}, log_time=ns, publish_time=ns)
            for x, y in srnpb.simulate(name, seed=0):
                msg = message("nav_msgs/msg/Odometry", ns, float(x), float(y), 0.0)
                writer.write_message("/robot/odom", odom, msg, log_time=ns, publish_time=ns)
                ns += STEP
        writer.finish()  # type: ignore[no-untyped-call]
    return path


def test_a_label_topic_gives_a_dict_that_train_and_the_estimators_take(tmp_path: Path) -> None:
    recs = srnpb.read_bag(labelled(tmp_path), topic="/robot/odom", labels="/robot/label")
    assert list(recs) == ["line", "circle"]
    assert all(len(v) == 1 for v in recs.values())
    for name, (traj,) in recs.items():
        assert np.array_equal(traj.xy, srnpb.simulate(name, seed=0))
    # train takes the dict as it is, times and all: the model of the arrays with their times.
    model = srnpb.train(recs, epochs=5)
    xy: Dict[str, List[Any]] = {k: [v[0].xy] for k, v in recs.items()}
    t: Dict[str, List[Any]] = {k: [v[0].t] for k, v in recs.items()}
    same = srnpb.train(xy, t=t, epochs=5)
    assert model.to_json() == same.to_json()
    assert model.sample_period == pytest.approx(STEP / 1e9, rel=1e-12)
    # A Trajectory is an array of positions (with its times) wherever one is taken.
    circle = recs["circle"][0]
    a, b = model.recognise(circle), model.recognise(circle.xy, t=circle.t)
    assert np.array_equal(a.pb, b.pb)
    from srnpb.sklearn import PBForecaster

    f = PBForecaster(epochs=3).fit([recs["line"][0], circle])
    assert np.array_equal(f.predict([circle], horizon=4)[0], f.predict([circle.xy], horizon=4)[0])
    with pytest.raises(srnpb.ParameterError, match="brings its own times"):
        model.recognise(circle, t=circle.t)
    # The recognition as a bag, placed in the walk's frame at its stamps.
    out = tmp_path / "out.mcap"
    a.to_bag(out, walk=circle)
    ns = [circle.meta["start_ns"] + round(s * 1e9) for s in circle.t]
    observed = read_ros2(out, "/srnpb/observed")
    assert [log for log, _ in observed] == ns
    assert np.array_equal([[m.pose.position.x, m.pose.position.y] for _, m in observed], circle.xy)
    pred = [m.pose.position for _, m in read_ros2(out, "/srnpb/prediction")]
    assert np.array_equal([[p.x, p.y] for p in pred], a.prediction)
    assert [m.data for _, m in read_ros2(out, "/srnpb/label")] == a.labels
    assert np.array_equal([m.data for _, m in read_ros2(out, "/srnpb/pb")], a.pb)
    conf = [m.data for _, m in read_ros2(out, "/srnpb/confidence")]
    assert np.array_equal(conf, [a.confidences[i, model.labels.index(k)] for i, k in enumerate(a.labels)])


def test_bad_bags_raise_what_is_wrong(tmp_path: Path) -> None:
    path = tmp_path / "all.mcap"
    write_with_mcap_ros2(path, walk(10))
    with pytest.raises(srnpb.FormatError, match=r"no topic /nope in the bag \(its topics: .*/r/0"):
        srnpb.read_bag(path, topic="/nope")
    with pytest.raises(srnpb.FormatError, match="has no transform of frame foot"):
        srnpb.read_bag(path, topic="/tf", child_frame="foot")
    with pytest.raises(srnpb.FormatError, match="label topic /r/0 holds geometry_msgs/msg/PoseStamped"):
        srnpb.read_bag(path, topic="/r/1", labels="/r/0")
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[:-100])
    with pytest.raises(srnpb.FormatError, match="truncated"):
        srnpb.read_bag(cut, topic="/r/0")
    with pytest.raises(FileNotFoundError):
        srnpb.read_bag(tmp_path / "missing.mcap", topic="/r/0")


def built_cli() -> Optional[Path]:
    """The newest `srnpb` binary cargo built for this checkout (CI builds the release one)."""
    dirs = [Path(os.environ["CARGO_TARGET_DIR"])] if "CARGO_TARGET_DIR" in os.environ else []
    dirs.append(Path(__file__).resolve().parents[2] / "target")
    found = [d / p / "srnpb" for d in dirs for p in ("release", "debug") if (d / p / "srnpb").exists()]
    return max(found, key=lambda p: p.stat().st_mtime, default=None)


@pytest.mark.skipif(built_cli() is None, reason="no srnpb binary built here (cargo build --release)")
def test_the_commands_result_bags_decode_with_their_embedded_definitions(tmp_path: Path) -> None:
    # mcap-ros2-support decodes each message from the schema text in the bag alone, as Foxglove does.
    exe = str(built_cli())

    def run(*args: str) -> None:
        subprocess.run([exe, *args, "-q"], check=True, capture_output=True)

    demo, model = labelled(tmp_path), tmp_path / "m.json"
    run("train", str(demo), "--topic", "/robot/odom", "--labels", "/robot/label", "--epochs", "20", "-o", str(model))
    w = walk()
    path = tmp_path / "all.mcap"
    write_with_mcap_ros2(path, w)
    out = {cmd: tmp_path / f"{cmd}.mcap" for cmd in ("recognise", "forecast", "imitate")}
    for cmd, o in out.items():
        extra = ["--horizon", "12"] if cmd == "forecast" else []
        run(cmd, str(model), str(path), "--topic", "/r/2", *extra, "-o", str(o))
    # The command's bag is the one Python writes for the same recognition, byte for byte.
    walk_r2 = srnpb.read_bag(path, topic="/r/2")
    python = tmp_path / "python.mcap"
    srnpb.load(model).recognise(walk_r2).to_bag(python, walk=walk_r2)
    assert python.read_bytes() == out["recognise"].read_bytes()
    ns = w["ns"].tolist()
    observed = read_ros2(out["recognise"], "/srnpb/observed")
    assert [log for log, _ in observed] == ns
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in observed] == ns
    assert all(m.header.frame_id == "map" for _, m in observed)
    xy = [[m.pose.position.x, m.pose.position.y] for _, m in observed]
    assert np.array_equal(xy, np.column_stack([w["x"], w["y"]]))
    assert len(read_ros2(out["recognise"], "/srnpb/prediction")) == len(ns)
    labels = {m.data for _, m in read_ros2(out["recognise"], "/srnpb/label")}
    assert labels <= {"line", "circle"}
    conf = [m.data for _, m in read_ros2(out["recognise"], "/srnpb/confidence")]
    assert len(conf) == len(ns) and all(0 <= c <= 1 for c in conf)
    pb = [m for _, m in read_ros2(out["recognise"], "/srnpb/pb")]
    n_pb = len(srnpb.load(model).pb["line"])
    assert all(len(m.data) == n_pb and m.layout.dim[0].size == n_pb for m in pb)
    ((at, forecast),) = read_ros2(out["forecast"], "/srnpb/forecast")
    assert at == ns[-1] and len(forecast.poses) == 12 and forecast.header.frame_id == "map"
    for series in ("plan", "walked"):
        ((_, p),) = read_ros2(out["imitate"], f"/srnpb/{series}")
        assert len(p.poses) > 10
