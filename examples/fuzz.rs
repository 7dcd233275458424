//! Fuzzes the four parsers of untrusted input on stable Rust: the model loader (bytes through
//! `read_from` and `Model::from_json`), the CSV reader (`Trajectory::table_from_str`, one
//! recording and long tables), the path spec parser (`PathSpec` from JSON, `check_given`,
//! then its length and points) and the ROS 2 bag reader (`bag::read_bag_bytes`: the MCAP
//! container, the CDR messages, TF frames, label topics and time ranges). Inputs are generated from valid seeds by byte-level mutations
//! (flips, inserts, deletes, copies, splices, interesting numbers and tokens) and, for the JSON
//! targets, tree mutations of the parsed value; mutants that parse are kept in a small corpus so
//! the search can go deeper. No coverage feedback: that would need cargo-afl or honggfuzz.
//!
//! `cargo run --release --example fuzz -- [--target model|csv|path|bag|all] [--execs N] [--seed S]`
//! prints, per target, executions, seconds, panics and the slowest execution, and exits 1 on a
//! panic or a hang (`scripts/test.sh` runs a short one). A hang is an input slower than 1 s in
//! three runs: on a loaded machine one slow run can be the scheduler, not the parser.
//! `--replay FILE...` (with `--target`) times saved inputs again.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, RngCore, SeedableRng};
use serde_json::Value;
use srnpb::sim::{CsvOptions, PathSpec, Trajectory, WalkerOptions};
use srnpb::{Config, InputKind, Model, Sequence, TimeUnit, read_from};

/// An execution slower than this is a hang.
const HANG: Duration = Duration::from_secs(1);
/// Most inputs kept in a target's corpus besides its seeds.
const CORPUS: usize = 256;
/// Longest input made, bytes.
const MAX_LEN: usize = 1 << 16;

/// Numbers and tokens that break parsers more often than random bytes do.
const INTERESTING: [&str; 24] = [
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e309",
    "5e-324",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551616",
    "4294967296",
    "9007199254740993",
    "0.1",
    "1e12",
    "\"\"",
    "null",
    "true",
    "[]",
    "{}",
    "\u{feff}",
    "\r\n",
];
const TOKENS: [&str; 12] = [
    "{", "}", "[", "]", "\"", ",", ":", "\n", "#", ";", "\t", "\0",
];

/// One parser under test: its name, seed inputs and the call.
struct Target {
    name: &'static str,
    seeds: Vec<Vec<u8>>,
    json: bool,
    run: fn(&[u8]) -> bool,
}

/// A model file from bytes, as `srnpb recognise` reads one. A model that loads says it is
/// unchecked exactly when its file is version 2 (no checksum): callers warn on that.
fn run_model(bytes: &[u8]) -> bool {
    let mut r = bytes;
    let Ok(text) = read_from(&mut r, "fuzz.json".as_ref(), InputKind::Model) else {
        return false;
    };
    let Ok(model) = Model::from_json(&text) else {
        return false;
    };
    let version = serde_json::from_str::<Value>(&text).map(|v| v["version"].as_u64());
    assert_eq!(
        model.unchecked(),
        matches!(version, Ok(Some(2))),
        "a version {version:?} file loaded with unchecked() {}",
        model.unchecked()
    );
    true
}

/// A CSV as one recording, as a `;` table split by `seq` with labels and times in
/// milliseconds, and as a tab table.
fn run_csv(bytes: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return false;
    };
    let one = Trajectory::from_csv_str(text).is_ok();
    for opts in [
        CsvOptions {
            delimiter: b';',
            id: Some("seq".into()),
            label: Some("label".into()),
            time_unit: Some(TimeUnit::Milliseconds),
        },
        CsvOptions {
            delimiter: b'\t',
            ..CsvOptions::default()
        },
    ] {
        let _ = Trajectory::table_from_str(text, &opts);
    }
    one
}

/// A path spec as the CLI and Python take one; a valid one is traced at 5 cm.
fn run_path(bytes: &[u8]) -> bool {
    let Ok(spec) = serde_json::from_slice::<PathSpec>(bytes) else {
        return false;
    };
    if spec.check_given().is_err() {
        return false;
    }
    let _ = spec.arc_length();
    !spec.points(0.05).is_empty()
}

/// A bag as one of the commands reads it: a pose topic, a label topic cutting it, a TF frame,
/// a time range.
fn run_bag(bytes: &[u8]) -> bool {
    use srnpb::sim::bag::{BagQuery, read_bag_bytes};
    let topic = |t: &str| BagQuery {
        topic: t.into(),
        ..BagQuery::default()
    };
    let queries = [
        topic("/w/pose"),
        BagQuery {
            labels: Some("/w/label".into()),
            ..topic("/w/odom")
        },
        BagQuery {
            child_frame: Some("base_link".into()),
            ..topic("/tf")
        },
        BagQuery {
            start: Some(0.05),
            end: Some(0.2),
            ..topic("/w/point")
        },
    ];
    let mut parsed = false;
    for q in &queries {
        if let Ok(recordings) = read_bag_bytes(bytes, q) {
            assert!(!recordings.is_empty(), "{q:?}: Ok without a recording");
            parsed = true;
        }
    }
    parsed
}

/// Bags of a short walk on every topic `run_bag` asks for: as srnpb writes them (zstd chunks,
/// CRCs), and with plain chunks and no CRCs (a CRC of 0 is not checked), so that mutants get
/// past the container to the records and messages.
fn bag_seeds() -> Vec<Vec<u8>> {
    use srnpb::sim::bag::msgs::{PointStamped, Text, TfMessage, Transform, TransformStamped};
    use srnpb::sim::bag::{encode, ground_pose, header, msgs};
    let walk = srnpb::sim::simulate_preset("circle2", &WalkerOptions::default())
        .expect("the preset walks");
    let plain = mcap::WriteOptions::new()
        .compression(None)
        .calculate_chunk_crcs(false)
        .calculate_data_section_crc(false)
        .calculate_summary_section_crc(false);
    let mut seeds = Vec::new();
    for options in [mcap::WriteOptions::new().profile("ros2"), plain] {
        let mut bag = options
            .create(std::io::Cursor::new(Vec::new()))
            .expect("a bag");
        let channel = |bag: &mut mcap::Writer<_>, topic: &str, ty: &str| {
            let def = msgs::definition(ty).expect("a definition");
            let schema = bag
                .add_schema(ty, "ros2msg", def.as_bytes())
                .expect("a schema");
            bag.add_channel(schema, topic, "cdr", &Default::default())
                .expect("a channel")
        };
        let pose = channel(&mut bag, "/w/pose", "geometry_msgs/msg/PoseStamped");
        let odom = channel(&mut bag, "/w/odom", "nav_msgs/msg/Odometry");
        let point = channel(&mut bag, "/w/point", "geometry_msgs/msg/PointStamped");
        let label = channel(&mut bag, "/w/label", "std_msgs/msg/String");
        let tf = channel(&mut bag, "/tf", "tf2_msgs/msg/TFMessage");
        for i in 0..12 {
            let ns = 1_700_000_000_000_000_000 + (walk.t[i] * 1e9) as i64;
            let h = header(ns, "odom").expect("a stamp");
            let p = ground_pose(walk.x[i], walk.y[i], walk.heading[i]);
            let mut write = |channel_id: u16, data: Vec<u8>| {
                let head = mcap::records::MessageHeader {
                    channel_id,
                    sequence: i as u32,
                    log_time: ns as u64,
                    publish_time: ns as u64,
                };
                bag.write_to_known_channel(&head, &data).expect("written");
            };
            if i % 5 == 0 {
                let data = ["a", "b", ""][i / 5].to_string();
                write(label, encode(&Text { data }));
            }
            let stamped = msgs::PoseStamped {
                header: h.clone(),
                pose: p,
            };
            write(pose, encode(&stamped));
            let o = msgs::Odometry {
                header: h.clone(),
                child_frame_id: "base_link".into(),
                pose: msgs::PoseWithCovariance {
                    pose: p,
                    ..Default::default()
                },
                ..Default::default()
            };
            write(odom, encode(&o));
            let pt = PointStamped {
                header: h.clone(),
                point: p.position,
            };
            write(point, encode(&pt));
            let edge = TransformStamped {
                header: h,
                child_frame_id: "base_link".into(),
                transform: Transform {
                    translation: p.position,
                    rotation: p.orientation,
                },
            };
            write(
                tf,
                encode(&TfMessage {
                    transforms: vec![edge],
                }),
            );
        }
        bag.finish().expect("finished");
        seeds.push(bag.into_inner().into_inner());
    }
    seeds
}

/// Valid model files: one label (no shape network) sealed and as version 2, so that mutants
/// reach the field checks past the checksum, and two labels with a shape network.
fn model_seeds() -> Vec<Vec<u8>> {
    let walk = |f: f64| -> Sequence {
        let rows: Vec<[f64; 2]> = (0..40)
            .map(|t| [0.01 * t as f64, 0.02 * (f * t as f64).sin()])
            .collect();
        Sequence::from_xy(&rows).expect("finite rows")
    };
    let small = Config {
        hidden: 2,
        pb: 1,
        epochs: 3,
        ..Config::default()
    };
    let one = srnpb::train(&[("a".into(), walk(0.3))], &small).expect("trains");
    let two =
        srnpb::train(&[("a".into(), walk(0.3)), ("b".into(), walk(0.9))], &small).expect("trains");
    let mut seeds = Vec::new();
    for m in [&one, &two] {
        let json = m.to_json().expect("serialises");
        let mut value: Value = serde_json::from_str(&json).expect("valid JSON");
        let file = value.as_object_mut().expect("an object");
        file.remove("checksum");
        file.insert("version".into(), srnpb::MODEL_VERSION_UNSEALED.into());
        seeds.push(value.to_string().into_bytes());
        seeds.push(json.into_bytes());
    }
    seeds
}

fn csv_seeds() -> Vec<Vec<u8>> {
    let walk = srnpb::sim::simulate_preset("circle2", &WalkerOptions::default())
        .expect("the preset walks");
    let mut short = walk.clone();
    let n = 12;
    short.t.truncate(n);
    short.x.truncate(n);
    short.y.truncate(n);
    short.heading.truncate(n);
    [
        short.to_csv_string().expect("writes"),
        "step, Time ,X,Z,Y\n1,0.0,0.5,9,1.0\n2,0.02,0.5,9,1.5\n\n3,0.04,0.0,9,1.5\n".into(),
        "seq;t;x;y;label\nb;0;1;2;up\na;0;5;6;down\nb;0.5;3;4;up\na;1;7;8;down\n".into(),
        "\u{feff}x\ty\r\n1\t2\r\n3\t4\r\n".into(),
        "# c\nx,y,heading\n1,2,0.5\n3,4,0.7\n".into(),
    ]
    .into_iter()
    .map(String::into_bytes)
    .collect()
}

fn path_seeds() -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = srnpb::sim::PRESETS
        .iter()
        .map(|p| serde_json::to_vec(&PathSpec::preset(p).expect("a preset")).expect("JSON"))
        .collect();
    seeds.push(
        br#"{"kind":"composite","segments":[{"kind":"line","length":0.5,"heading":1.0},{"kind":"half_circle","radius":0.4,"turn":"right"},{"kind":"sine","amplitude":0.1,"wavenumber":3.0,"length":0.6}]}"#.to_vec(),
    );
    seeds.push(br#"{"kind":"waypoints","points":[[0,0],[0.5,0],[0.5,0.5],[1.0,0.6]]}"#.to_vec());
    seeds
}

/// A byte-level mutant of `input` (`other`: another corpus entry to splice from).
fn mutate_bytes(rng: &mut StdRng, input: &[u8], other: &[u8]) -> Vec<u8> {
    let mut out = input.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let n = out.len();
        let at = if n == 0 { 0 } else { rng.random_range(0..=n) };
        match rng.random_range(0..9) {
            0 if n > 0 => {
                let i = at.min(n - 1);
                out[i] ^= 1 << rng.random_range(0..8);
            }
            1 => out.insert(at, rng.random()),
            2 if n > 0 => {
                let end = (at + rng.random_range(1..=16)).min(n);
                out.drain(at.min(n)..end);
            }
            3 if n > 0 => {
                let start = rng.random_range(0..n);
                let end = (start + rng.random_range(1..=64)).min(n);
                let piece = out[start..end].to_vec();
                out.splice(at..at, piece);
            }
            4 if !other.is_empty() => {
                let start = rng.random_range(0..other.len());
                let end = (start + rng.random_range(1..=256)).min(other.len());
                let cut = (at + rng.random_range(0..=64)).min(n);
                out.splice(at..cut, other[start..end].iter().copied());
            }
            5 => {
                // A number of the input replaced by an interesting one.
                let digits: Vec<usize> = (0..n).filter(|&i| out[i].is_ascii_digit()).collect();
                let word = INTERESTING[rng.random_range(0..INTERESTING.len())].as_bytes();
                if let Some(&i) = digits.get(rng.random_range(0..digits.len().max(1))) {
                    let mut end = i;
                    while end < n && (out[end].is_ascii_digit() || b".eE-+".contains(&out[end])) {
                        end += 1;
                    }
                    out.splice(i..end, word.iter().copied());
                } else {
                    out.splice(at..at, word.iter().copied());
                }
            }
            6 => {
                let word = TOKENS[rng.random_range(0..TOKENS.len())].as_bytes();
                out.splice(at..at, word.iter().copied());
            }
            7 if n > 0 => out.truncate(at),
            _ => {
                // A run of one byte: long fields, deep nesting.
                let b = [b'9', b'[', b'{', b'"', b',', b'a'][rng.random_range(0..6)];
                let len = 1 << rng.random_range(0..14);
                out.splice(at..at, std::iter::repeat_n(b, len));
            }
        }
    }
    out.truncate(MAX_LEN);
    out
}

/// A random JSON value, at most `depth` levels deep.
fn random_value(rng: &mut StdRng, depth: u32) -> Value {
    match rng.random_range(0..if depth == 0 { 5 } else { 7 }) {
        0 => Value::Null,
        1 => Value::Bool(rng.random()),
        2 => serde_json::json!(rng.random_range(-3i64..300)),
        3 => {
            let word = INTERESTING[rng.random_range(0..INTERESTING.len())];
            serde_json::from_str(word).unwrap_or_else(|_| Value::from(rng.random::<f64>()))
        }
        4 => Value::String(
            ["", "a", "line", "tanh", "sgd", "half_circle"][rng.random_range(0..6)].into(),
        ),
        5 => Value::Array(
            (0..rng.random_range(0..4))
                .map(|_| random_value(rng, depth - 1))
                .collect(),
        ),
        _ => {
            let mut map = serde_json::Map::new();
            map.insert("kind".into(), random_value(rng, 0));
            map.insert("x".into(), random_value(rng, depth - 1));
            Value::Object(map)
        }
    }
}

/// Every node of `v` as a JSON pointer.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                pointers(item, format!("{at}/{i}"), out);
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                pointers(
                    item,
                    format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                    out,
                );
            }
        }
        _ => {}
    }
    out.push(at);
}

/// A tree mutant of a JSON input: a node replaced, removed, duplicated or its number scaled.
fn mutate_json(rng: &mut StdRng, input: &[u8]) -> Option<Vec<u8>> {
    let mut value: Value = serde_json::from_slice(input).ok()?;
    let mut nodes = Vec::new();
    pointers(&value, String::new(), &mut nodes);
    for _ in 0..rng.random_range(1..=3) {
        let at = &nodes[rng.random_range(0..nodes.len())];
        let Some(node) = value.pointer_mut(at) else {
            continue;
        };
        match rng.random_range(0..5) {
            0 => *node = random_value(rng, 2),
            1 => match node {
                Value::Array(items) if !items.is_empty() => {
                    let i = rng.random_range(0..items.len());
                    items.remove(i);
                }
                Value::Object(map) if !map.is_empty() => {
                    let k = map.keys().nth(rng.random_range(0..map.len())).cloned();
                    k.map(|k| map.remove(&k));
                }
                _ => *node = Value::Null,
            },
            2 => match node {
                Value::Array(items) if !items.is_empty() => {
                    let i = rng.random_range(0..items.len());
                    let copy = items[i].clone();
                    items.insert(i, copy);
                }
                _ => *node = Value::Array(vec![node.clone(), node.clone()]),
            },
            3 => {
                if let Some(x) = node.as_f64() {
                    let scale = [-1.0, 0.0, 1e-300, 1e300, 2.0, 0.5, 1e6][rng.random_range(0..7)];
                    *node = serde_json::json!(x * scale);
                }
            }
            _ => {
                if let Some(x) = node.as_u64() {
                    let big = [0u64, 1, 2, u64::MAX, 1 << 32, 1 << 40, x.wrapping_add(1)]
                        [rng.random_range(0..7)];
                    *node = Value::from(big);
                }
            }
        }
    }
    serde_json::to_vec(&value).ok()
}

/// What one target's run measured.
struct Report {
    execs: u64,
    valid: u64,
    panics: u64,
    hangs: u64,
    slowest: Duration,
    seconds: f64,
}

fn fuzz(target: &Target, execs: u64, seed: u64) -> Report {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut corpus: Vec<Vec<u8>> = Vec::new();
    let mut report = Report {
        execs: 0,
        valid: 0,
        panics: 0,
        hangs: 0,
        slowest: Duration::ZERO,
        seconds: 0.0,
    };
    let start = Instant::now();
    for i in 0..execs {
        let input = if i < target.seeds.len() as u64 {
            target.seeds[i as usize].clone()
        } else {
            let pool = target.seeds.len() + corpus.len();
            let pick = |rng: &mut StdRng| {
                let k = rng.random_range(0..pool);
                target
                    .seeds
                    .get(k)
                    .unwrap_or_else(|| &corpus[k - target.seeds.len()])
            };
            let base = pick(&mut rng);
            let tree = target.json && rng.random_bool(0.5);
            match tree.then(|| mutate_json(&mut rng, base)).flatten() {
                Some(m) => m,
                None => {
                    let other = pick(&mut rng);
                    mutate_bytes(&mut rng, base, other)
                }
            }
        };
        let (outcome, took) = timed(target, &input);
        report.execs += 1;
        report.slowest = report.slowest.max(took);
        if took > HANG && (0..2).all(|_| timed(target, &input).1 > HANG) {
            report.hangs += 1;
            save(target.name, "hang", &input);
        }
        match outcome {
            Ok(true) => {
                report.valid += 1;
                if corpus.len() < CORPUS {
                    corpus.push(input);
                } else {
                    let k = rng.random_range(0..CORPUS);
                    corpus[k] = input;
                }
            }
            Ok(false) => {}
            Err(_) => {
                report.panics += 1;
                save(target.name, "panic", &input);
            }
        }
        if (i + 1) % 1_000_000 == 0 {
            eprintln!(
                "{}: {} M executions, {:.0} s",
                target.name,
                (i + 1) / 1_000_000,
                start.elapsed().as_secs_f64()
            );
        }
    }
    report.seconds = start.elapsed().as_secs_f64();
    report
}

/// One execution of `target` on `input`: whether it parsed (Err: it panicked), and how long.
fn timed(target: &Target, input: &[u8]) -> (std::thread::Result<bool>, Duration) {
    let t = Instant::now();
    IN_TARGET.set(true);
    let outcome = catch_unwind(AssertUnwindSafe(|| (target.run)(input)));
    IN_TARGET.set(false);
    (outcome, t.elapsed())
}

thread_local! {
    /// Whether a target runs: its panics are counted, the fuzzer's own are reported.
    static IN_TARGET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Keeps a failing input under `fuzz-failures/` for a regression test.
fn save(target: &str, what: &str, input: &[u8]) {
    let dir = std::path::Path::new("fuzz-failures");
    let _ = std::fs::create_dir_all(dir);
    let name = format!(
        "{target}-{what}-{:016x}",
        RngCore::next_u64(&mut rand::rng())
    );
    let _ = srnpb::write_atomic(&dir.join(name), input);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let execs: u64 = arg("--execs").map_or(100_000, |v| v.parse().expect("--execs: a count"));
    let seed: u64 = arg("--seed").map_or(0, |v| v.parse().expect("--seed: a number"));
    let which = arg("--target").unwrap_or_else(|| "all".into());
    let targets = [
        Target {
            name: "model",
            seeds: model_seeds(),
            json: true,
            run: run_model,
        },
        Target {
            name: "csv",
            seeds: csv_seeds(),
            json: false,
            run: run_csv,
        },
        Target {
            name: "path",
            seeds: path_seeds(),
            json: true,
            run: run_path,
        },
        Target {
            name: "bag",
            seeds: bag_seeds(),
            json: false,
            run: run_bag,
        },
    ];
    if let Some(i) = args.iter().position(|a| a == "--replay") {
        for target in targets.iter().filter(|t| which == t.name) {
            for file in &args[i + 1..] {
                let input = std::fs::read(file).expect("a saved input");
                let (outcome, took) = timed(target, &input);
                let result = outcome.map_or("panicked".into(), |ok| format!("parsed: {ok}"));
                println!("{file}: {result}, {:.3} ms", 1e3 * took.as_secs_f64());
            }
        }
        return;
    }
    // A target's panics are caught and counted; their default message would flood the terminal.
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !IN_TARGET.get() {
            report(info);
        }
    }));
    let mut failed = false;
    for target in targets.iter().filter(|t| which == "all" || which == t.name) {
        let r = fuzz(target, execs, seed);
        println!(
            "{}: {} executions in {:.1} s ({:.0}/s), {} parsed, {} panics, {} over 1 s, slowest {:.1} ms",
            target.name,
            r.execs,
            r.seconds,
            r.execs as f64 / r.seconds,
            r.valid,
            r.panics,
            r.hangs,
            1e3 * r.slowest.as_secs_f64()
        );
        failed |= r.panics > 0 || r.hangs > 0;
    }
    if failed {
        eprintln!("fuzz: failures saved under fuzz-failures/");
        std::process::exit(1);
    }
}
