//! The result's schema, read off its serde form: the fields of `PlanResult` and of a
//! per-iteration row (`IterationStats`), in the order the JSON result writes them, and which of
//! them only some results have. The binding exports them (`_core.RESULT_FIELDS`,
//! `_core.ITERATION_FIELDS`), so that the Python side names no field by hand.

use super::result::PlanResult;
use crate::executor::IterationStats;
use crate::presets;
use crate::scenario::Scenario;
use serde::Serialize;
use serde::ser::{self, Impossible};
use std::fmt;

/// A field of a serialised struct.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    /// True when some values leave it out (serde's `skip_serializing_if`): the value it was read
    /// from did. A field serde skips always (`#[serde(skip)]`) is none of the struct's fields.
    pub optional: bool,
}

/// The fields of the result: the order and presence of a bare result (`PlanResult::bare`, no
/// route and no colony), which has none of the fields only some results have.
pub fn result_fields() -> Vec<Field> {
    fields_of(&bare())
}

/// The bare result of the first preset.
fn bare() -> PlanResult {
    let scenario: Scenario = presets::preset(presets::names()[0]).expect("every preset loads");
    PlanResult::bare(&scenario, "", 0, serde_json::Value::Null, 0.0)
}

/// The fields of a per-iteration row (`per_iteration`, and a live viewer's rows).
pub fn iteration_fields() -> Vec<Field> {
    fields_of(&IterationStats::default())
}

/// The fields of `value`, a struct, as serde writes them: each field serde writes or skips (for
/// this value), in order.
pub fn fields_of<T: Serialize>(value: &T) -> Vec<Field> {
    value
        .serialize(Recorder)
        .expect("a field list is read off a struct")
}

/// A serde serializer that takes a struct and records its fields' names, without their values.
struct Recorder;

/// What `Recorder` refuses: anything but a struct.
#[derive(Debug)]
struct NotAStruct;

impl fmt::Display for NotAStruct {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("only a struct has fields")
    }
}

impl std::error::Error for NotAStruct {}

impl ser::Error for NotAStruct {
    fn custom<T: fmt::Display>(_: T) -> Self {
        NotAStruct
    }
}

/// The fields recorded so far.
struct Fields(Vec<Field>);

impl ser::SerializeStruct for Fields {
    type Ok = Vec<Field>;
    type Error = NotAStruct;

    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        name: &'static str,
        _: &T,
    ) -> Result<(), NotAStruct> {
        self.0.push(Field {
            name,
            optional: false,
        });
        Ok(())
    }

    fn skip_field(&mut self, name: &'static str) -> Result<(), NotAStruct> {
        self.0.push(Field {
            name,
            optional: true,
        });
        Ok(())
    }

    fn end(self) -> Result<Vec<Field>, NotAStruct> {
        Ok(self.0)
    }
}

/// The serializer methods of anything but a struct: refused.
macro_rules! refuse {
    ($($name:ident($($arg:ty),*) -> $ok:ty;)*) => {
        $(fn $name(self, $(_: $arg),*) -> Result<$ok, NotAStruct> {
            Err(NotAStruct)
        })*
    };
}

impl ser::Serializer for Recorder {
    type Ok = Vec<Field>;
    type Error = NotAStruct;
    type SerializeSeq = Impossible<Vec<Field>, NotAStruct>;
    type SerializeTuple = Impossible<Vec<Field>, NotAStruct>;
    type SerializeTupleStruct = Impossible<Vec<Field>, NotAStruct>;
    type SerializeTupleVariant = Impossible<Vec<Field>, NotAStruct>;
    type SerializeMap = Impossible<Vec<Field>, NotAStruct>;
    type SerializeStruct = Fields;
    type SerializeStructVariant = Impossible<Vec<Field>, NotAStruct>;

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Fields, NotAStruct> {
        Ok(Fields(Vec::with_capacity(len)))
    }

    refuse! {
        serialize_bool(bool) -> Vec<Field>;
        serialize_i8(i8) -> Vec<Field>;
        serialize_i16(i16) -> Vec<Field>;
        serialize_i32(i32) -> Vec<Field>;
        serialize_i64(i64) -> Vec<Field>;
        serialize_u8(u8) -> Vec<Field>;
        serialize_u16(u16) -> Vec<Field>;
        serialize_u32(u32) -> Vec<Field>;
        serialize_u64(u64) -> Vec<Field>;
        serialize_f32(f32) -> Vec<Field>;
        serialize_f64(f64) -> Vec<Field>;
        serialize_char(char) -> Vec<Field>;
        serialize_str(&str) -> Vec<Field>;
        serialize_bytes(&[u8]) -> Vec<Field>;
        serialize_none() -> Vec<Field>;
        serialize_unit() -> Vec<Field>;
        serialize_unit_struct(&'static str) -> Vec<Field>;
        serialize_unit_variant(&'static str, u32, &'static str) -> Vec<Field>;
        serialize_seq(Option<usize>) -> Self::SerializeSeq;
        serialize_tuple(usize) -> Self::SerializeTuple;
        serialize_tuple_struct(&'static str, usize) -> Self::SerializeTupleStruct;
        serialize_tuple_variant(&'static str, u32, &'static str, usize)
            -> Self::SerializeTupleVariant;
        serialize_map(Option<usize>) -> Self::SerializeMap;
        serialize_struct_variant(&'static str, u32, &'static str, usize)
            -> Self::SerializeStructVariant;
    }

    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Vec<Field>, NotAStruct> {
        Err(NotAStruct)
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<Vec<Field>, NotAStruct> {
        value.serialize(self)
    }

    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Vec<Field>, NotAStruct> {
        Err(NotAStruct)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(fields: &[Field], optional: bool) -> Vec<&'static str> {
        fields
            .iter()
            .filter(|f| f.optional == optional)
            .map(|f| f.name)
            .collect()
    }

    /// The keys of `value`'s JSON object, sorted.
    fn keys(value: &impl Serialize) -> Vec<String> {
        match serde_json::to_value(value).unwrap() {
            serde_json::Value::Object(object) => object.keys().cloned().collect(),
            _ => panic!("not an object"),
        }
    }

    fn sorted(mut names: Vec<&'static str>) -> Vec<&'static str> {
        names.sort();
        names
    }

    #[test]
    fn result_fields_are_the_bare_results_keys_and_the_skipped_ones_optional() {
        let fields = result_fields();
        assert_eq!(sorted(names(&fields, false)), keys(&bare()));
        assert_eq!(fields[0].name, "scenario");
        assert_eq!(
            names(&fields, true),
            [
                "per_iteration_every",
                "optimal_length_km",
                "optimal_status",
                "optimality_gap",
                "optimal_detection",
                "detection_gap",
                "trajectory",
                "trajectory_length_km",
                "bound_length_km",
                "altitudes_m",
                "agl_m",
                "min_agl_m",
                "mean_agl_m",
                "masked_crossings",
                "clearance_violations",
                "climb_violations",
                "ceiling_violations",
            ]
        );
        // the fields serde never writes are none of the result's
        assert!(
            !fields
                .iter()
                .any(|f| f.name == "pheromone" || f.name == "metrics")
        );
    }

    #[test]
    fn iteration_fields_are_a_rows_keys_every_one_present() {
        let fields = iteration_fields();
        assert_eq!(
            sorted(names(&fields, false)),
            keys(&IterationStats::default())
        );
        assert!(names(&fields, true).is_empty());
        assert_eq!(fields[0].name, "iteration");
    }

    #[test]
    fn anything_but_a_struct_has_no_fields() {
        assert!(5_u32.serialize(Recorder).is_err());
        assert!(vec![1.0].serialize(Recorder).is_err());
    }
}
