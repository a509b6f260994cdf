//! One way to write a wire code: [`wire_enum!`] declares a fieldless enum together
//! with its codes, and generates `ALL` (every variant, in declaration order), the
//! code of a variant and the variant of a code, so the two directions cannot drift.

/// Declares a wire enum. The method names are given, so the existing vocabularies
/// (`id`/`from_id` for sections, `code`/`from_code` for link messages) stay; a third
/// name (`(code, from_code, name)`) with `Variant = 0 => "text"` adds the text:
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
    // With a text per variant (`Variant = 0 => "text"`): also `$name_fn()`.
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident : $repr:ident ($code_fn:ident, $from_fn:ident, $name_fn:ident) {
            $( $(#[$vmeta:meta])* $variant:ident = $code:literal => $text:literal ),+ $(,)?
        }
    ) => {
        wire_enum! {
            $(#[$meta])*
            $vis enum $name : $repr ($code_fn, $from_fn) {
                $( $(#[$vmeta])* $variant = $code ),+
            }
        }

        impl $name {
            /// The variant's name in words, as printed.
            pub const fn $name_fn(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }
        }
    };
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

    wire_enum! {
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum Named: u32 (code, from_code, name) {
            A = 7 => "a",
            B = 9 => "b",
        }
    }

    #[test]
    fn named_codes() {
        assert_eq!(Named::from_code(9), Some(Named::B));
        assert_eq!(Named::A.name(), "a");
        assert_eq!(Named::ALL.map(Named::code), [7, 9]);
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
