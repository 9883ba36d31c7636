//! The project's FMI 2.0 conformance suite (`fmi_import::conformance`: GUID, clamping,
//! non-finite refusal, log categories, states continued bit for bit in another instance,
//! seeded random legal call sequences whose every saved state round-trips, issue 18's
//! F1) run against the position controller FMU's own cdylib.

use fmi_import::conformance::Subject;

const SUBJECT: Subject = Subject {
    library: "controller_fmu",
    model_description: position_controller::variables::MODEL_DESCRIPTION_XML,
    drive: ("x_p", 0.1),
    step: 1e-4,
    // Its step is exact (no solver, no work bound): no legal call sequence of ordinary
    // lengths is discarded.
    discard: None,
};

fmi_import::conformance_tests!(SUBJECT);
