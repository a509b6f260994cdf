//! One way to write a wire code: [`wire_enum!`] declares a fieldless enum together
//! with its codes, and generates `ALL` (every variant, in declaration order), the
//! code of a variant and the variant of a code, so the two directions cannot drift.

/// Declares a wire enum. The method names are given, so the existing vocabularies
/// (`id`/`from_id` for sections, `code`/`from_code` for link messages) stay:
///
/// ```ignore
/// wire_enum! {
///     /// Doc.
///     #[derive(Debug, Clone, Copy, PartialEq, Eq)]
///     pub enum Colour: u8 (code, from_code) {
///         /// Doc.
///         Red = 0,
///         Green = 1,
///     }
/// }
/// ```
macro_rules! wire_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident : $repr:ident ($code_fn:ident, $from_fn:ident) {
            $( $(#[$vmeta:meta])* $variant:ident = $code:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($code),+].len()] = [$($name::$variant),+];

            /// The code on the wire.
            pub const fn $code_fn(self) -> $repr {
                match self {
                    $( $name::$variant => $code ),+
                }
            }

            /// The variant for a wire code, if there is one.
            pub const fn $from_fn(code: $repr) -> Option<$name> {
                match code {
                    $( $code => Some($name::$variant), )+
                    _ => None,
                }
            }
        }
    };
}

pub(crate) use wire_enum;

#[cfg(test)]
mod tests {
    wire_enum! {
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum Colour: u8 (code, from_code) {
            Red = 0,
            /// Documented.
            Green = 3,
        }
    }

    #[test]
    fn codes_round_trip() {
        assert_eq!(Colour::ALL, [Colour::Red, Colour::Green]);
        for c in Colour::ALL {
            assert_eq!(Colour::from_code(c.code()), Some(c));
        }
        assert_eq!(Colour::Green.code(), 3);
        assert_eq!(Colour::from_code(1), None);
    }
}
