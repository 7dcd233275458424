//! The shared writer (`Output`, `write_atomic`): what it does to regular files, symlinks,
//! devices, FIFOs and the temp files of killed runs.

use std::io::Write;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;

use srnpb_core::{Output, write_atomic};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_replaced_file_keeps_its_permissions_and_no_temp_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.json");
    write_atomic(&p, b"old").unwrap();
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o600)).unwrap();
    write_atomic(&p, b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600);
    assert_eq!(names(dir.path()), ["m.json"]);
}

#[test]
fn a_symlink_is_written_through_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.json");
    let link = dir.path().join("link.json");
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink("real.json", &link).unwrap();
    write_atomic(&link, b"new").unwrap();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
    // A dangling link creates its target.
    let dangling = dir.path().join("dangling.json");
    std::os::unix::fs::symlink("made.json", &dangling).unwrap();
    write_atomic(&dangling, b"made").unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("made.json")).unwrap(),
        "made"
    );
    assert_eq!(
        names(dir.path()),
        ["dangling.json", "link.json", "made.json", "real.json"]
    );
}

#[test]
fn a_planted_link_at_the_old_temp_name_is_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::write(&victim, "precious").unwrap();
    let planted = dir
        .path()
        .join(format!(".m.json.tmp{}", std::process::id()));
    std::os::unix::fs::symlink(&victim, &planted).unwrap();
    write_atomic(&dir.path().join("m.json"), b"model").unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("m.json")).unwrap(),
        "model"
    );
    // Only regular files are cleaned up; the planted link stays as it was.
    assert!(std::fs::symlink_metadata(&planted).is_ok());
}

#[test]
fn devices_and_fifos_are_streamed_not_replaced() {
    write_atomic(Path::new("/dev/null"), b"gone").unwrap();
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    write_atomic(&fifo, b"through the pipe").unwrap();
    assert_eq!(reader.join().unwrap(), "through the pipe");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(names(dir.path()), ["pipe"]);
    let e = write_atomic(dir.path(), b"x").unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
}

#[test]
fn stale_temp_files_of_dead_runs_are_removed_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // pid 4194304 is above Linux's pid_max, so that process cannot exist.
    let dead = ".m.json.4194304.0123456789abcdef.srnpb-tmp";
    let legacy = ".m.json.tmp4194304";
    let live = format!(".m.json.{}.0123456789abcdef.srnpb-tmp", std::process::id());
    let other = ".n.json.4194304.0123456789abcdef.srnpb-tmp";
    for f in [dead, legacy, live.as_str(), other, ".m.json.notours"] {
        std::fs::write(d.join(f), "partial").unwrap();
    }
    write_atomic(&d.join("m.json"), b"model").unwrap();
    let mut want = vec![
        ".m.json.notours".to_string(),
        live,
        other.to_string(),
        "m.json".to_string(),
    ];
    want.sort();
    assert_eq!(names(d), want);
}

#[test]
fn an_uncommitted_output_leaves_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.csv");
    write_atomic(&p, b"old").unwrap();
    {
        let mut out = Output::create(&p).unwrap();
        assert!(out.is_atomic());
        out.write_all(b"half").unwrap();
    }
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
    assert_eq!(names(dir.path()), ["a.csv"]);
    assert!(!Output::create(Path::new("-")).unwrap().is_atomic());
}
