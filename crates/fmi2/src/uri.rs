//! The `fmuResourceLocation` argument of `fmi2Instantiate`: a URI of the FMU's unzipped
//! `resources` folder. Importers write it in several forms (RFC 8089 and older habits):
//! `file:/path`, `file:///path`, `file://localhost/path` and `file:////path` (fmpy on some
//! versions), with `%XX` escapes for reserved characters and non-ASCII bytes. All give the
//! same local path. The model itself needs no resources; the path is kept for diagnosis and
//! logged at instantiation.

use std::path::PathBuf;

/// `s` with its control characters escaped (`\n`, `\u{1b}`), for the log: a location or
/// a decoded path (`%0A`) must not break a log line or drive a terminal.
pub fn escape_controls(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// The local path of a `file:` URI, percent-decoded.
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let scheme_end = uri
        .find(':')
        .ok_or_else(|| format!("resource location \"{uri}\" is not a URI (no scheme)"))?;
    if !uri[..scheme_end].eq_ignore_ascii_case("file") {
        return Err(format!(
            "resource location \"{uri}\": only file: URIs are supported, not {}:",
            &uri[..scheme_end]
        ));
    }
    let rest = &uri[scheme_end + 1..];
    let path = if let Some(after) = rest.strip_prefix("//") {
        // An authority follows: empty (file:///p), localhost, or (file:////p) a 4th slash.
        if after.starts_with('/') {
            after
        } else {
            let slash = after.find('/').unwrap_or(after.len());
            let host = &after[..slash];
            if !host.eq_ignore_ascii_case("localhost") {
                return Err(format!(
                    "resource location \"{uri}\": remote host \"{host}\" is not supported"
                ));
            }
            &after[slash..]
        }
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "resource location \"{uri}\": the path must be absolute"
        ));
    }
    // Collapse the leading slashes of file:////p to one.
    let path = format!("/{}", path.trim_start_matches('/'));
    let decoded = percent_decode(&path).map_err(|e| format!("resource location \"{uri}\": {e}"))?;
    #[cfg(windows)]
    let decoded = {
        // file:///C:/dir -> C:/dir
        let b = decoded.as_bytes();
        if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
            decoded[1..].to_string()
        } else {
            decoded
        }
    };
    Ok(PathBuf::from(decoded))
}

/// Decodes `%XX` escapes; the result must be UTF-8.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            // Two hex digits exactly (from_str_radix alone would take "+1").
            let hex = bytes
                .get(i + 1..i + 3)
                .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
                .and_then(|h| std::str::from_utf8(h).ok());
            let value = hex.and_then(|h| u8::from_str_radix(h, 16).ok());
            match value {
                Some(v) => out.push(v),
                None => return Err(format!("bad percent escape at byte {i}")),
            }
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "the decoded path is not UTF-8".to_string())
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn every_file_uri_form_gives_the_same_path() {
        for uri in [
            "file:/tmp/x y/resources",
            "file:///tmp/x%20y/resources",
            "file:////tmp/x%20y/resources",
            "file://localhost/tmp/x%20y/resources",
            "FILE:/tmp/x%20y/resources",
        ] {
            assert_eq!(
                resource_path(uri).unwrap(),
                PathBuf::from("/tmp/x y/resources"),
                "{uri}"
            );
        }
        assert_eq!(
            resource_path("file:///tmp/%C3%A9t%C3%A9").unwrap(),
            PathBuf::from("/tmp/été")
        );
    }

    #[test]
    fn bad_uris_are_refused_with_the_reason() {
        assert!(resource_path("http://host/r")
            .unwrap_err()
            .contains("only file:"));
        assert!(resource_path("file://server/share")
            .unwrap_err()
            .contains("remote host"));
        assert!(resource_path("file:relative/r")
            .unwrap_err()
            .contains("absolute"));
        assert!(resource_path("file:///tmp/%zz")
            .unwrap_err()
            .contains("percent escape"));
        assert!(resource_path("file:///tmp/%2")
            .unwrap_err()
            .contains("percent escape"));
        assert!(resource_path("/tmp/r").unwrap_err().contains("not a URI"));
    }
}
