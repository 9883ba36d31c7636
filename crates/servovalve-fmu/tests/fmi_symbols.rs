//! The cdylib exports exactly the 44 FMI 2.0 functions (the 34 common and co-simulation
//! ones and the 10 of Model Exchange) and nothing else (read from its
//! dynamic symbol table with `nm -D --defined-only`, binutils).

mod common;

use std::collections::BTreeSet;
use std::process::Command;

use common::importer::{library_path, NAMES};
use fmi2::state_machine::{ME_TABLE, TABLE};

#[test]
fn exactly_the_44_fmi_functions_are_exported() {
    let lib = library_path();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&lib)
        .output()
        .unwrap_or_else(|e| panic!("cannot run nm (binutils) on {}: {e}; run `bash tools/setup.sh` once on this machine", lib.display()));
    assert!(
        out.status.success(),
        "nm failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let exported: BTreeSet<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().last().map(str::to_string))
        .collect();
    let table: BTreeSet<String> = TABLE
        .iter()
        .chain(ME_TABLE.iter())
        .map(|r| r.name.to_string())
        .collect();
    let importer: BTreeSet<String> = NAMES.iter().map(|n| n.to_string()).collect();
    assert_eq!(table.len(), 44);
    assert_eq!(
        table, importer,
        "the importer's list and the state table differ"
    );
    assert_eq!(exported, table, "exported symbols of {}", lib.display());
}
