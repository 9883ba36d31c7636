//! Build script of the model crate: `modelDescription/modelDescription.xml`, the project's
//! source of truth for the servovalve's variables, becomes `$OUT_DIR/variables.rs` (the
//! variable table, value-reference constants, the typed `Parameters`, `Inputs` and
//! `Outputs`) through the shared generator `crates/md-codegen`. Nothing in `src/` repeats
//! a name, a unit or a default that the XML holds. (The FMI C declarations are the FMI
//! layer's: `crates/fmi2/build.rs`.)

fn main() {
    md_codegen::generate("modelDescription/modelDescription.xml");
}
