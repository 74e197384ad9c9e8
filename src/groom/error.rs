//! Groom-side errors: every variant says which file, where, which field, what value and what is allowed.

use std::path::PathBuf;

/// Everything that can go wrong reading a groom, its assets or a baked file.
///
/// All of these are the user's input being wrong (exit code 2), except [`GroomError::Io`]
/// on output paths, which the CLI maps separately.
#[derive(Debug, thiserror::Error)]
pub enum GroomError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// RON syntax or type error at a location.
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// The groom file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What is wrong.
        message: String,
    },
    /// A field value outside its documented range (or not finite).
    #[error("{file}: {path} = {value} is out of range: allowed {min} ..= {max}{unit}")]
    OutOfRange {
        /// The groom file.
        file: String,
        /// Dotted field path.
        path: String,
        /// The offending value as written.
        value: String,
        /// Smallest allowed.
        min: f64,
        /// Largest allowed.
        max: f64,
        /// " (unit)" or "".
        unit: String,
    },
    /// A field value that is not a finite number.
    #[error("{file}: {path} = {value} is not a finite number: NaN and infinities are rejected")]
    NotFinite {
        /// The groom file.
        file: String,
        /// Dotted field path.
        path: String,
        /// The offending value.
        value: String,
    },
    /// Any other invalid value, with the field it concerns.
    #[error("{file}: {path}: {message}")]
    Invalid {
        /// The groom file.
        file: String,
        /// Dotted field path.
        path: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A `--set PATH=VALUE` override that cannot be applied.
    #[error("--set {arg}: {message}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        message: String,
    },
    /// A scalp mesh that cannot be used.
    #[error("{path}: {message}")]
    Mesh {
        /// The mesh file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A hair map that cannot be used.
    #[error("{path}: {message}")]
    HairMap {
        /// The image file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Guide placement failed (e.g. a hair map with too little hair for the count).
    #[error("{file}: guides.count: {message}")]
    Placement {
        /// The groom (or baked file) whose guides were being placed.
        file: String,
        /// What is wrong and how many guides fit.
        message: String,
    },
    /// A curves file (USD, cyHair) that cannot be read or used: truncated, counts past its end, NaN points, no curves.
    #[error("{path}: {message}")]
    Curves {
        /// The file (and prim, for USD).
        path: String,
        /// What is wrong, with the value and what is allowed.
        message: String,
    },
    /// A baked guide file that is truncated, corrupt or hostile.
    #[error("{path}: not a valid baked guide file: {message}")]
    Baked {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Result type of the groom side.
pub type Result<T, E = GroomError> = std::result::Result<T, E>;

/// The edit distance between two short strings (for "did you mean").
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidate nearest to `found`, if it is plausibly a typo of it.
pub fn nearest<'a>(found: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (edit_distance(found, c), c))
        .min_by_key(|(d, _)| *d)
        .filter(|(d, c)| *d <= (c.len().max(found.len()) / 2).max(2))
        .map(|(_, c)| c)
}
