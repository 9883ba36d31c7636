//! Issue 18, F8: a regular file was said to be "not a regular file" (a folder output over
//! a file), and control characters of a path were echoed raw into messages.

use std::fs;
use std::path::Path;

use servovalve_data::files::{self, StagedDir};

#[test]
fn a_folder_output_over_a_regular_file_names_it_a_regular_file() {
    let dir = std::env::temp_dir().join(format!("servovalve-data-msg-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("report");
    fs::write(&file, "x").unwrap();
    let e = StagedDir::create(&file).err().expect("refused").to_string();
    assert!(
        e.contains("cannot write a folder there: it is a regular file"),
        "{e}"
    );
    assert!(!e.contains("not a regular file"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn control_characters_of_a_path_are_escaped() {
    let p = Path::new("/tmp/a\nb\u{1b}[2J\tc.csv");
    assert_eq!(files::shown_path(p), "/tmp/a\\nb\\u{1b}[2J\\tc.csv");
    assert_eq!(files::file_name(p), "a\\nb\\u{1b}[2J\\tc.csv");
    let e = files::read_text(p, 10).unwrap_err().to_string();
    assert!(!e.contains('\n') && !e.contains('\u{1b}'), "{e:?}");
    assert!(
        e.starts_with("/tmp/a\\nb\\u{1b}[2J\\tc.csv: cannot read"),
        "{e}"
    );
}
