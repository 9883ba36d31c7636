//! The project's own FMI 2.0 declarations (`crates/fmi2/src/fmi2.h`) against the standard's
//! headers as shipped with fmpy (in the project's venv), checked by the C compiler
//! (`cc -std=c11 -fsyntax-only -Werror`), so that an incompatible typedef is a compile
//! error. Two translation units:
//!
//! 1. everything of ours renamed `ours_*`, then the standard's header: the basic types
//!    must be compatible, the enumerations have the same size and values;
//! 2. the standard's header first (its enumerations are the ones in scope), then ours with
//!    its enumerations skipped (`SERVOVALVE_FMI2_SKIP_ENUMS`) and only the struct and the
//!    34 function typedefs renamed: the basic types and callback typedefs are redeclared
//!    (C11 allows an identical redeclaration and makes any other one an error), each
//!    `ours_fmi2XxxTYPE` must be compatible with a pointer to the standard's function
//!    type, and the callback structure must have the same layout and member types.
//!
//! The test fails if fmpy's headers cannot be found: the test environment always has them.

use std::path::{Path, PathBuf};

use test_support::headers as header_common;

use fmi2::state_machine::{Row, ME_TABLE, TABLE};

/// Every function of our table: the 34 common and co-simulation ones and the 10 of Model
/// Exchange.
fn rows() -> impl Iterator<Item = &'static Row> {
    TABLE.iter().chain(ME_TABLE.iter())
}
use header_common::our_enums;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fmpy_headers() -> PathBuf {
    header_common::fmpy_headers(&manifest(), "fmi2FunctionTypes.h")
}

fn our_header() -> PathBuf {
    manifest().join("src").join("fmi2.h")
}

fn our_identifiers(text: &str) -> Vec<String> {
    header_common::our_identifiers(text, "fmi2")
}

fn compile(name: &str, source: &str, include: &Path) -> Result<(), String> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    header_common::compile(&dir, name, source, include)
}

const BASIC: [&str; 10] = [
    "fmi2Component",
    "fmi2ComponentEnvironment",
    "fmi2FMUstate",
    "fmi2ValueReference",
    "fmi2Real",
    "fmi2Integer",
    "fmi2Boolean",
    "fmi2Char",
    "fmi2String",
    "fmi2Byte",
];
const CALLBACK_MEMBERS: [&str; 5] = [
    "logger",
    "allocateMemory",
    "freeMemory",
    "stepFinished",
    "componentEnvironment",
];

/// Unit 1: basic types and enumerations.
fn unit_basic_and_enums(ours: &str) -> String {
    let text = std::fs::read_to_string(our_header()).unwrap();
    let ids = our_identifiers(&text);
    let mut s = String::from("#include <stddef.h>\n");
    for id in &ids {
        s += &format!("#define {id} ours_{id}\n");
    }
    s += &format!("#include \"{ours}\"\n");
    for id in &ids {
        s += &format!("#undef {id}\n");
    }
    s += "#include \"fmi2FunctionTypes.h\"\n";
    for t in BASIC {
        s += &format!("_Static_assert(__builtin_types_compatible_p(ours_{t}, {t}), \"{t}\");\n");
    }
    let enums = our_enums(&text);
    assert_eq!(enums.len(), 3, "fmi2Status, fmi2Type, fmi2StatusKind");
    for (ty, members) in enums {
        s += &format!("_Static_assert(sizeof(ours_{ty}) == sizeof({ty}), \"size of {ty}\");\n");
        for m in members {
            s += &format!("_Static_assert((long)ours_{m} == (long){m}, \"{m}\");\n");
        }
    }
    s
}

/// The standard's header, then ours with `skip` guards defined and `renamed` renamed.
fn after_standard(ours: &str, skip: &[&str], renamed: &[String]) -> String {
    let mut s = String::from("#include <stddef.h>\n#include \"fmi2FunctionTypes.h\"\n");
    for g in skip {
        s += &format!("#define {g}\n");
    }
    for t in renamed {
        s += &format!("#define {t} ours_{t}\n");
    }
    s += &format!("#include \"{ours}\"\n");
    for t in renamed {
        s += &format!("#undef {t}\n");
    }
    s
}

/// Unit 2: the callback structure (our enumerations skipped, the structure and the
/// function typedefs renamed; the latter are compared in unit 3).
fn unit_callbacks(ours: &str) -> String {
    let mut renamed: Vec<String> = rows().map(|r| format!("{}TYPE", r.name)).collect();
    renamed.push("fmi2CallbackFunctions".into());
    renamed.push("fmi2EventInfo".into());
    let mut s = after_standard(ours, &["SERVOVALVE_FMI2_SKIP_ENUMS"], &renamed);
    s += "_Static_assert(sizeof(ours_fmi2CallbackFunctions) == sizeof(fmi2CallbackFunctions), \"size of fmi2CallbackFunctions\");\n";
    for m in CALLBACK_MEMBERS {
        s += &format!("_Static_assert(offsetof(ours_fmi2CallbackFunctions, {m}) == offsetof(fmi2CallbackFunctions, {m}), \"offset of {m}\");\n");
        s += &format!("_Static_assert(__builtin_types_compatible_p(__typeof__(((ours_fmi2CallbackFunctions *)0)->{m}), __typeof__(((fmi2CallbackFunctions *)0)->{m})), \"type of {m}\");\n");
    }
    s += "_Static_assert(sizeof(ours_fmi2EventInfo) == sizeof(fmi2EventInfo), \"size of fmi2EventInfo\");\n";
    for m in EVENT_INFO_MEMBERS {
        s += &format!("_Static_assert(offsetof(ours_fmi2EventInfo, {m}) == offsetof(fmi2EventInfo, {m}), \"offset of {m}\");\n");
        s += &format!("_Static_assert(__builtin_types_compatible_p(__typeof__(((ours_fmi2EventInfo *)0)->{m}), __typeof__(((fmi2EventInfo *)0)->{m})), \"type of {m}\");\n");
    }
    s
}

const EVENT_INFO_MEMBERS: [&str; 6] = [
    "newDiscreteStatesNeeded",
    "terminateSimulation",
    "nominalsOfContinuousStatesChanged",
    "valuesOfContinuousStatesChanged",
    "nextEventTimeDefined",
    "nextEventTime",
];

/// Unit 3: the 34 function typedefs (our enumerations and structure skipped, the typedefs
/// renamed), `wrong` appended.
fn unit_functions(ours: &str, wrong: &str) -> String {
    let types: Vec<String> = rows().map(|r| format!("{}TYPE", r.name)).collect();
    let mut s = after_standard(
        ours,
        &[
            "SERVOVALVE_FMI2_SKIP_ENUMS",
            "SERVOVALVE_FMI2_SKIP_CALLBACK_STRUCT",
        ],
        &types,
    );
    for t in &types {
        s += &format!("_Static_assert(__builtin_types_compatible_p(ours_{t}, {t} *) || __builtin_types_compatible_p(ours_{t}, {t}), \"{t}\");\n");
    }
    s + wrong
}

#[test]
fn our_header_is_compatible_with_the_standard_headers_of_fmpy() {
    let include = fmpy_headers();
    let ours = our_header().display().to_string();
    compile(
        "fmi2_compat_basic.c",
        &unit_basic_and_enums(&ours),
        &include,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    compile("fmi2_compat_callbacks.c", &unit_callbacks(&ours), &include)
        .unwrap_or_else(|e| panic!("{e}"));
    compile(
        "fmi2_compat_functions.c",
        &unit_functions(&ours, ""),
        &include,
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_check_catches_an_incompatible_typedef() {
    let include = fmpy_headers();
    let ours = our_header().display().to_string();
    // fmi2DoStep with its Boolean argument declared as Real: must not compile.
    let wrong = "typedef fmi2Status (*bad_DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Real);\n\
                 _Static_assert(__builtin_types_compatible_p(bad_DoStep, fmi2DoStepTYPE *), \"bad\");\n";
    let err = compile(
        "fmi2_compat_negative.c",
        &unit_functions(&ours, wrong),
        &include,
    )
    .expect_err("an incompatible typedef compiled");
    assert!(err.contains("bad"), "{err}");
    // And one identifier list sanity check: every function typedef is found in our header.
    let text = std::fs::read_to_string(our_header()).unwrap();
    let ids = our_identifiers(&text);
    for r in rows() {
        assert!(
            ids.contains(&format!("{}TYPE", r.name)),
            "{}TYPE missing from fmi2.h",
            r.name
        );
    }
}
