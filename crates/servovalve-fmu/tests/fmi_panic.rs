//! A panic inside the FMU never crosses the C boundary: it becomes fmi2Fatal, with a log,
//! and the instance then refuses everything but fmi2FreeInstance.
//!
//! The panic comes from the test hook of crates/servovalve-fmu/src/exports.rs (debug builds, or the feature
//! `fmi-test-hooks`, with which tools/test.sh runs this file): the environment variable
//! SERVOVALVE_FMI_TEST_PANIC, read when an instance is created, names the function that
//! must panic. A build without the hook (the shipped one) must ignore the variable, which
//! the second test checks. Each test sets an environment variable; only one of the two
//! runs in a given build, so they never race.

mod common;

use common::importer::*;
use servovalve::variables::vr;

const HOOK: &str = "SERVOVALVE_FMI_TEST_PANIC";

/// Whether this build has the test hook (see crates/servovalve-fmu/src/exports.rs).
const HOOKED: bool = cfg!(any(debug_assertions, feature = "fmi-test-hooks"));

#[test]
#[cfg_attr(
    not(any(debug_assertions, feature = "fmi-test-hooks")),
    ignore = "needs the panic test hook: a debug build, or --features fmi-test-hooks (tools/test.sh runs it so)"
)]
// HOOKED is constant per build: run without the hook (--ignored), the test must fail.
#[allow(clippy::assertions_on_constants)]
fn a_panic_becomes_fmi2_fatal_and_only_free_is_accepted_after_it() {
    assert!(HOOKED);
    let fmu = Fmu::load();
    std::env::set_var(HOOK, "fmi2DoStep");
    let hooked = fmu.instantiate("hooked");
    std::env::remove_var(HOOK);
    let normal = fmu.instantiate("normal");
    hooked.initialize();
    normal.initialize();
    let status = hooked.do_step(0.0, 1e-4);
    assert_eq!(status, FATAL, "{}", hooked.all_messages());
    let fatal: Vec<_> = hooked
        .logs()
        .into_iter()
        .filter(|e| e.status == FATAL)
        .collect();
    assert_eq!(fatal.len(), 1, "{}", hooked.all_messages());
    assert!(
        fatal[0].message.contains("fmi2DoStep") && fatal[0].message.contains("panic"),
        "{:?}",
        fatal[0]
    );
    assert_eq!(fatal[0].category, "logStatusFatal");
    // Fatal: everything is refused, even what Error would allow.
    assert_eq!(hooked.get_real(&[vr::x_s]).0, ERROR);
    assert_eq!(hooked.reset(), ERROR);
    assert!(
        hooked.logged(&["fmi2Reset called in state Fatal"]),
        "{}",
        hooked.all_messages()
    );
    // The other instance, created without the variable, is unaffected.
    assert_eq!(normal.do_step(0.0, 1e-4), OK, "{}", normal.all_messages());
    drop(hooked); // fmi2FreeInstance in Fatal
}

#[test]
#[cfg_attr(
    any(debug_assertions, feature = "fmi-test-hooks"),
    ignore = "this build has the test hook"
)]
fn the_shipped_build_has_no_panic_hook() {
    let fmu = Fmu::load();
    std::env::set_var(HOOK, "fmi2DoStep");
    let inst = fmu.instantiate("unhooked");
    std::env::remove_var(HOOK);
    inst.initialize();
    assert_eq!(inst.do_step(0.0, 1e-4), OK, "{}", inst.all_messages());
}
