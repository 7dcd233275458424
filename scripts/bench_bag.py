"""Recognising from a big ROS 2 bag: memory and speed against the same poses as CSV (issue 31).

Writes a bag of about ``--gb`` GB: ``--poses`` PoseStamped on /robot/pose at 32 ms and
sensor_msgs/msg/Image frames (320x240 rgb8, 230 KB) on /camera/image filling the rest, in
uncompressed 4 MB chunks (as rosbag2's MCAP writer does by default), and the same poses as a
CSV file; then times ``srnpb recognise`` on both, under /usr/bin/time for the peak RSS:

    python3 scripts/bench_bag.py --srnpb target/release/srnpb --out /tmp/bench_bag

Needs the ``mcap`` package. Prints one line per input: seconds, rows/s, peak RSS (MB); and
whether the two traces are the same bytes.
"""

from __future__ import annotations

import argparse
import math
import re
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Tuple

from mcap.writer import CompressionType, Writer

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python" / "examples"))
from bag import POSE_STAMPED  # noqa: E402  (the definition the example embeds)

STEP_NS = 32_000_000
START_NS = 1_798_070_400_000_000_000
IMAGE = (240, 320, 3)


def cdr_string(s: str, at: int) -> Tuple[bytes, int]:
    """A CDR string at body offset ``at``: aligned length, bytes, NUL."""
    pad = (-at) % 4
    raw = s.encode() + b"\0"
    out = b"\0" * pad + struct.pack("<I", len(raw)) + raw
    return out, at + len(out)


def pose_cdr(ns: int, x: float, y: float, yaw: float) -> bytes:
    body = struct.pack("<iI", ns // 10**9, ns % 10**9)
    frame, at = cdr_string("odom", len(body))
    body += frame + b"\0" * ((-at) % 8)
    body += struct.pack("<7d", x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    return b"\0\x01\0\0" + body


def image_cdr(ns: int, data: bytes) -> bytes:
    body = struct.pack("<iI", ns // 10**9, ns % 10**9)
    frame, at = cdr_string("camera", len(body))
    body += frame + b"\0" * ((-at) % 4)
    body += struct.pack("<II", IMAGE[0], IMAGE[1])
    enc, at = cdr_string("rgb8", len(body))
    body += enc + b"\0"  # is_bigendian
    body += b"\0" * ((-(len(body))) % 4) + struct.pack("<I", IMAGE[1] * IMAGE[2])
    return b"\0\x01\0\0" + body + struct.pack("<I", len(data)) + data


def write(out: Path, poses: int, gb: float) -> None:
    frame = bytes(range(256)) * (IMAGE[0] * IMAGE[1] * IMAGE[2] // 256)
    images = max(1, int(gb * 1e9 / len(frame)))
    every = poses / images
    image_def = (
        "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
        "uint32 step\nuint8[] data\n"
    )
    with open(out / "big.mcap", "wb") as f, open(out / "poses.csv", "w") as csv:
        w = Writer(f, chunk_size=4 << 20, compression=CompressionType.NONE)
        w.start(profile="ros2", library="srnpb bench_bag.py")
        ps = w.register_schema("geometry_msgs/msg/PoseStamped", "ros2msg", POSE_STAMPED.encode())
        im = w.register_schema("sensor_msgs/msg/Image", "ros2msg", image_def.encode())
        pc = w.register_channel("/robot/pose", "cdr", ps)
        ic = w.register_channel("/camera/image", "cdr", im)
        csv.write("t,x,y\n")
        shown = 0
        for k in range(poses):
            ns = START_NS + k * STEP_NS
            # A walk that curves one way and the other, 2 cm a step.
            s = 0.02 * k
            x, y, yaw = s, 0.5 * math.sin(s / 3), math.atan2(0.5 / 3 * math.cos(s / 3), 1)
            w.add_message(pc, log_time=ns, data=pose_cdr(ns, x, y, yaw), publish_time=ns)
            csv.write(f"{repr(k * STEP_NS / 1e9)},{repr(x)},{repr(y)}\n")
            while shown < images and shown * every <= k:
                w.add_message(ic, log_time=ns, data=image_cdr(ns, frame), publish_time=ns)
                shown += 1
        w.finish()  # type: ignore[no-untyped-call]


def timed(cmd: list[str]) -> Tuple[float, float]:
    """Wall seconds and peak RSS (MB) of ``cmd``."""
    start = time.perf_counter()
    done = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True, check=True)
    seconds = time.perf_counter() - start
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr).group(1))  # type: ignore[union-attr]
    return seconds, rss / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--srnpb", default="target/release/srnpb", help="the srnpb binary")
    parser.add_argument("--out", type=Path, default=Path("/tmp/bench_bag"))
    parser.add_argument("--poses", type=int, default=200_000)
    parser.add_argument("--gb", type=float, default=1.0)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if not (args.out / "big.mcap").exists():
        write(args.out, args.poses, args.gb)
    print(f"bag {(args.out / 'big.mcap').stat().st_size / 1e9:.2f} GB, {args.poses} poses")
    model = args.out / "model.json"
    if not model.exists():
        walk = args.out / "walk.csv"
        subprocess.run([args.srnpb, "-q", "simulate", "sine", "-o", str(walk)], check=True)
        subprocess.run([args.srnpb, "-q", "train", str(walk), "--epochs", "50", "-o", str(model)], check=True)
    runs = {
        "csv": [str(args.out / "poses.csv"), "-o", str(args.out / "trace_csv.csv")],
        "bag": [str(args.out / "big.mcap"), "--topic", "/robot/pose", "-o", str(args.out / "trace_bag.csv")],
    }
    rates = {}
    for name, rest in runs.items():
        seconds, rss = timed([args.srnpb, "-q", "recognise", str(model), *rest])
        rates[name] = args.poses / seconds
        print(f"{name}: {seconds:.2f} s, {rates[name]:,.0f} rows/s, peak RSS {rss:.0f} MB")
    same = (args.out / "trace_csv.csv").read_bytes() == (args.out / "trace_bag.csv").read_bytes()
    print(f"bag / csv rows/s: {rates['bag'] / rates['csv']:.2f}; traces identical: {same}")


if __name__ == "__main__":
    main()
