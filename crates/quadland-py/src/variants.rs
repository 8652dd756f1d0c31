//! Every value of a core enum, read from the enum itself through its serde `Deserialize`
//! (the core's enums derive it), so that a variant added in the core becomes a member of
//! the Python enum with no edit here.
//!
//! A derived `Deserialize` for an enum calls `deserialize_enum(name, VARIANTS, visitor)`
//! with the list of its variant names. [`Walker`] is a deserializer that answers that call
//! by choosing one variant along a path of indices; a unit variant is a value, a newtype
//! variant (`Reason::Infeasible(InfeasibleReason)`) is walked into, one level deeper.
//! [`all_values`] walks every path depth-first. A variant that carries data which is not
//! an enum (a number, a struct) cannot be enumerated: it is reported in `unlisted`, never
//! guessed.

use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, Visitor};
use std::cell::{Cell, RefCell};
use std::fmt;

/// Why a walk stopped.
#[derive(Debug)]
enum Stop {
    /// The walk reached an enum deeper than its path: choose among this many variants.
    Choose(usize),
    /// The value is not a unit or newtype-of-enum variant.
    NotEnumerable(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Choose(n) => write!(f, "choose one of {n} variants"),
            Self::NotEnumerable(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Stop {}

impl de::Error for Stop {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self::NotEnumerable(msg.to_string())
    }
}

/// Deserializes the value selected by `path` (one variant index per enum level).
#[derive(Clone, Copy)]
struct Walker<'a> {
    path: &'a [usize],
    depth: &'a Cell<usize>,
    names: &'a RefCell<Vec<&'static str>>,
}

impl<'de> de::Deserializer<'de> for Walker<'_> {
    type Error = Stop;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
        Err(Stop::NotEnumerable(
            "carries data that is not an enum".into(),
        ))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Stop> {
        let d = self.depth.get();
        let Some(&i) = self.path.get(d) else {
            return Err(Stop::Choose(variants.len()));
        };
        let variant = variants
            .get(i)
            .copied()
            .ok_or_else(|| Stop::NotEnumerable("variant index out of range".into()))?;
        self.names.borrow_mut().push(variant);
        self.depth.set(d + 1);
        visitor.visit_enum(Access {
            variant,
            walker: self,
        })
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
        byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map struct
        identifier ignored_any
    }
}

struct Access<'a> {
    variant: &'static str,
    walker: Walker<'a>,
}

impl<'de, 'a> de::EnumAccess<'de> for Access<'a> {
    type Error = Stop;
    type Variant = Self;

    fn variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<(S::Value, Self), Stop> {
        let name: de::value::StrDeserializer<'_, Stop> = self.variant.into_deserializer();
        Ok((seed.deserialize(name)?, self))
    }
}

impl<'de> de::VariantAccess<'de> for Access<'_> {
    type Error = Stop;

    fn unit_variant(self) -> Result<(), Stop> {
        Ok(())
    }

    fn newtype_variant_seed<S: DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, Stop> {
        seed.deserialize(self.walker)
    }

    fn tuple_variant<V: Visitor<'de>>(self, _: usize, _: V) -> Result<V::Value, Stop> {
        Err(Stop::NotEnumerable("tuple variant".into()))
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Stop> {
        Err(Stop::NotEnumerable("struct variant".into()))
    }
}

/// Deeper than any enum of the core nests (a guard against a recursive type).
const MAX_DEPTH: usize = 8;

/// Every value of `T`: the values (with the variant names along their path, outermost
/// first) and the variants that could not be enumerated (`Outer::Inner: why`).
pub(crate) fn all_values<T: DeserializeOwned>() -> (Vec<(Vec<&'static str>, T)>, Vec<String>) {
    let mut values = Vec::new();
    let mut unlisted = Vec::new();
    let mut stack = vec![Vec::<usize>::new()];
    while let Some(path) = stack.pop() {
        let depth = Cell::new(0);
        let names = RefCell::new(Vec::new());
        let walker = Walker {
            path: &path,
            depth: &depth,
            names: &names,
        };
        match T::deserialize(walker) {
            Ok(v) => values.push((names.into_inner(), v)),
            Err(Stop::Choose(n)) if path.len() < MAX_DEPTH => {
                // Reversed so that the stack yields the variants in declaration order.
                for i in (0..n).rev() {
                    let mut p = path.clone();
                    p.push(i);
                    stack.push(p);
                }
            }
            Err(e) => unlisted.push(format!("{}: {e}", names.into_inner().join("::"))),
        }
    }
    (values, unlisted)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadland_core::{InfeasibleReason, Mode, Reason, Waiting};

    #[test]
    fn walks_nested_enums_in_order() {
        let (modes, gaps) = all_values::<Mode>();
        assert!(gaps.is_empty());
        assert_eq!(modes.first().map(|(_, m)| *m), Some(Mode::Hover));
        let (reasons, gaps) = all_values::<Reason>();
        assert!(gaps.is_empty(), "{gaps:?}");
        let (infeasible, _) = all_values::<InfeasibleReason>();
        for (_, r) in &infeasible {
            assert!(reasons.iter().any(|(_, x)| *x == Reason::Infeasible(*r)));
        }
        let (waiting, gaps) = all_values::<Waiting>();
        assert!(gaps.is_empty(), "{gaps:?}");
        assert!(waiting.iter().any(|(_, w)| *w == Waiting::NoMeasurements));
    }
}
