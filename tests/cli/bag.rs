//! ROS 2 bags (MCAP) as the commands' input: the same numbers as the same poses in a CSV file,
//! and a bad bag is one clear line, exit 1 and no output file.

use std::path::{Path, PathBuf};

use srnpb::sim::Trajectory;
use srnpb::sim::bag::msgs::{
    Header, PointStamped, PoseWithCovariance, PoseWithCovarianceStamped, Text, TfMessage,
    Transform, TransformStamped,
};
use srnpb::sim::bag::{
    BagQuery, BagWriter, ground_pose, header, log_time, read_bag, stamp_ns, write_trajectory,
};

use super::{fails, ok, s, walk};

/// The stamp of a bag's first pose: 2023-11-14, so that stamps carry all their nanoseconds.
const START_NS: i64 = 1_700_000_000_123_456_789;

/// Simulates `preset` and writes it as a bag (`/walker/pose`, `/walker/odom`) in frame `map`.
fn walk_bag(dir: &Path, preset: &str) -> (PathBuf, Trajectory) {
    let mut traj = Trajectory::read_csv(walk(dir, preset)).unwrap();
    traj.meta.frame = Some("map".into());
    traj.meta.start_ns = Some(START_NS);
    let path = dir.join(format!("{preset}.mcap"));
    traj.write_bag(&path).unwrap();
    (path, traj)
}

/// The recordings `topic` of the bag at `path` holds, as the library reads them.
fn read(path: &Path, q: BagQuery) -> Vec<srnpb::sim::Recording> {
    read_bag(path, &q, &srnpb::Cancel::NEVER).unwrap()
}

fn topic(t: &str) -> BagQuery {
    BagQuery {
        topic: t.into(),
        ..BagQuery::default()
    }
}

/// The recording as a CSV file beside it: the same poses, as a user would export them.
fn as_csv(dir: &Path, name: &str, traj: &Trajectory) -> PathBuf {
    let path = dir.join(format!("{name}.csv"));
    traj.write_csv(&path).unwrap();
    path
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_bag_topic_reads_the_walk_it_was_written_from() {
    let dir = tempfile::tempdir().unwrap();
    let (bag, traj) = walk_bag(dir.path(), "circle");
    for t in ["/walker/pose", "/walker/odom"] {
        let recs = read(&bag, topic(t));
        assert_eq!(recs.len(), 1);
        let got = &recs[0].trajectory;
        // Positions and headings bit for bit, times to the nanosecond.
        assert_eq!((&got.x, &got.y), (&traj.x, &traj.y), "{t}");
        for (a, b) in got.heading.iter().zip(&traj.heading) {
            assert!((a - b).abs() < 1e-12, "{t}: heading {a} vs {b}");
        }
        for (a, b) in got.t.iter().zip(&traj.t) {
            assert!((a - b).abs() <= 0.5e-9, "{t}: time {a} vs {b}");
        }
        assert_eq!(got.meta.frame.as_deref(), Some("map"));
        assert_eq!(got.meta.start_ns, Some(START_NS));
    }
    // The time range cuts: 1 s to 3 s after the first pose, times from the cut's first pose.
    let cut = read(
        &bag,
        BagQuery {
            start: Some(1.0),
            end: Some(3.0),
            ..topic("/walker/pose")
        },
    );
    let inside: Vec<usize> = (0..traj.len())
        .filter(|&i| {
            let ns = stamp_ns(&traj, traj.t[i]) - START_NS;
            (1_000_000_000..=3_000_000_000).contains(&ns)
        })
        .collect();
    let got = &cut[0].trajectory;
    assert_eq!(got.len(), inside.len());
    assert_eq!(got.x[0], traj.x[inside[0]]);
    assert_eq!(got.t[0], 0.0);
    assert_eq!(got.meta.start_ns, Some(stamp_ns(&traj, traj.t[inside[0]])));
}

#[test]
fn simulate_writes_the_walk_as_a_bag() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, mcap) = (dir.path().join("w.csv"), dir.path().join("w.mcap"));
    let stdout = ok(&["simulate", "sine", "--seed", "1", "-o", s(&mcap)]);
    assert!(stdout.contains("w.mcap"), "{stdout}");
    ok(&["simulate", "sine", "--seed", "1", "-q", "-o", s(&csv)]);
    let want = Trajectory::read_csv(&csv).unwrap();
    for t in ["/walker/pose", "/walker/odom"] {
        let got = read(&mcap, topic(t)).remove(0).trajectory;
        assert_eq!((&got.x, &got.y), (&want.x, &want.y), "{t}");
        for (a, b) in got.t.iter().zip(&want.t) {
            assert!((a - b).abs() <= 0.5e-9, "{t}: time {a} vs {b}");
        }
        for (a, b) in got.heading.iter().zip(&want.heading) {
            assert!((a - b).abs() < 1e-12, "{t}: heading {a} vs {b}");
        }
        assert_eq!(got.meta.frame.as_deref(), Some("odom"));
    }
}

#[test]
fn every_pose_type_gives_the_same_positions() {
    let dir = tempfile::tempdir().unwrap();
    let traj = {
        let mut t = Trajectory::read_csv(walk(dir.path(), "line")).unwrap();
        t.meta.start_ns = Some(START_NS);
        t
    };
    let path = dir.path().join("all.mcap");
    let mut bag = BagWriter::create(&path).unwrap();
    write_trajectory(&mut bag, &traj, "/w").unwrap();
    for i in 0..traj.len() {
        let ns = stamp_ns(&traj, traj.t[i]);
        let h = header(ns, "odom").unwrap();
        let pose = ground_pose(traj.x[i], traj.y[i], traj.heading[i]);
        let log = log_time(ns);
        let cov = PoseWithCovarianceStamped {
            header: h.clone(),
            pose: PoseWithCovariance {
                pose,
                ..PoseWithCovariance::default()
            },
        };
        let ty = "geometry_msgs/msg/PoseWithCovarianceStamped";
        bag.write("/w/amcl", ty, log, &cov).unwrap();
        let point = PointStamped {
            header: h.clone(),
            point: pose.position,
        };
        bag.write("/w/point", "geometry_msgs/msg/PointStamped", log, &point)
            .unwrap();
        // Two edges per message: the one asked and another frame of the same tree.
        let tf = |child: &str, x: f64| TransformStamped {
            header: h.clone(),
            child_frame_id: child.into(),
            transform: Transform {
                translation: srnpb::sim::bag::msgs::Point { x, ..pose.position },
                rotation: pose.orientation,
            },
        };
        let msg = TfMessage {
            transforms: vec![tf("base_link", traj.x[i]), tf("camera", 9.0)],
        };
        bag.write("/tf", "tf2_msgs/msg/TFMessage", log, &msg)
            .unwrap();
    }
    bag.commit().unwrap();
    let tf = BagQuery {
        child_frame: Some("base_link".into()),
        parent_frame: Some("odom".into()),
        ..topic("/tf")
    };
    let pose = read(&path, topic("/w/pose")).remove(0).trajectory;
    assert_eq!((&pose.x, &pose.y), (&traj.x, &traj.y));
    for q in [topic("/w/odom"), topic("/w/amcl"), topic("/w/point"), tf] {
        let got = read(&path, q.clone()).remove(0).trajectory;
        assert_eq!(
            (&got.x, &got.y, &got.t),
            (&pose.x, &pose.y, &pose.t),
            "{q:?}"
        );
        if q.topic != "/w/point" {
            assert_eq!(got.heading, pose.heading, "{q:?}");
        }
    }
}

#[test]
fn train_and_recognise_from_a_bag_give_the_files_the_same_poses_give_as_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (line_bag, _) = walk_bag(d, "line");
    let (circle_bag, _) = walk_bag(d, "circle");
    let odom = || topic("/walker/odom");
    let line_csv = as_csv(
        d,
        "line_poses",
        &read(&line_bag, odom()).remove(0).trajectory,
    );
    let circle_csv = as_csv(
        d,
        "circle_poses",
        &read(&circle_bag, odom()).remove(0).trajectory,
    );
    let train = [
        "--label",
        "line,circle",
        "--epochs",
        "30",
        "--seed",
        "3",
        "-q",
    ];
    let (from_bag, from_csv) = (d.join("bag.json"), d.join("csv.json"));
    ok(&[
        &[
            "train",
            s(&line_bag),
            s(&circle_bag),
            "--topic",
            "/walker/odom",
            "-o",
            s(&from_bag),
        ][..],
        &train,
    ]
    .concat());
    ok(&[
        &["train", s(&line_csv), s(&circle_csv), "-o", s(&from_csv)][..],
        &train,
    ]
    .concat());
    assert_eq!(bytes(&from_bag), bytes(&from_csv), "the model files differ");
    let m = s(&from_csv);
    // Each command's output from the bag is the one from the CSV file, byte for byte.
    let runs: [(&str, &[&str]); 4] = [
        ("recognise", &[]),
        ("forecast", &["--at", "60", "--horizon", "12"]),
        ("classify", &[]),
        ("imitate", &["--seed", "3"]),
    ];
    for (cmd, extra) in runs {
        let (a, b) = (
            d.join(format!("{cmd}_bag.csv")),
            d.join(format!("{cmd}_csv.csv")),
        );
        let topic = ["--topic", "/walker/odom"];
        ok(&[
            &[cmd, m, s(&circle_bag)][..],
            &topic,
            extra,
            &["-q", "-o", s(&a)],
        ]
        .concat());
        ok(&[&[cmd, m, s(&circle_csv)][..], extra, &["-q", "-o", s(&b)]].concat());
        let (a, b) = (bytes(&a), bytes(&b));
        if cmd == "classify" {
            // Its first column names the file.
            let rest = |f: &[u8]| {
                let text = String::from_utf8(f.to_vec()).unwrap();
                text.lines()
                    .map(|l| l.split_once(',').unwrap().1.to_string())
                    .collect::<Vec<_>>()
            };
            assert_eq!(rest(&a), rest(&b), "{cmd}");
        } else {
            assert_eq!(a, b, "{cmd}: the outputs differ");
        }
    }
}

/// Writes `runs` (preset, label) one after the other on `/robot/odom`, the label on
/// `/robot/label` when each starts; returns the bag and the walks.
fn labelled_bag(dir: &Path, runs: &[(&str, &str)]) -> (PathBuf, Vec<Trajectory>) {
    let path = dir.join("demo.mcap");
    let mut bag = BagWriter::create(&path).unwrap();
    let mut start = START_NS;
    let mut walks = Vec::new();
    for (preset, label) in runs {
        let mut traj = Trajectory::read_csv(walk(dir, preset)).unwrap();
        traj.meta.start_ns = Some(start);
        let text = Text {
            data: label.to_string(),
        };
        bag.write(
            "/robot/label",
            "std_msgs/msg/String",
            log_time(start),
            &text,
        )
        .unwrap();
        write_trajectory(&mut bag, &traj, "/robot").unwrap();
        start = stamp_ns(&traj, traj.t[traj.len() - 1]) + 500_000_000;
        walks.push(traj);
    }
    bag.commit().unwrap();
    (path, walks)
}

#[test]
fn a_label_topic_cuts_a_demonstration_into_labelled_recordings_in_one_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (bag, walks) = labelled_bag(d, &[("line", "line"), ("circle", "circle")]);
    let q = BagQuery {
        labels: Some("/robot/label".into()),
        ..topic("/robot/odom")
    };
    let recs = read(&bag, q);
    let labels: Vec<_> = recs.iter().map(|r| r.label.clone().unwrap()).collect();
    assert_eq!(labels, ["line", "circle"]);
    for (r, w) in recs.iter().zip(&walks) {
        assert_eq!((&r.trajectory.x, &r.trajectory.y), (&w.x, &w.y));
    }
    let csvs: Vec<PathBuf> = recs
        .iter()
        .map(|r| as_csv(d, r.label.as_deref().unwrap(), &r.trajectory))
        .collect();
    let (from_bag, from_csv) = (d.join("bag.json"), d.join("csv.json"));
    let train = ["--epochs", "20", "--seed", "1", "-q"];
    ok(&[
        &[
            "train",
            s(&bag),
            "--topic",
            "/robot/odom",
            "--labels",
            "/robot/label",
        ][..],
        &train,
        &["-o", s(&from_bag)],
    ]
    .concat());
    ok(&[
        &["train", s(&csvs[0]), s(&csvs[1]), "--label", "line,circle"][..],
        &train,
        &["-o", s(&from_csv)],
    ]
    .concat());
    assert_eq!(bytes(&from_bag), bytes(&from_csv), "the model files differ");
    // One recording is read by the other commands: a label topic is refused there.
    let e = fails(&[
        "recognise",
        s(&from_bag),
        s(&bag),
        "--topic",
        "/robot/odom",
        "--labels",
        "/robot/label",
    ]);
    assert!(e.contains("--labels /robot/label"), "{e}");
}

/// Fails with exit status `code`, writing nothing to `out`; returns the message.
fn refused(args: &[&str], out: &Path, code: i32) -> String {
    let e = fails(args);
    let status = super::srnpb(args).status.code();
    assert_eq!(status, Some(code), "{args:?}: {e}");
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
    e
}

#[test]
fn bad_bags_are_one_clear_line_exit_1_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (good, traj) = walk_bag(d, "line");
    let out = d.join("model.json");
    let train = |bag: &Path, topic: &str| -> String {
        refused(
            &[
                "train",
                s(bag),
                "--topic",
                topic,
                "--epochs",
                "2",
                "-o",
                s(&out),
            ],
            &out,
            1,
        )
    };
    // A foreign type on the topic.
    let foreign = d.join("foreign.mcap");
    let mut bag = BagWriter::create(&foreign).unwrap();
    bag.write("/walker/pose", "std_msgs/msg/String", 1, &Text::default())
        .unwrap();
    bag.commit().unwrap();
    let e = train(&foreign, "/walker/pose");
    assert!(
        e.contains("foreign.mcap")
            && e.contains("topic /walker/pose holds std_msgs/msg/String messages")
            && e.contains("expected one of geometry_msgs/msg/PoseStamped"),
        "{e}"
    );
    // Truncated.
    let whole = bytes(&good);
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &whole[..whole.len() / 2]).unwrap();
    let e = train(&cut, "/walker/pose");
    assert!(e.contains("cut.mcap") && e.contains("truncated"), "{e}");
    // A CRC that does not match: the data section's, in the DataEnd record (opcode 0x0F,
    // length 4, the CRC).
    let mut damaged = whole.clone();
    let at = damaged
        .windows(9)
        .rposition(|w| w == [0x0f, 4, 0, 0, 0, 0, 0, 0, 0])
        .expect("a DataEnd record");
    damaged[at + 9] ^= 0xff;
    let crc = d.join("crc.mcap");
    std::fs::write(&crc, &damaged).unwrap();
    let e = train(&crc, "/walker/pose");
    assert!(
        e.contains("crc.mcap") && e.contains("CRC does not match"),
        "{e}"
    );
    // A topic the bag does not have: its topics are listed.
    let e = train(&good, "/robot/odom");
    assert!(
        e.contains("no topic /robot/odom in the bag")
            && e.contains("/walker/odom (nav_msgs/msg/Odometry)"),
        "{e}"
    );
    // A TF tree without the asked frame: its edges are listed.
    let tf_bag = d.join("tf.mcap");
    let mut bag = BagWriter::create(&tf_bag).unwrap();
    for i in 0..traj.len() {
        let ns = stamp_ns(&traj, traj.t[i]);
        let msg = TfMessage {
            transforms: vec![TransformStamped {
                header: Header {
                    frame_id: "odom".into(),
                    ..header(ns, "").unwrap()
                },
                child_frame_id: "base_link".into(),
                transform: Transform::default(),
            }],
        };
        bag.write("/tf", "tf2_msgs/msg/TFMessage", log_time(ns), &msg)
            .unwrap();
    }
    bag.commit().unwrap();
    let e = refused(
        &[
            "train",
            s(&tf_bag),
            "--topic",
            "/tf",
            "--child-frame",
            "foot",
            "-o",
            s(&out),
        ],
        &out,
        1,
    );
    assert!(
        e.contains("topic /tf has no transform of frame foot") && e.contains("odom -> base_link"),
        "{e}"
    );
    // Not a bag at all, and a sqlite3 one.
    let text = d.join("text.mcap");
    std::fs::write(&text, "t,x,y\n0,0,0\n").unwrap();
    let e = train(&text, "/walker/pose");
    assert!(e.contains("not an MCAP bag"), "{e}");
    let db3 = d.join("run.db3");
    std::fs::write(&db3, "SQLite format 3\0").unwrap();
    let e = refused(&["train", s(&db3), "-o", s(&out)], &out, 2);
    assert!(e.contains("ros2 bag convert"), "{e}");
    // A bag without --topic, bag options for a CSV file: usage errors (exit 2).
    let e = refused(&["train", s(&good), "-o", s(&out)], &out, 2);
    assert!(e.contains("--topic"), "{e}");
    let line = d.join("line.csv");
    let e = refused(
        &["train", s(&line), "--topic", "/walker/pose", "-o", s(&out)],
        &out,
        2,
    );
    assert!(e.contains("apply to bags"), "{e}");
    // The other commands say the same, and write nothing either.
    ok(&["train", s(&line), "--epochs", "2", "-q", "-o", s(&out)]);
    let trace = d.join("trace.csv");
    for cmd in ["recognise", "forecast", "classify", "imitate"] {
        let e = refused(
            &[
                cmd,
                s(&out),
                s(&cut),
                "--topic",
                "/walker/pose",
                "-o",
                s(&trace),
            ],
            &trace,
            1,
        );
        assert!(e.contains("truncated"), "{cmd}: {e}");
    }
}

/// The messages of `topic` in the bag at `path`, decoded, with their log times.
fn messages<T: serde::de::DeserializeOwned>(path: &Path, topic: &str) -> Vec<(u64, T)> {
    raw_messages(path, topic)
        .into_iter()
        .map(|(t, data)| (t, srnpb::sim::bag::decode(&data).unwrap()))
        .collect()
}

/// The log times and CDR bytes of a bag's messages on `topic`.
fn raw_messages(path: &Path, topic: &str) -> Vec<(u64, Vec<u8>)> {
    let bytes = bytes(path);
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| (m.log_time, m.data.to_vec()))
        .collect()
}

#[test]
fn recognise_forecast_and_imitate_write_what_they_conclude_as_a_bag() {
    use srnpb::sim::bag::msgs::{Float64, Float64MultiArray, NavPath};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (line, _) = walk_bag(d, "line");
    let (circle, traj) = walk_bag(d, "circle");
    let m = d.join("m.json");
    let odom = ["--topic", "/walker/odom"];
    ok(&[
        &["train", s(&line), s(&circle)][..],
        &odom,
        &["--epochs", "30", "-q", "-o", s(&m)],
    ]
    .concat());
    // Recognise: each step of the CSV trace, at the walk's stamps and in its frame.
    let (csv, out) = (d.join("trace.csv"), d.join("trace.mcap"));
    for o in [&csv, &out] {
        ok(&[
            &["recognise", s(&m), s(&circle)][..],
            &odom,
            &["-q", "-o", s(o)],
        ]
        .concat());
    }
    let (header, rows) = super::read_csv(&csv);
    let col = |name: &str| super::column(&header, &rows, name);
    let n = rows.len();
    let stamps: Vec<u64> = (0..n)
        .map(|i| log_time(stamp_ns(&traj, traj.t[i])))
        .collect();
    let observed = read(&out, topic("/srnpb/observed")).remove(0).trajectory;
    assert_eq!((observed.x, observed.y), (col("x"), col("y")));
    assert_eq!(observed.meta.frame.as_deref(), Some("map"));
    assert_eq!(observed.meta.start_ns, Some(START_NS));
    let pred = read(&out, topic("/srnpb/prediction")).remove(0).trajectory;
    assert_eq!((pred.x, pred.y), (col("pred_x"), col("pred_y")));
    let labels: Vec<(u64, Text)> = messages(&out, "/srnpb/label");
    assert_eq!(labels.iter().map(|l| l.0).collect::<Vec<_>>(), stamps);
    let want: Vec<&str> = rows
        .iter()
        .map(|r| r[header.iter().position(|h| h == "label").unwrap()].as_str())
        .collect();
    assert_eq!(
        labels.iter().map(|l| l.1.data.as_str()).collect::<Vec<_>>(),
        want
    );
    let conf: Vec<(u64, Float64)> = messages(&out, "/srnpb/confidence");
    let want: Vec<f64> = (0..n)
        .map(|i| col(&format!("conf_{}", want[i]))[i])
        .collect();
    assert_eq!(conf.iter().map(|c| c.1.data).collect::<Vec<_>>(), want);
    let pb: Vec<(u64, Float64MultiArray)> = messages(&out, "/srnpb/pb");
    let n_pb = header.iter().filter(|h| h.starts_with("pb")).count();
    for k in 0..n_pb {
        let got: Vec<f64> = pb.iter().map(|p| p.1.data[k]).collect();
        assert_eq!(got, col(&format!("pb{}", k + 1)), "pb{}", k + 1);
    }
    // Forecast: the forecast rows as a Path, stamped at the last row observed, one sample
    // period apart after it; the walk's rows beside it.
    let (csv, out) = (d.join("ahead.csv"), d.join("ahead.mcap"));
    for o in [&csv, &out] {
        let args = ["--at", "60", "--horizon", "12", "-q", "-o", s(o)];
        ok(&[&["forecast", s(&m), s(&circle)][..], &odom, &args].concat());
    }
    let (header, rows) = super::read_csv(&csv);
    let paths: Vec<(u64, NavPath)> = messages(&out, "/srnpb/forecast");
    assert_eq!(paths.len(), 1);
    let (at, path) = &paths[0];
    assert_eq!(*at, stamps[59]);
    assert_eq!(path.header.frame_id, "map");
    let x: Vec<f64> = path.poses.iter().map(|p| p.pose.position.x).collect();
    assert_eq!(x, super::column(&header, &rows, "x"));
    let period = srnpb::Model::load(&m).unwrap().sample_period().unwrap();
    let last = path.poses[11].header.stamp.nanos();
    let want = stamp_ns(&traj, traj.t[59] + 12.0 * period);
    assert!((last - want).abs() <= 1, "{last} vs {want}");
    let observed = read(&out, topic("/srnpb/observed")).remove(0).trajectory;
    assert_eq!((observed.x, observed.y), (traj.x.clone(), traj.y.clone()));
    // Beside it, the recognition of the 60 rows observed: what `recognise` gives on them.
    let labels: Vec<(u64, Text)> = messages(&out, "/srnpb/label");
    assert_eq!(labels.iter().map(|l| l.0).collect::<Vec<_>>(), stamps[..60]);
    let model = srnpb::Model::load(&m).unwrap();
    let prefix = srnpb::Sequence::from_xy(&traj.xy()[..60]).unwrap();
    let rec = model
        .recognise(&prefix, &srnpb::RecogniserOptions::default())
        .unwrap();
    let pb: Vec<(u64, Float64MultiArray)> = messages(&out, "/srnpb/pb");
    assert_eq!(
        pb.iter().flat_map(|p| p.1.data.clone()).collect::<Vec<_>>(),
        rec.pb
    );
    // Imitate: the plan and B's walk as Paths.
    let (csv, out) = (d.join("i.csv"), d.join("i.mcap"));
    for o in [&csv, &out] {
        ok(&[
            &["imitate", s(&m), s(&circle)][..],
            &odom,
            &["--seed", "3", "-q", "-o", s(o)],
        ]
        .concat());
    }
    let (header, rows) = super::read_csv(&csv);
    for series in ["plan", "walked"] {
        let paths: Vec<(u64, NavPath)> = messages(&out, &format!("/srnpb/{series}"));
        let x: Vec<f64> = paths[0].1.poses.iter().map(|p| p.pose.position.x).collect();
        let want: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] == series)
            .map(|r| {
                r[header.iter().position(|h| h == "x").unwrap()]
                    .parse()
                    .unwrap()
            })
            .collect();
        assert_eq!(x, want, "{series}");
    }
    // What B saw, step by step: the label, its confidence and the PB of every observed row,
    // as `recognise` wrote them above (the last is the label B walked from).
    let trace = d.join("trace.mcap");
    for topic in ["/srnpb/label", "/srnpb/confidence", "/srnpb/pb"] {
        let (a, b) = (raw_messages(&out, topic), raw_messages(&trace, topic));
        assert_eq!(a.len(), traj.len(), "{topic}");
        assert_eq!(a, b, "{topic}");
    }
    // Every channel's schema is embedded, as a viewer needs.
    let bytes = bytes(&out);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let schema = m.unwrap().channel.schema.clone().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert!(!schema.data.is_empty(), "{}", schema.name);
    }
}

#[test]
fn a_record_overrunning_an_uncompressed_chunk_without_crc_is_an_error() {
    // What the fuzzer found: mcap 0.26 panicked on it with overflow checks (see Cargo.toml).
    let mut bag = mcap::WriteOptions::new()
        .compression(None)
        .calculate_chunk_crcs(false)
        .calculate_data_section_crc(false)
        .calculate_summary_section_crc(false)
        .create(std::io::Cursor::new(Vec::new()))
        .unwrap();
    let ty = "geometry_msgs/msg/PoseStamped";
    let def = srnpb::sim::bag::msgs::definition(ty).unwrap();
    let schema = bag.add_schema(ty, "ros2msg", def.as_bytes()).unwrap();
    let channel = bag
        .add_channel(schema, "/p", "cdr", &Default::default())
        .unwrap();
    for i in 1..4u64 {
        let head = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: i as u32,
            log_time: i,
            publish_time: i,
        };
        let msg = srnpb::sim::bag::msgs::PoseStamped::default();
        bag.write_to_known_channel(&head, &srnpb::sim::bag::encode(&msg))
            .unwrap();
    }
    bag.finish().unwrap();
    let mut bytes = bag.into_inner().into_inner();
    // The first message record (opcode 0x05) claims 1 KB more than it has.
    let at = bytes
        .windows(9)
        .position(|w| w[0] == 0x05 && u64::from_le_bytes(w[1..9].try_into().unwrap()) < 256)
        .unwrap();
    let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
    bytes[at + 1..at + 9].copy_from_slice(&(len + 1024).to_le_bytes());
    let e = srnpb::sim::bag::read_bag_bytes(&bytes, &topic("/p")).unwrap_err();
    assert!(e.to_string().contains("bag"), "{e}");
}
