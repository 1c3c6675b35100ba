//! The `[x, y]` pairs of a scenario that must have exactly two values, read through
//! `deserialize_with`, and how each kind of pair is written in messages.

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// How a pair of numbers is written in messages: `must be [x, y], got 3 values`.
pub(crate) trait Shape {
    const TEXT: &'static str;
}
/// A place in cell units.
pub(crate) struct Xy;
impl Shape for Xy {
    const TEXT: &'static str = "[x, y]";
}
/// The map's size.
pub(crate) struct ColumnsRows;
impl Shape for ColumnsRows {
    const TEXT: &'static str = "[columns, rows]";
}
/// A WGS-84 position.
pub(crate) struct LatLon;
impl Shape for LatLon {
    const TEXT: &'static str = "[latitude, longitude]";
}
/// The spread of a peak of eq. (9).
pub(crate) struct Spread;
impl Shape for Spread {
    const TEXT: &'static str = "[xs, ys]";
}
/// A range of headings.
pub(crate) struct FromTo;
impl Shape for FromTo {
    const TEXT: &'static str = "[from, to]";
}

/// Exactly two values: serde's `[T; 2]` refuses too few but silently drops extra ones.
struct Pair<T, S>([T; 2], PhantomData<S>);

impl<'de, T: Deserialize<'de>, S: Shape> Deserialize<'de> for Pair<T, S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Two<T, S>(PhantomData<(T, S)>);
        impl<'de, T: Deserialize<'de>, S: Shape> Visitor<'de> for Two<T, S> {
            type Value = Pair<T, S>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(S::TEXT)
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let Some(x) = seq.next_element::<T>()? else {
                    return Err(de::Error::invalid_length(0, &self));
                };
                let Some(y) = seq.next_element::<T>()? else {
                    return Err(de::Error::invalid_length(1, &self));
                };
                let mut n = 2;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n != 2 {
                    return Err(de::Error::invalid_length(n, &self));
                }
                Ok(Pair([x, y], PhantomData))
            }
        }
        d.deserialize_seq(Two(PhantomData))
    }
}

/// `deserialize_with` for a pair `[T; 2]`.
pub(crate) fn pair<'de, D: Deserializer<'de>, T: Deserialize<'de>, S: Shape>(
    d: D,
) -> std::result::Result<[T; 2], D::Error> {
    Pair::<T, S>::deserialize(d).map(|p| p.0)
}

/// `deserialize_with` for an optional pair.
pub(crate) fn optional_pair<'de, D: Deserializer<'de>, T: Deserialize<'de>, S: Shape>(
    d: D,
) -> std::result::Result<Option<[T; 2]>, D::Error> {
    Option::<Pair<T, S>>::deserialize(d).map(|p| p.map(|p| p.0))
}

/// `deserialize_with` for a list of pairs (a polygon's vertices).
pub(crate) fn pairs<'de, D: Deserializer<'de>, T: Deserialize<'de>, S: Shape>(
    d: D,
) -> std::result::Result<Vec<[T; 2]>, D::Error> {
    Vec::<Pair<T, S>>::deserialize(d).map(|v| v.into_iter().map(|p| p.0).collect())
}
