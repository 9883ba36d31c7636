//! Build script of the cylinder model: `modelDescription/modelDescription.xml` becomes
//! `$OUT_DIR/variables.rs` (variable table, `vr::*`, `Parameters`, `Inputs`, `Outputs`)
//! through the shared generator `crates/md-codegen`.

fn main() {
    md_codegen::generate("modelDescription/modelDescription.xml");
}
