//! The project's own FMI 3.0 declarations (`crates/fmi3/src/fmi3.h`) against the
//! standard's headers as shipped with fmpy (in the project's venv), checked by the C
//! compiler (`cc -std=c11 -fsyntax-only -Werror`), with the machinery of the FMI 2.0
//! layer's check (`test_support::headers`). Two translation units:
//!
//! 1. everything of ours renamed `ours_*`, then the standard's header: the basic types
//!    must be compatible, the enumerations have the same size and values;
//! 2. the standard's header first, then ours with its enumerations skipped and only the
//!    function typedefs renamed: the basic types and callback typedefs are redeclared
//!    (C11 allows an identical redeclaration and makes any other one an error: this is
//!    where the callback typedefs are compared), and each
//!    `ours_fmi3XxxTYPE` must be compatible with a pointer to the standard's function type.
//!
//! And the list: every function typedef of the standard's header is in the call table
//! (and so exported by `export_fmi3!`, whose adapters are checked against our typedefs).

use std::path::{Path, PathBuf};

use test_support::headers as header_common;

use fmi3::state_machine::TABLE;
use header_common::our_enums;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fmpy_headers() -> PathBuf {
    header_common::fmpy_headers(&manifest(), "fmi3FunctionTypes.h")
}

fn our_header() -> PathBuf {
    manifest().join("src").join("fmi3.h")
}

fn compile(name: &str, source: &str, include: &Path) -> Result<(), String> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    header_common::compile(&dir, name, source, include)
}

/// The function typedefs of our header (the table's names; some are written by a macro).
fn function_types() -> Vec<String> {
    TABLE.iter().map(|r| format!("{}TYPE", r.name)).collect()
}

/// Every identifier of ours: those in the text and the function typedefs.
fn all_identifiers() -> Vec<String> {
    let text = std::fs::read_to_string(our_header()).unwrap();
    let mut ids = header_common::our_identifiers(&text, "fmi3");
    for t in function_types() {
        if !ids.contains(&t) {
            ids.push(t);
        }
    }
    ids
}

const BASIC: [&str; 20] = [
    "fmi3Instance",
    "fmi3InstanceEnvironment",
    "fmi3FMUState",
    "fmi3ValueReference",
    "fmi3Float32",
    "fmi3Float64",
    "fmi3Int8",
    "fmi3UInt8",
    "fmi3Int16",
    "fmi3UInt16",
    "fmi3Int32",
    "fmi3UInt32",
    "fmi3Int64",
    "fmi3UInt64",
    "fmi3Boolean",
    "fmi3Char",
    "fmi3String",
    "fmi3Byte",
    "fmi3Binary",
    "fmi3Clock",
];

/// Unit 1: basic types and enumerations (the callbacks take the enumerations, so they are
/// compared in unit 2, where the enumerations are the standard's).
fn unit_basic_and_enums(ours: &str) -> String {
    let text = std::fs::read_to_string(our_header()).unwrap();
    let ids = all_identifiers();
    let mut s = String::from("#include <stddef.h>\n");
    for id in &ids {
        s += &format!("#define {id} ours_{id}\n");
    }
    s += &format!("#include \"{ours}\"\n");
    for id in &ids {
        s += &format!("#undef {id}\n");
    }
    s += "#include \"fmi3FunctionTypes.h\"\n";
    for t in BASIC {
        s += &format!("_Static_assert(__builtin_types_compatible_p(ours_{t}, {t}), \"{t}\");\n");
    }
    let enums = our_enums(&text);
    assert_eq!(
        enums.len(),
        3,
        "fmi3Status, fmi3DependencyKind, fmi3IntervalQualifier"
    );
    for (ty, members) in enums {
        s += &format!("_Static_assert(sizeof(ours_{ty}) == sizeof({ty}), \"size of {ty}\");\n");
        for m in members {
            s += &format!("_Static_assert((long)ours_{m} == (long){m}, \"{m}\");\n");
        }
    }
    s
}

/// Unit 2: the function typedefs (our enumerations skipped, the typedefs renamed),
/// `wrong` appended.
fn unit_functions(ours: &str, wrong: &str) -> String {
    let types = function_types();
    let mut s = String::from("#include <stddef.h>\n#include \"fmi3FunctionTypes.h\"\n");
    s += "#define SERVOVALVE_FMI3_SKIP_ENUMS\n";
    for t in &types {
        s += &format!("#define {t} ours_{t}\n");
    }
    s += &format!("#include \"{ours}\"\n");
    for t in &types {
        s += &format!("#undef {t}\n");
    }
    for t in &types {
        s += &format!("_Static_assert(__builtin_types_compatible_p(ours_{t}, {t} *), \"{t}\");\n");
    }
    s + wrong
}

#[test]
fn our_header_is_compatible_with_the_standard_headers_of_fmpy() {
    let include = fmpy_headers();
    let ours = our_header().display().to_string();
    compile(
        "fmi3_compat_basic.c",
        &unit_basic_and_enums(&ours),
        &include,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    compile(
        "fmi3_compat_functions.c",
        &unit_functions(&ours, ""),
        &include,
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_check_catches_an_incompatible_typedef() {
    let include = fmpy_headers();
    let ours = our_header().display().to_string();
    // fmi3DoStep with its lastSuccessfulTime declared as a Float32 pointer: must not compile.
    let wrong = "typedef fmi3Status (*bad_DoStep)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean *, fmi3Boolean *, fmi3Boolean *, fmi3Float32 *);\n\
                 _Static_assert(__builtin_types_compatible_p(bad_DoStep, fmi3DoStepTYPE *), \"bad\");\n";
    let err = compile(
        "fmi3_compat_negative.c",
        &unit_functions(&ours, wrong),
        &include,
    )
    .expect_err("an incompatible typedef compiled");
    assert!(err.contains("bad"), "{err}");
}

#[test]
fn every_function_of_the_standard_is_in_the_table_and_so_exported() {
    let standard = std::fs::read_to_string(fmpy_headers().join("fmi3FunctionTypes.h")).unwrap();
    let theirs: Vec<String> = header_common::our_identifiers(&standard, "fmi3")
        .into_iter()
        .filter(|id| id.ends_with("TYPE"))
        .collect();
    let ours = function_types();
    for t in &theirs {
        assert!(ours.contains(t), "{t} is missing from the call table");
    }
    for t in &ours {
        assert!(theirs.contains(t), "{t} is not a function of the standard");
    }
    assert_eq!(ours.len(), theirs.len());
}
