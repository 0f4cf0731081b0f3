//! Closed sets of names (a controller variant, a scenario): each declared once, with its
//! enum, its names in order (exported to Python and into `latticeweld/types.py`) and its
//! parser, whose error names the parameter and lists the valid names.

/// "'a', 'b' or 'c'": the valid names as an error message lists them.
pub fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// Declares `enum $E` with one variant per name, `$E::NAMES`, `name()` and `parse`, whose
/// error names `$param`.
#[macro_export]
macro_rules! closed_set {
    (
        $(#[$meta:meta])*
        $vis:vis enum $E:ident ($param:literal) {
            $( $(#[$vmeta:meta])* $V:ident = $name:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        $vis enum $E {
            $( $(#[$vmeta])* $V ),+
        }

        impl $E {
            /// Every name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];
            /// Every variant, in the order of `NAMES`.
            pub const ALL: &'static [Self] = &[$(Self::$V),+];

            /// The position of `self` in `ALL` and `NAMES`.
            pub fn index(self) -> usize {
                self as usize
            }

            pub fn name(self) -> &'static str {
                match self {
                    $( Self::$V => $name ),+
                }
            }

            pub fn parse(name: &str) -> $crate::error::Result<Self> {
                match name {
                    $( $name => Ok(Self::$V), )+
                    _ => Err($crate::error::Error::invalid(
                        $param,
                        format!("'{name}'"),
                        &$crate::names::one_of(Self::NAMES),
                    )),
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::one_of;

    #[test]
    fn names_are_listed_as_the_errors_list_them() {
        assert_eq!(one_of(&["a"]), "'a'");
        assert_eq!(one_of(&["a", "b"]), "'a' or 'b'");
        assert_eq!(one_of(&["a", "b", "c"]), "'a', 'b' or 'c'");
    }
}
