//! Issue 18, F5: the temporary files and folders of the atomic writes are created anew
//! (`create_new`, a fresh folder) under a random name, so a symbolic link planted at the
//! name the writer used to take (`.<name>.tmp-<pid>`) is never followed, and two writes of
//! the same target in one process do not share a temporary file.

use std::fs;
use std::io::Write;
use std::path::PathBuf;

use servovalve_data::files::{self, AtomicFile, StagedDir};

fn scratch(tag: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("servovalve-data-temp-{}-{tag}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_at_the_old_temporary_name_is_not_followed() {
    let dir = scratch("link");
    let victim = dir.join("victim.txt");
    fs::write(&victim, "precious\n").unwrap();
    let target = dir.join("out.csv");
    // The name the writer took before the fix: predictable from the process id.
    let planted = dir.join(format!(".out.csv.tmp-{}", std::process::id()));
    std::os::unix::fs::symlink(&victim, &planted).unwrap();
    files::write_atomic(&target, b"new content\n").unwrap();
    assert_eq!(fs::read_to_string(&victim).unwrap(), "precious\n");
    assert_eq!(fs::read_to_string(&target).unwrap(), "new content\n");
    // The planted link is someone else's: left where it was, still a link.
    assert!(fs::symlink_metadata(&planted)
        .unwrap()
        .file_type()
        .is_symlink());
    // Nothing else of ours is left beside the target.
    let mut names: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let planted_name = planted.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(
        names,
        vec![
            planted_name,
            "out.csv".to_string(),
            "victim.txt".to_string()
        ]
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_at_the_old_staging_name_is_not_used_or_removed() {
    let dir = scratch("stage");
    let elsewhere = dir.join("elsewhere");
    fs::create_dir(&elsewhere).unwrap();
    fs::write(elsewhere.join("keep.txt"), "keep\n").unwrap();
    let planted = dir.join(format!(".report.tmp-{}", std::process::id()));
    std::os::unix::fs::symlink(&elsewhere, &planted).unwrap();
    let stage = StagedDir::create(&dir.join("report")).unwrap();
    assert_ne!(stage.path(), planted.as_path());
    fs::write(stage.path().join("report.md"), "# report\n").unwrap();
    stage.commit(&|_| false).unwrap();
    assert_eq!(
        fs::read_to_string(dir.join("report/report.md")).unwrap(),
        "# report\n"
    );
    // The folder the link pointed to is untouched and holds only its own file.
    let inside: Vec<_> = fs::read_dir(&elsewhere).unwrap().collect();
    assert_eq!(inside.len(), 1);
    assert_eq!(
        fs::read_to_string(elsewhere.join("keep.txt")).unwrap(),
        "keep\n"
    );
    assert!(fs::symlink_metadata(&planted)
        .unwrap()
        .file_type()
        .is_symlink());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn two_writes_of_one_target_have_their_own_temporary_files() {
    let dir = scratch("two");
    let target = dir.join("out.json");
    let mut a = AtomicFile::create(&target).unwrap();
    let mut b = AtomicFile::create(&target).unwrap();
    a.writer().write_all(b"first\n").unwrap();
    b.writer().write_all(b"second\n").unwrap();
    assert!(!a.commit().unwrap(), "no file was there before");
    assert_eq!(fs::read_to_string(&target).unwrap(), "first\n");
    assert!(b.commit().unwrap(), "the first write's file is replaced");
    assert_eq!(fs::read_to_string(&target).unwrap(), "second\n");
    let left = fs::read_dir(&dir).unwrap().count();
    assert_eq!(left, 1, "only the target is left");
    fs::remove_dir_all(&dir).unwrap();
}
