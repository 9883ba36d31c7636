//! A panic inside the FMU never crosses the C boundary: it becomes fmi2Fatal, with a log,
//! and the instance then refuses everything but fmi2FreeInstance.
//!
//! The panic comes from the debug-build test hook of src/fmi/exports.rs: the environment
//! variable SERVOVALVE_FMI_TEST_PANIC, read when an instance is created, names the function
//! that must panic. Release builds do not contain the hook, which the release variant of
//! this test checks. This file holds one test only: it sets an environment variable, which
//! must not race with other threads.

mod common;

use common::importer::*;
use servovalve::variables::vr;

const HOOK: &str = "SERVOVALVE_FMI_TEST_PANIC";

#[test]
fn a_panic_becomes_fmi2_fatal_and_only_free_is_accepted_after_it() {
    let fmu = Fmu::load();
    std::env::set_var(HOOK, "fmi2DoStep");
    let hooked = fmu.instantiate("hooked");
    std::env::remove_var(HOOK);
    let normal = fmu.instantiate("normal");
    hooked.initialize();
    normal.initialize();
    let status = hooked.do_step(0.0, 1e-4);
    if cfg!(debug_assertions) {
        assert_eq!(status, FATAL, "{}", hooked.all_messages());
        let fatal: Vec<_> = hooked.logs().into_iter().filter(|e| e.status == FATAL).collect();
        assert_eq!(fatal.len(), 1, "{}", hooked.all_messages());
        assert!(fatal[0].message.contains("fmi2DoStep") && fatal[0].message.contains("panic"), "{:?}", fatal[0]);
        assert_eq!(fatal[0].category, "logStatusFatal");
        // Fatal: everything is refused, even what Error would allow.
        assert_eq!(hooked.get_real(&[vr::x_s]).0, ERROR);
        assert_eq!(hooked.reset(), ERROR);
        assert!(hooked.logged(&["fmi2Reset called in state Fatal"]), "{}", hooked.all_messages());
    } else {
        assert_eq!(status, OK, "release builds have no panic hook");
    }
    // The other instance, created without the variable, is unaffected.
    assert_eq!(normal.do_step(0.0, 1e-4), OK, "{}", normal.all_messages());
    drop(hooked); // fmi2FreeInstance in Fatal
}
