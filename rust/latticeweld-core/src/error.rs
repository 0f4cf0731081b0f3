//! One error type for the crate; the binding crate maps it to Python exceptions in one place.

use std::fmt;

/// Errors raised by the model, the environments and their inputs.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A parameter, option or input value outside its valid range.
    InvalidValue {
        name: String,
        value: String,
        valid: String,
    },
    /// An input of the wrong length or shape.
    InvalidShape {
        name: String,
        expected: String,
        got: String,
    },
    /// A parameter or option name that does not exist.
    UnknownName { name: String, known: String },
    /// An operation in a state that does not allow it (for example stepping before reset).
    InvalidState(String),
    /// An option fixed at construction, given where only per-episode options may change.
    Fixed { name: String, changeable: String },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(name: &str, value: impl fmt::Display, valid: &str) -> Self {
        let mut value = value.to_string();
        // f64's Display writes every digit (1e300 has 301): long numbers in exponent form.
        if value.len() > 24 {
            if let Ok(x) = value.parse::<f64>() {
                value = format!("{x:e}");
            }
        }
        Error::InvalidValue {
            name: name.to_string(),
            value,
            valid: valid.to_string(),
        }
    }

    pub fn shape(name: &str, expected: impl fmt::Display, got: impl fmt::Display) -> Self {
        Error::InvalidShape {
            name: name.to_string(),
            expected: expected.to_string(),
            got: got.to_string(),
        }
    }

    pub fn unknown(name: &str, known: &[&str]) -> Self {
        Error::UnknownName {
            name: name.to_string(),
            known: known.join(", "),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidValue { name, value, valid } => {
                write!(f, "invalid {name} = {value}: valid range is {valid}")
            }
            Error::InvalidShape {
                name,
                expected,
                got,
            } => write!(f, "invalid {name}: expected {expected}, got {got}"),
            Error::UnknownName { name, known } => {
                write!(f, "unknown name '{name}'; valid names are: {known}")
            }
            Error::InvalidState(msg) => write!(f, "{msg}"),
            Error::Fixed { name, changeable } => write!(
                f,
                "option {name} is fixed at construction (pass it when making the env); \
                 options that may change between episodes: {changeable}"
            ),
        }
    }
}

impl std::error::Error for Error {}

/// Checks that every entry of `values` is finite; the error names `name[i]`.
pub fn check_finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::invalid(
            &format!("{name}[{i}]"),
            values[i],
            "finite numbers",
        )),
        None => Ok(()),
    }
}

/// Checks a flat input's length; the error names the input and the expected shape.
pub fn check_len(name: &str, got: usize, want: usize, shape: &str) -> Result<()> {
    if got == want {
        Ok(())
    } else {
        Err(Error::shape(name, shape, format!("{got} values")))
    }
}
