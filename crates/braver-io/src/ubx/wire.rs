//! UBX payloads as field tables: the wire types a payload is made of, and the [`payload!`] macro
//! that turns one table into a struct with its decoder and its encoder.

/// A payload field as it sits on the wire: a little-endian integer, or bytes kept as they are.
pub(super) trait Wire: Copy {
    /// Bytes it takes.
    const WIDTH: usize;
    /// Reads it at byte `at` of a payload whose length was checked beforehand.
    fn get(p: &[u8], at: usize) -> Self;
    /// Writes it at byte `at`.
    fn put(self, p: &mut [u8], at: usize);
}

impl<const N: usize> Wire for [u8; N] {
    const WIDTH: usize = N;
    #[inline]
    fn get(p: &[u8], at: usize) -> Self {
        let mut bytes = [0; N];
        bytes.copy_from_slice(&p[at..at + N]);
        bytes
    }
    #[inline]
    fn put(self, p: &mut [u8], at: usize) {
        p[at..at + N].copy_from_slice(&self);
    }
}

/// A wire integer that counts units of a scale (1e-7 degrees, millimetres, ...).
pub(super) trait Count: Wire {
    /// The count in the scale's units: `count * scale`.
    fn to_real(self, scale: f64) -> f64;
    /// The count nearest to `v / scale`. The cast saturates: values out of range give the
    /// nearest bound, and NaN gives 0.
    fn from_real(v: f64, scale: f64) -> Self;
    /// Whether `v` is finite and its count `v / scale` is within the integer's range (what
    /// [`Count::from_real`] writes without saturating).
    fn fits(v: f64, scale: f64) -> bool;
}

macro_rules! wire_integers {
    ($($t:ty),+) => {$(
        impl Wire for $t {
            const WIDTH: usize = size_of::<$t>();
            #[inline]
            fn get(p: &[u8], at: usize) -> Self {
                <$t>::from_le_bytes(Wire::get(p, at))
            }
            #[inline]
            fn put(self, p: &mut [u8], at: usize) {
                self.to_le_bytes().put(p, at);
            }
        }

        impl Count for $t {
            #[inline]
            fn to_real(self, scale: f64) -> f64 {
                self as f64 * scale
            }
            #[inline]
            fn from_real(v: f64, scale: f64) -> Self {
                (v / scale).round() as $t
            }
            #[inline]
            fn fits(v: f64, scale: f64) -> bool {
                let count = (v / scale).round();
                count.is_finite() && count >= <$t>::MIN as f64 && count <= <$t>::MAX as f64
            }
        }
    )+};
}
wire_integers!(u8, u16, i16, u32, i32);

/// A struct field that holds a wire count as a real: `f64`, or `Option<f64>` for a field of
/// the optional tail some payloads end with (NAV-PVT's heading fields, absent on u-blox 7).
pub(super) trait Real: Sized {
    /// Whether the field is in the optional tail.
    const TAIL: bool;
    /// Reads the count `W` at byte `at` and scales it; `tail` says whether the payload
    /// carries its tail.
    fn get<W: Count>(p: &[u8], at: usize, scale: f64, tail: bool) -> Self;
    /// Writes the value as the nearest count `W` at byte `at`; `tail` as for `get`.
    fn put<W: Count>(&self, p: &mut [u8], at: usize, scale: f64, tail: bool);
    /// Whether the payload must carry its tail to hold this value.
    fn needs_tail(&self) -> bool;
    /// Whether the value is absent or fits the count `W` (see [`Count::fits`]).
    fn fits<W: Count>(&self, scale: f64) -> bool;
    /// The value, NaN when absent (for error messages).
    fn value(&self) -> f64;
}

impl Real for f64 {
    const TAIL: bool = false;
    #[inline]
    fn get<W: Count>(p: &[u8], at: usize, scale: f64, _tail: bool) -> Self {
        W::get(p, at).to_real(scale)
    }
    #[inline]
    fn put<W: Count>(&self, p: &mut [u8], at: usize, scale: f64, _tail: bool) {
        W::from_real(*self, scale).put(p, at);
    }
    #[inline]
    fn needs_tail(&self) -> bool {
        false
    }
    #[inline]
    fn fits<W: Count>(&self, scale: f64) -> bool {
        W::fits(*self, scale)
    }
    fn value(&self) -> f64 {
        *self
    }
}

// The payload's length alone says whether it carries the tail, so a tail is read and written
// whole: a value missing from a tail that another value needs goes out as 0.
impl Real for Option<f64> {
    const TAIL: bool = true;
    #[inline]
    fn get<W: Count>(p: &[u8], at: usize, scale: f64, tail: bool) -> Self {
        tail.then(|| f64::get::<W>(p, at, scale, tail))
    }
    #[inline]
    fn put<W: Count>(&self, p: &mut [u8], at: usize, scale: f64, tail: bool) {
        if tail {
            self.unwrap_or(0.0).put::<W>(p, at, scale, tail);
        }
    }
    #[inline]
    fn needs_tail(&self) -> bool {
        self.is_some()
    }
    #[inline]
    fn fits<W: Count>(&self, scale: f64) -> bool {
        self.is_none_or(|v| W::fits(v, scale))
    }
    fn value(&self) -> f64 {
        self.unwrap_or(f64::NAN)
    }
}

/// One field of a [`payload!`] table, by what the table says of it: a `Wire` type kept as it
/// is, or a `Real` with its wire count and scale. `$tail` says whether the payload carries its
/// tail.
macro_rules! field {
    (get $p:ident, $tail:expr, $at:literal, $ty:ty) => {
        <$ty as $crate::ubx::wire::Wire>::get($p, $at)
    };
    (get $p:ident, $tail:expr, $at:literal, $ty:ty, $wire:ident, $scale:expr) => {
        <$ty as $crate::ubx::wire::Real>::get::<$wire>($p, $at, $scale, $tail)
    };
    (put $p:ident, $tail:expr, $at:literal, $v:expr, $ty:ty) => {
        $crate::ubx::wire::Wire::put($v, $p, $at)
    };
    (put $p:ident, $tail:expr, $at:literal, $v:expr, $ty:ty, $wire:ident, $scale:expr) => {
        $crate::ubx::wire::Real::put::<$wire>(&$v, $p, $at, $scale, $tail)
    };
    (width $ty:ty) => {
        <$ty as $crate::ubx::wire::Wire>::WIDTH
    };
    (width $ty:ty, $wire:ident) => {
        <$wire as $crate::ubx::wire::Wire>::WIDTH
    };
    (in_tail $ty:ty) => {
        false
    };
    (in_tail $ty:ty, $wire:ident) => {
        <$ty as $crate::ubx::wire::Real>::TAIL
    };
    (fits $v:expr, $name:ident, $ty:ty) => {
        Ok(())
    };
    (fits $v:expr, $name:ident, $ty:ty, $wire:ident, $scale:expr) => {
        if $crate::ubx::wire::Real::fits::<$wire>(&$v, $scale) {
            Ok(())
        } else {
            Err($crate::args::InvalidArgument {
                name: stringify!($name),
                expected: concat!(
                    "a finite value whose count of ",
                    stringify!($scale),
                    " fits the field's ",
                    stringify!($wire)
                ),
                got: $crate::ubx::wire::Real::value(&$v),
            })
        }
    };
    (needs_tail $v:expr, $ty:ty) => {
        false
    };
    (needs_tail $v:expr, $ty:ty, $wire:ident) => {
        $crate::ubx::wire::Real::needs_tail(&$v)
    };
}

/// Declares a payload struct by its field table, in wire order, one line a field:
///
/// ```text
/// OFFSET name: T,                        // T as on the wire (an integer or a byte array)
/// OFFSET name: f64 = W * SCALE,          // a real, on the wire as the count W of SCALE
/// OFFSET name: Option<f64> = W * SCALE,  // the same, in the payload's optional tail
/// ```
///
/// It generates the struct (every field public), its `LEN`, and the `decode`, `encoded_len`,
/// `check_fits` and `write_payload` the rest of this module calls. A field that does not start where the
/// one before it ends, a table that does not end at `LEN`, or a tail that is not last, fails
/// to compile.
macro_rules! payload {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(#[$len_meta:meta])*
            $len_vis:vis const LEN: usize = $len:expr;
            $(
                $(#[$field_meta:meta])*
                $at:literal $field:ident: $ty:ty $(= $wire:ident * $scale:expr)?
            ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $($(#[$field_meta])* pub $field: $ty,)+
        }

        // `#[inline]`: the tables are in a module (so a codegen unit) of their own, and a
        // decoder that `UbxMessage::decode` cannot inline costs NAV-PVT twice the time.
        impl $name {
            $(#[$len_meta])*
            $len_vis const LEN: usize = $len;

            /// Length without the optional tail (`LEN` if there is none).
            pub(super) const SHORT_LEN: usize = {
                use $crate::ubx::wire::field;
                let mut short = Self::LEN;
                $(
                    if field!(in_tail $ty $(, $wire)?) && $at < short {
                        short = $at;
                    }
                )+
                short
            };

            #[inline]
            pub(super) fn decode(p: &[u8]) -> Result<Self, $crate::framer::DecodeError> {
                use $crate::ubx::wire::field;
                if p.len() != Self::LEN && p.len() != Self::SHORT_LEN {
                    return Err($crate::framer::DecodeError::BadLength);
                }
                Ok(Self {
                    $($field: field!(get p, (p.len() == Self::LEN), $at, $ty $(, $wire, $scale)?),)+
                })
            }

            /// Length of the payload this message encodes to.
            #[inline]
            pub(super) fn encoded_len(&self) -> usize {
                use $crate::ubx::wire::field;
                if false $(|| field!(needs_tail self.$field, $ty $(, $wire)?))+ {
                    Self::LEN
                } else {
                    Self::SHORT_LEN
                }
            }

            /// Whether every real fits its wire count (a latitude of 1e308 would be written
            /// as the count's bound): the first that does not, by name.
            // A payload of integers only has nothing to check, and no caller.
            #[allow(dead_code)]
            pub(super) fn check_fits(&self) -> Result<(), $crate::args::InvalidArgument> {
                use $crate::ubx::wire::field;
                $(field!(fits self.$field, $field, $ty $(, $wire, $scale)?)?;)+
                Ok(())
            }

            /// Writes the payload at the start of `buf`, returning its length.
            #[inline]
            pub(super) fn write_payload(&self, buf: &mut [u8]) -> usize {
                use $crate::ubx::wire::field;
                let n = self.encoded_len();
                let p = &mut buf[..n];
                $(field!(put p, (n == Self::LEN), $at, self.$field, $ty $(, $wire, $scale)?);)+
                n
            }
        }

        const _: () = {
            use $crate::ubx::wire::field;
            let mut end = 0;
            $(
                assert!(
                    $at == end,
                    concat!(
                        stringify!($name), ".", stringify!($field),
                        " does not start where the field before it ends",
                    ),
                );
                end += field!(width $ty $(, $wire)?);
                assert!(
                    field!(in_tail $ty $(, $wire)?) || end <= $name::SHORT_LEN,
                    concat!(
                        stringify!($name), ".", stringify!($field),
                        " is after the optional tail",
                    ),
                );
            )+
            assert!(end == $name::LEN, concat!(stringify!($name), "'s fields do not end at LEN"));
        };
    };
}

pub(super) use {field, payload};
