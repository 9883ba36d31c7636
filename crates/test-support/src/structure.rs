//! The ModelStructure of a modelDescription.xml as the tests read it: each `<Outputs>`
//! entry's index and its declared dependencies (1-based variable indices), read from the
//! XML text itself, not through the code generator the tests check.

use std::collections::BTreeMap;

/// Each output's index and its declared dependencies, from the `<Outputs>` block of `xml`.
///
/// # Panics
/// If the XML has no `<Outputs>` block or an entry without an index or a dependencies
/// attribute (the project's XMLs list them all).
pub fn output_dependencies(xml: &str) -> BTreeMap<usize, Vec<usize>> {
    let block = &xml[xml.find("<Outputs>").expect("an <Outputs> block")
        ..xml.find("</Outputs>").expect("an </Outputs> end")];
    block
        .split("<Unknown index=\"")
        .skip(1)
        .map(|s| {
            let index = s[..s.find('"').unwrap()].parse().expect("an index");
            let d = s
                .split("dependencies=\"")
                .nth(1)
                .expect("a dependencies attribute");
            let deps = d[..d.find('"').unwrap()]
                .split_whitespace()
                .map(|n| n.parse().expect("a variable index"))
                .collect();
            (index, deps)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_read_with_empty_and_listed_dependencies() {
        let xml = r#"<ModelStructure><Outputs>
      <Unknown index="7" dependencies="3 4"/>
      <Unknown index="11" dependencies=""/>
    </Outputs><InitialUnknowns><Unknown index="7" dependencies="1"/></InitialUnknowns>"#;
        let d = output_dependencies(xml);
        assert_eq!(d.len(), 2);
        assert_eq!(d[&7], vec![3, 4]);
        assert!(d[&11].is_empty());
    }
}
