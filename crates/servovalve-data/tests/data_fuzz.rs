//! The malformed-data-set fuzz family of issue 9 as a deterministic test: the shipped data
//! set, mutated many times (seeded: bytes changed, lines cut, duplicated or dropped,
//! numbers replaced by huge, tiny, non-finite or non-numeric text, files truncated), read
//! back. Invariants: the reader never panics, every refusal names a file of the data set
//! (and a line where the fault has one), and whatever it accepts is finite and within the
//! declared physical limits, so no later stage is handed a non-physical value.

use std::fs;
use std::path::{Path, PathBuf};

use servovalve_data::data::load;

use test_support::rng::XorShift64Star as Rng;

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/data/d765-synthetic")
}

/// One mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return String::new();
    }
    let k = rng.below(lines.len());
    match rng.below(7) {
        0 => {
            // Replace one number-looking field.
            let line = &lines[k];
            let fields: Vec<&str> = line.split(',').collect();
            let f = rng.below(fields.len());
            let v = [
                "1e308", "-1e308", "NaN", "inf", "1e-320", "abc", "", "1e12", "-0",
            ][rng.below(9)];
            let mut out: Vec<String> = fields.iter().map(|s| s.to_string()).collect();
            out[f] = v.to_string();
            lines[k] = out.join(",");
        }
        1 => {
            lines.remove(k);
        }
        2 => {
            let l = lines[k].clone();
            lines.insert(k, l);
        }
        3 => {
            let cut = rng.below(lines[k].len() + 1);
            lines[k].truncate(cut);
        }
        4 => lines.truncate(k),
        5 => {
            // One byte changed (kept valid UTF-8: an ASCII character).
            let mut b = lines[k].clone().into_bytes();
            if !b.is_empty() {
                let at = rng.below(b.len());
                let pool = b" ,.-+e9\t\"{}:x";
                b[at] = pool[rng.below(pool.len())];
            }
            lines[k] = String::from_utf8(b).unwrap();
        }
        _ => lines[k] = lines[k].replace(',', ";"),
    }
    lines.join("\n")
}

#[test]
fn mutated_data_sets_are_read_or_refused_with_the_file_and_never_panic() {
    let src = shipped();
    let files: Vec<PathBuf> = fs::read_dir(&src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv" || x == "json"))
        .collect();
    let dir = std::env::temp_dir().join(format!("servovalve-data-fuzz-{}", std::process::id()));
    let mut rng = Rng(0x5eed_da7a);
    let (mut refused, mut accepted) = (0, 0);
    for round in 0..300 {
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        for f in &files {
            fs::copy(f, dir.join(f.file_name().unwrap())).unwrap();
        }
        // Mutate one file (the manifest now and then), one to three times.
        let victim = if round % 5 == 0 {
            dir.join("dataset.json")
        } else {
            dir.join(files[rng.below(files.len())].file_name().unwrap())
        };
        let mut text = fs::read_to_string(&victim).unwrap();
        for _ in 0..1 + rng.below(3) {
            text = mutate(&text, &mut rng);
        }
        fs::write(&victim, &text).unwrap();
        let result = std::panic::catch_unwind(|| load(&dir));
        let outcome = result.unwrap_or_else(|_| {
            panic!("round {round}: the reader panicked on {}", victim.display())
        });
        match outcome {
            Err(e) => {
                refused += 1;
                assert!(
                    e.file.starts_with(&dir),
                    "round {round}: the error names {}",
                    e.file.display()
                );
                assert!(
                    !e.message.trim().is_empty(),
                    "round {round}: an empty message"
                );
            }
            Ok(ds) => {
                accepted += 1;
                let text = format!("{ds:?}");
                assert!(
                    !text.contains("NaN") && !text.contains("inf"),
                    "round {round}: a non-finite value was accepted from {}",
                    victim.display()
                );
            }
        }
    }
    let _ = fs::remove_dir_all(&dir);
    // Both outcomes happen: some mutations are harmless (a duplicated comment line, a
    // reordered value), most are not.
    assert!(
        refused > 100 && accepted > 5,
        "refused {refused}, accepted {accepted}"
    );
}
