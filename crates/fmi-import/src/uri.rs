//! The `fmuResourceLocation` an importer passes: the `file:` URI of the unzipped FMU's
//! `resources` folder, as RFC 8089 writes it: `file:///home/u/x%20y/resources` on Linux,
//! `file:///C:/Users/u/x%20y/resources` on Windows (the drive letter after a third slash,
//! forward slashes).

use std::path::Path;

/// The `file:` URI of the absolute path `path` (made absolute against the current folder
/// if it is not). Bytes other than unreserved characters, `/` and the drive's `:` are
/// percent-encoded.
pub fn file_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    file_uri_of(&absolute.to_string_lossy(), cfg!(windows))
}

/// The URI of a path written as the platform writes it (`windows`: `C:\a\b`, with `\` as
/// the separator).
pub fn file_uri_of(path: &str, windows: bool) -> String {
    let path = if windows {
        format!("/{}", path.replace('\\', "/"))
    } else {
        path.to_string()
    };
    let mut uri = String::from("file://");
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~:".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_uri_has_three_slashes_and_escapes() {
        assert_eq!(
            file_uri_of("/tmp/x y/résources", false),
            "file:///tmp/x%20y/r%C3%A9sources"
        );
        assert_eq!(
            file_uri_of(r"C:\Users\x y\resources", true),
            "file:///C:/Users/x%20y/resources"
        );
    }
}
