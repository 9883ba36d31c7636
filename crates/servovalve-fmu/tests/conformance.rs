//! The project's FMI 2.0 conformance suite (`fmi_import::conformance`: GUID, clamping,
//! non-finite refusal, log categories, states continued bit for bit in another instance,
//! seeded random legal call sequences whose every saved state round-trips, issue 18's
//! F1) run against the servovalve FMU's own cdylib.

use fmi_import::conformance::Subject;

const SUBJECT: Subject = Subject {
    library: "servovalve_fmu",
    model_description: servovalve::variables::MODEL_DESCRIPTION_XML,
    drive: ("u_cmd", 4.0),
    step: 1e-4,
    // A largest internal step of 1e-12 s: a 1 ms step needs 1e9 internal steps, more than
    // the work bound allows, so it is discarded before it starts.
    discard: Some((&[("h_max", 1e-12)], 1e-3)),
};

fmi_import::conformance_tests!(SUBJECT);
