"""Robot recordings in and out: two walkers in one ROS 2 bag, train from one, recognise the other.

Walker 1 demonstrates the paper's three walks one after another while a `/robot1/label` topic
says which it is doing; walker 2 walks an untrained variant of one of them. Both are recorded in
one MCAP bag, as `ros2 bag record` would (written here with mcap-ros2-support, a test and
example dependency, not srnpb's). srnpb reads walker 1's labelled stretches, trains on them,
recognises walker 2's walk and writes what it concluded as `out.mcap`, which Foxglove opens:

    python python/examples/bag.py --quick --out /tmp/bag
    python python/examples/bag.py --bag walkers.mcap --result out.mcap   # paths of the two bags

The same with the command line: ``srnpb train walkers.mcap --topic /robot1/pose --labels
/robot1/label -o model.json`` and ``srnpb recognise model.json walkers.mcap --topic
/robot2/pose -o out.mcap``.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np
from mcap_ros2.writer import Writer

import srnpb

# 2026-12-24 00:00 UTC, the recording's first stamp, in nanoseconds.
START_NS = 1_798_070_400_000_000_000
DEMO = ("line", "circle", "sine")
OTHER = "circle2"

# geometry_msgs/msg/PoseStamped as rosbag2 embeds it: the fields, then each type it uses.
POSE_STAMPED = "\n".join(
    [
        "std_msgs/Header header\nPose pose",
        *(
            "=" * 80 + f"\nMSG: {name}\n{fields}"
            for name, fields in [
                ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id"),
                ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec"),
                ("geometry_msgs/Pose", "Point position\nQuaternion orientation"),
                ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z"),
                ("geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1"),
            ]
        ),
    ]
) + "\n"


def arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", default=os.environ.get("SRNPB_QUICK") == "1",
                        help="short training, for CI (also SRNPB_QUICK=1)")
    parser.add_argument("--out", type=Path, default=Path("results/python/bag"), help="folder for the bags")
    parser.add_argument("--bag", type=Path, default=None, help="the walkers' bag (default: OUT/walkers.mcap)")
    parser.add_argument("--result", type=Path, default=None, help="the result bag (default: OUT/out.mcap)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the walks and of training")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    args.bag = args.bag or args.out / "walkers.mcap"
    args.result = args.result or args.out / "out.mcap"
    return args


def pose(ns: int, x: float, y: float, heading: float) -> Dict[str, Any]:
    """A PoseStamped in frame "odom" at stamp ``ns``."""
    return {
        "header": {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": "odom"},
        "pose": {
            "position": {"x": x, "y": y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(heading / 2), "w": math.cos(heading / 2)},
        },
    }


def record(path: Path, seed: int) -> Tuple[int, int]:
    """Walker 1's labelled demonstration and walker 2's walk, interleaved in time as a recorder
    writes them; returns the rows of each."""
    messages: List[Tuple[int, str, Dict[str, Any]]] = []
    ns, offset, rows = START_NS, np.zeros(2), 0
    for name in DEMO:
        walk = srnpb.simulate_walk(name, seed=seed)
        messages.append((ns, "/robot1/label", {"data": name}))
        xy = walk.xy - walk.xy[0] + offset  # each walk starts where the last ended
        for t, (x, y), h in zip(walk.t, xy, walk.heading):
            messages.append((ns + round(t * 1e9), "/robot1/pose", pose(ns + round(t * 1e9), x, y, h)))
        ns += round(walk.t[-1] * 1e9) + round((walk.t[1] - walk.t[0]) * 1e9)
        offset = xy[-1] + (xy[-1] - xy[-2])
        rows += len(walk)
    other = srnpb.simulate_walk(OTHER, seed=seed + 1)
    for t, (x, y), h in zip(other.t, other.xy + [2.0, 0.0], other.heading):
        stamp = START_NS + round(t * 1e9)
        messages.append((stamp, "/robot2/pose", pose(stamp, x, y, h)))
    messages.sort(key=lambda m: m[0])
    with open(path, "wb") as f:
        writer = Writer(f)
        schemas = {
            "pose": writer.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED),
            "label": writer.register_msgdef("std_msgs/msg/String", "string data\n"),
        }
        for stamp, topic, msg in messages:
            writer.write_message(topic, schemas[topic.rsplit("/", 1)[1]], msg, log_time=stamp, publish_time=stamp)
        writer.finish()  # type: ignore[no-untyped-call]
    return rows, len(other)


def main() -> None:
    args = arguments()
    rows1, rows2 = record(args.bag, args.seed)
    print(f"{args.bag}: walker 1 on /robot1/pose ({rows1} poses, labelled on /robot1/label), "
          f"walker 2 on /robot2/pose ({rows2} poses)")
    demo = srnpb.read_bag(args.bag, topic="/robot1/pose", labels="/robot1/label")
    print("labelled stretches:", {label: [len(r) for r in recs] for label, recs in demo.items()})
    model = srnpb.train(demo, epochs=300 if args.quick else None, seed=args.seed, unit="m")
    model.save(args.out / "model.json")
    walk = srnpb.read_bag(args.bag, topic="/robot2/pose")
    rec = model.recognise(walk)
    rec.to_bag(args.result, walk=walk)
    share = rec.labels.count(rec.label) / len(rec.labels)
    print(f"walker 2 ({OTHER}) recognised as {rec.label} ({100 * share:.0f}% of steps); one-step RMSE "
          f"{srnpb.one_step_rmse(walk, rec.prediction)} m")
    print(f"{args.result}: /srnpb/observed, /srnpb/prediction (PoseStamped in {walk.meta['frame']}), "
          "/srnpb/label, /srnpb/confidence, /srnpb/pb, at walker 2's stamps")


if __name__ == "__main__":
    main()
