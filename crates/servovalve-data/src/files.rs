//! Reading and writing files so that bad input cannot hang, flood or destroy anything.
//!
//! Reading ([`read_text`]): only regular files are opened (a FIFO, a device or a directory
//! is refused before it is opened, so it cannot block), and only up to a size limit, checked
//! before anything is allocated ([`MAX_CSV_BYTES`], [`MAX_JSON_BYTES`]). [`inside`] keeps
//! the files a manifest names inside the data-set folder: absolute paths, `..` and symbolic
//! links that lead out of it are refused. [`shown`] is what an error may echo of a file's
//! content: at most [`SHOWN_CHARS`] characters, control characters escaped.
//!
//! Writing ([`AtomicFile`], [`write_atomic`]): into a temporary file beside the target,
//! created anew under a random name (never an existing file or a link followed),
//! renamed over it only when everything was written, so a failed or interrupted write never
//! leaves a truncated file and an existing file is either the old one or the new one.
//! [`refuse_same_file`] keeps a command from writing over its own input.
//!
//! [`parse_json`]: JSON as `serde_json` reads it, except that a key given twice in one
//! object is an error (serde_json silently keeps the last).

use std::fmt;
use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Component, Path, PathBuf};

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

/// Largest CSV file read (bytes): 1 GiB, some 20 million rows of a time series.
pub const MAX_CSV_BYTES: u64 = 1 << 30;
/// Largest JSON file read (bytes): 16 MiB (a manifest or a configuration is a few kB).
pub const MAX_JSON_BYTES: u64 = 16 << 20;
/// Characters of a file's content that an error message may show.
pub const SHOWN_CHARS: usize = 40;

/// A file that could not be read or written, or a path that is refused.
#[derive(Debug, Clone, PartialEq)]
pub struct FileError {
    pub path: PathBuf,
    pub message: String,
}

impl FileError {
    fn new(path: &Path, message: impl Into<String>) -> Self {
        FileError {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", shown_path(&self.path), self.message)
    }
}

impl std::error::Error for FileError {}

/// What kind of file `m` is, for messages ("it is a directory", "it is a regular file").
fn kind(m: &std::fs::Metadata) -> &'static str {
    let t = m.file_type();
    if t.is_file() {
        return "a regular file";
    }
    if t.is_dir() {
        return "a directory";
    }
    if t.is_symlink() {
        return "a symbolic link";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// The whole text of the regular file `path`, at most `max_bytes` long, UTF-8 (a leading
/// byte-order mark is kept; the readers strip it).
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, FileError> {
    let m =
        std::fs::metadata(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    if !m.is_file() {
        return Err(FileError::new(
            path,
            format!("cannot read: {}, only regular files are read", kind(&m)),
        ));
    }
    if m.len() > max_bytes {
        return Err(FileError::new(
            path,
            format!(
                "cannot read: {} bytes, more than the limit of {max_bytes} bytes",
                m.len()
            ),
        ));
    }
    let f = File::open(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    // The file may have grown since; read one byte more than allowed to notice.
    let mut bytes = Vec::with_capacity(m.len() as usize);
    f.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > max_bytes {
        return Err(FileError::new(
            path,
            format!("cannot read: more than the limit of {max_bytes} bytes"),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        FileError::new(
            path,
            format!(
                "cannot read: not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// The file `name` of a manifest in the folder `dir`, if it stays inside it: `name` must
/// be relative, without `..`, and what it resolves to (symbolic links followed) must be a
/// regular file inside `dir` (also resolved).
pub fn inside(dir: &Path, name: &str) -> Result<PathBuf, String> {
    let rel = Path::new(name);
    if name.is_empty() {
        return Err("empty file name".into());
    }
    if rel.is_absolute()
        || rel
            .components()
            .any(|c| matches!(c, Component::Prefix(_) | Component::RootDir))
    {
        return Err(format!(
            "'{}' is an absolute path; files must be named relative to the data-set folder",
            shown(name)
        ));
    }
    if rel.components().any(|c| c == Component::ParentDir) {
        return Err(format!(
            "'{}' contains '..'; files must lie inside the data-set folder",
            shown(name)
        ));
    }
    let path = dir.join(rel);
    let base = std::fs::canonicalize(if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    })
    .map_err(|e| {
        format!(
            "the data-set folder {} cannot be resolved: {e}",
            shown_path(dir)
        )
    })?;
    let real = std::fs::canonicalize(&path)
        .map_err(|e| format!("file {} does not exist ({e})", shown_path(&path)))?;
    if !real.starts_with(&base) {
        return Err(format!(
            "{} leads out of the data-set folder (a symbolic link to {}); files must lie inside it",
            shown_path(&path),
            shown_path(&real)
        ));
    }
    let m = std::fs::metadata(&real).map_err(|e| format!("{}: {e}", shown_path(&path)))?;
    if !m.is_file() {
        return Err(format!(
            "{} is {}, not a data file",
            shown_path(&path),
            kind(&m)
        ));
    }
    Ok(path)
}

/// At most [`SHOWN_CHARS`] characters of `s`, with control characters escaped and `...`
/// when cut: what an error message may repeat of a file's content.
pub fn shown(s: &str) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == SHOWN_CHARS {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A path for a message or a log line: control characters escaped (`\n`, `\u{1b}`), so
/// that a file name cannot break a message into lines or drive the terminal; not shortened.
pub fn shown_path(p: impl AsRef<Path>) -> String {
    escape_controls(&p.as_ref().to_string_lossy())
}

/// `s` with its control characters escaped (as [`shown`], without the length limit).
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

/// Refuses to write `output` when it is the file `input` (same path after resolution, or
/// a hard link to it).
pub fn refuse_same_file(input: &Path, output: &Path) -> Result<(), FileError> {
    let same = match (std::fs::metadata(input), std::fs::metadata(output)) {
        (Ok(a), Ok(b)) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                a.dev() == b.dev() && a.ino() == b.ino()
            }
            #[cfg(not(unix))]
            {
                let _ = (a, b);
                std::fs::canonicalize(input).ok() == std::fs::canonicalize(output).ok()
            }
        }
        _ => false,
    };
    if same {
        return Err(FileError::new(
            output,
            format!(
                "refusing to write over the input {} (choose another output file)",
                shown_path(input)
            ),
        ));
    }
    Ok(())
}

/// The name of a temporary file or folder beside the target `name`:
/// `.<name>.tmp-<pid>-<16 hex digits>`, the digits from the standard library's per-process
/// random hash keys, a counter and the clock, so that another user cannot guess it (and
/// plant a link there) and two writes of one target never share it.
fn temp_name(name: &str) -> String {
    use std::collections::hash_map::RandomState;
    use std::hash::{BuildHasher, Hasher};
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut h = RandomState::new().build_hasher();
    h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    if let Ok(d) = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH) {
        h.write_u128(d.as_nanos());
    }
    format!(".{name}.tmp-{}-{:016x}", std::process::id(), h.finish())
}

/// A file being written: a temporary file beside the target, renamed over it by
/// [`AtomicFile::commit`]; dropped without a commit, it is removed and the target is left
/// as it was.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `target`. Refuses a target that exists and is not a regular file (a
    /// directory, a FIFO, a device).
    pub fn create(target: &Path) -> Result<AtomicFile, FileError> {
        if let Ok(m) = std::fs::metadata(target) {
            if !m.is_file() {
                return Err(FileError::new(
                    target,
                    format!("cannot write: it is {}", kind(&m)),
                ));
            }
        }
        let name = target
            .file_name()
            .ok_or_else(|| FileError::new(target, "cannot write: not a file name"))?;
        let name = name.to_string_lossy();
        // A fresh name each attempt, and create_new: whatever is already there (a file, a
        // symbolic link planted by someone else) is never opened, followed or truncated.
        let mut attempt = 0;
        let (temp, f) = loop {
            let temp = target.with_file_name(temp_name(&name));
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&temp)
            {
                Ok(f) => break (temp, f),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 16 => {
                    attempt += 1;
                }
                Err(e) => return Err(FileError::new(target, format!("cannot write: {e}"))),
            }
        };
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
            writer: Some(BufWriter::new(f)),
        })
    }

    /// The writer of the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("not committed yet")
    }

    /// An I/O error on this file, for messages.
    pub fn error(&self, e: std::io::Error) -> FileError {
        FileError::new(&self.target, format!("cannot write: {e}"))
    }

    /// Flushes, syncs and renames the temporary file over the target. Returns whether a
    /// file was replaced.
    pub fn commit(mut self) -> Result<bool, FileError> {
        let w = self.writer.take().expect("committed once");
        let f = w
            .into_inner()
            .map_err(|e| FileError::new(&self.target, format!("cannot write: {}", e.error())))?;
        f.sync_all()
            .map_err(|e| FileError::new(&self.target, format!("cannot write: {e}")))?;
        drop(f);
        let existed = self.target.exists();
        std::fs::rename(&self.temp, &self.target)
            .map_err(|e| FileError::new(&self.target, format!("cannot write: {e}")))?;
        Ok(existed)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.is_some() || self.temp.exists() {
            self.writer = None;
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes `bytes` to `path` atomically (see [`AtomicFile`]); returns whether a file was
/// replaced.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<bool, FileError> {
    let mut f = AtomicFile::create(path)?;
    f.writer().write_all(bytes).map_err(|e| f.error(e))?;
    f.commit()
}

/// Parses JSON text; an object with a key given twice is an error at that key.
pub fn parse_json(text: &str) -> Result<Value, serde_json::Error> {
    let mut de = serde_json::Deserializer::from_str(text);
    let v = StrictValue.deserialize(&mut de)?;
    de.end()?;
    Ok(v)
}

/// A `serde_json::Value` seed that refuses duplicate keys.
#[derive(Clone, Copy)]
struct StrictValue;

impl<'de> DeserializeSeed<'de> for StrictValue {
    type Value = Value;
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for StrictValue {
    type Value = Value;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut v = vec![];
        while let Some(x) = seq.next_element_seed(StrictValue)? {
            v.push(x);
        }
        Ok(Value::Array(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut m = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if m.contains_key(&k) {
                return Err(de::Error::custom(format!(
                    "key \"{}\" is given twice in one object",
                    shown(&k)
                )));
            }
            let v = map.next_value_seed(StrictValue)?;
            m.insert(k, v);
        }
        Ok(Value::Object(m))
    }
}

/// A folder of outputs being written (a report, a data set): the files are written into a
/// staging folder beside the target and moved into the target by [`StagedDir::commit`]
/// only when all of them were written. Dropped without a commit (an error on the way),
/// the staging folder is removed and the target is left as it was: never half a report.
pub struct StagedDir {
    target: PathBuf,
    stage: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Starts writing the folder `target` (created at the commit if need be).
    pub fn create(target: &Path) -> Result<StagedDir, FileError> {
        if let Ok(m) = std::fs::metadata(target) {
            if !m.is_dir() {
                return Err(FileError::new(
                    target,
                    format!("cannot write a folder there: it is {}", kind(&m)),
                ));
            }
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)
            .map_err(|e| FileError::new(&parent, format!("cannot create: {e}")))?;
        // A fresh name each attempt; create_dir never follows or reuses what is there.
        let mut attempt = 0;
        let stage = loop {
            let stage = parent.join(temp_name(&name));
            match std::fs::create_dir(&stage) {
                Ok(()) => break stage,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 16 => {
                    attempt += 1;
                }
                Err(e) => return Err(FileError::new(&stage, format!("cannot create: {e}"))),
            }
        };
        Ok(StagedDir {
            target: target.to_path_buf(),
            stage,
            committed: false,
        })
    }

    /// Where the files are written until the commit.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves every staged file into the target (each by one rename, so each file is the
    /// old or the new one, never a mix), then removes the target's files that `ours` says
    /// belong to an earlier output of the same kind but were not written this time (a
    /// figure of an amplitude the new data set does not have). Returns the number of files
    /// of the target that were replaced.
    pub fn commit(mut self, ours: &dyn Fn(&str) -> bool) -> Result<usize, FileError> {
        std::fs::create_dir_all(&self.target)
            .map_err(|e| FileError::new(&self.target, format!("cannot create: {e}")))?;
        let list = |dir: &Path| -> Result<Vec<String>, FileError> {
            let mut v = vec![];
            for e in std::fs::read_dir(dir)
                .map_err(|e| FileError::new(dir, format!("cannot list: {e}")))?
            {
                let e = e.map_err(|e| FileError::new(dir, format!("cannot list: {e}")))?;
                v.push(e.file_name().to_string_lossy().into_owned());
            }
            Ok(v)
        };
        let new = list(&self.stage)?;
        // Every name must be free or a regular file before anything is moved, so that a
        // folder in the way fails the commit with the target untouched.
        for name in &new {
            let to = self.target.join(name);
            if let Ok(m) = std::fs::symlink_metadata(&to) {
                if !m.is_file() {
                    return Err(FileError::new(
                        &to,
                        format!("cannot write: it is {}", kind(&m)),
                    ));
                }
            }
        }
        let mut replaced = 0;
        for name in &new {
            let to = self.target.join(name);
            replaced += usize::from(to.exists());
            std::fs::rename(self.stage.join(name), &to)
                .map_err(|e| FileError::new(&to, format!("cannot write: {e}")))?;
        }
        for name in list(&self.target)? {
            if ours(&name) && !new.contains(&name) && self.target.join(&name).is_file() {
                let _ = std::fs::remove_file(self.target.join(&name));
            }
        }
        self.committed = true;
        let _ = std::fs::remove_dir_all(&self.stage);
        Ok(replaced)
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

/// The last component of a path, for messages (empty when it has none; control
/// characters escaped as [`shown_path`]).
pub fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| escape_controls(&s.to_string_lossy()))
        .unwrap_or_default()
}
