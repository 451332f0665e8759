//! Integers as JSON Schema counts them: a JSON number with a zero fraction
//! (`20.0`) is the integer 20. serde reads `20.0` as a float and refuses it
//! where an integer is expected; these deserialisers take it.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};

/// Reads an optional non-negative integer that fits `T`, written `20` or `20.0`.
pub fn option<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: TryFrom<u64>,
{
    d.deserialize_option(OptionVisitor(std::marker::PhantomData))
}

struct OptionVisitor<T>(std::marker::PhantomData<T>);

impl<'de, T: TryFrom<u64>> Visitor<'de> for OptionVisitor<T> {
    type Value = Option<T>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a non-negative integer")
    }

    fn visit_none<E: de::Error>(self) -> Result<Option<T>, E> {
        Ok(None)
    }

    fn visit_unit<E: de::Error>(self) -> Result<Option<T>, E> {
        Ok(None)
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Option<T>, D::Error> {
        d.deserialize_any(IntegerVisitor(std::marker::PhantomData)).map(Some)
    }
}

struct IntegerVisitor<T>(std::marker::PhantomData<T>);

/// 2⁶⁴ as a float: the first float above `u64::MAX`.
const TWO_POW_64: f64 = 18_446_744_073_709_551_616.0;

impl<T: TryFrom<u64>> IntegerVisitor<T> {
    fn fit<E: de::Error>(x: u64) -> Result<T, E> {
        T::try_from(x).map_err(|_| E::custom(format!("{x} is too large")))
    }
}

impl<'de, T: TryFrom<u64>> Visitor<'de> for IntegerVisitor<T> {
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a non-negative integer")
    }

    fn visit_u64<E: de::Error>(self, x: u64) -> Result<T, E> {
        Self::fit(x)
    }

    fn visit_i64<E: de::Error>(self, x: i64) -> Result<T, E> {
        match u64::try_from(x) {
            Ok(x) => Self::fit(x),
            Err(_) => Err(E::invalid_value(de::Unexpected::Signed(x), &self)),
        }
    }

    fn visit_f64<E: de::Error>(self, x: f64) -> Result<T, E> {
        if x.fract() == 0.0 && (0.0..TWO_POW_64).contains(&x) {
            Self::fit(x as u64)
        } else {
            Err(E::invalid_value(de::Unexpected::Float(x), &self))
        }
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq)]
    struct Wanted {
        #[serde(default, deserialize_with = "super::option")]
        n: Option<usize>,
        #[serde(default, deserialize_with = "super::option")]
        small: Option<u32>,
    }

    fn read(text: &str) -> Result<Wanted, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    #[test]
    fn integral_floats_are_integers_and_the_rest_is_refused() {
        assert_eq!(read(r#"{"n": 20.0}"#), Ok(Wanted { n: Some(20), small: None }));
        assert_eq!(read(r#"{"n": 20, "small": 1e3}"#), Ok(Wanted { n: Some(20), small: Some(1000) }));
        assert_eq!(read(r#"{"n": null}"#), Ok(Wanted { n: None, small: None }));
        assert_eq!(read("{}"), Ok(Wanted { n: None, small: None }));
        for bad in [r#"{"n": 20.5}"#, r#"{"n": -1}"#, r#"{"n": "20"}"#, r#"{"n": 1e300}"#, r#"{"small": 4294967296}"#] {
            let e = read(bad).unwrap_err();
            assert!(!e.contains("usize") && !e.contains("u32"), "{bad}: {e}");
        }
        assert_eq!(
            serde_json::from_str::<Wanted>(r#"{"n": 18446744073709551615}"#).ok().and_then(|w| w.n),
            usize::try_from(u64::MAX).ok()
        );
    }
}
