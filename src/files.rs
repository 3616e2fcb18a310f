//! Reading the user's files safely: regular files only (a FIFO would block,
//! a device never end), a size cap that holds even if the file grows while
//! read, and UTF-8 errors located by line. The OBJ, MTL and preset loaders
//! wrap these failures in their own errors.

use std::fs::{self, File};
use std::io::{self, Read};
use std::path::Path;

/// Why a file could not be read: the loaders' errors wrap it, adding the
/// file's name (and, for invalid UTF-8, its line).
#[derive(Debug, thiserror::Error)]
pub enum ReadFailure {
    #[error("no such file")]
    NotFound,
    #[error("it is a directory, not a file")]
    IsDirectory,
    #[error("not a regular file")]
    NotRegularFile,
    #[error("the file is over the {} MiB limit", .limit >> 20)]
    TooLarge { limit: u64 },
    #[error("cannot read the file: {0}")]
    Io(io::Error),
    /// Not UTF-8 text; `line` holds the first invalid byte (1-based).
    #[error("not UTF-8 text (a binary file?)")]
    InvalidUtf8 { line: usize },
}

impl ReadFailure {
    /// The line at fault, where there is one.
    pub fn line(&self) -> Option<usize> {
        match self {
            Self::InvalidUtf8 { line } => Some(*line),
            _ => None,
        }
    }
}

impl From<io::Error> for ReadFailure {
    fn from(e: io::Error) -> Self {
        match e.kind() {
            io::ErrorKind::NotFound => Self::NotFound,
            _ => Self::Io(e),
        }
    }
}

/// Opens `path` if it is a regular file, with its size. Checked before
/// opening: opening a FIFO blocks, and a device never ends.
pub fn open_regular(path: &Path) -> Result<(File, u64), ReadFailure> {
    let metadata = fs::metadata(path)?;
    if metadata.is_dir() {
        return Err(ReadFailure::IsDirectory);
    }
    if !metadata.is_file() {
        return Err(ReadFailure::NotRegularFile);
    }
    Ok((File::open(path)?, metadata.len()))
}

/// Appends the rest of `file` to `bytes`, which must stay within `limit`:
/// one byte past it is read rather than trusting a size checked before.
pub fn read_capped(file: File, mut bytes: Vec<u8>, limit: u64) -> Result<Vec<u8>, ReadFailure> {
    file.take((limit + 1).saturating_sub(bytes.len() as u64))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadFailure::TooLarge { limit });
    }
    Ok(bytes)
}

/// The bytes as UTF-8 text, or the line of the first invalid byte.
pub fn utf8(bytes: Vec<u8>) -> Result<String, ReadFailure> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        ReadFailure::InvalidUtf8 {
            line: valid.iter().filter(|&&b| b == b'\n').count() + 1,
        }
    })
}

/// A whole regular text file of at most `limit` bytes.
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadFailure> {
    let (file, size) = open_regular(path)?;
    // A larger file is refused before a byte of it is read.
    if size > limit {
        return Err(ReadFailure::TooLarge { limit });
    }
    utf8(read_capped(file, Vec::new(), limit)?)
}
