//! An `f64` in a checkpoint's JSON, exactly: written as the text of its shortest round-trip
//! decimal form (`"0.0003991126558205454"`) and read back with Rust's correctly rounded parser.
//! serde_json's own number parser is fast but not always correctly rounded (off by one unit in
//! the last place for some values), and a resumed run must continue from the very bits it saved.
//! Plain JSON numbers, as older checkpoints hold, are still read.

use serde::de::Error;
use serde::{Deserialize, Deserializer, Serializer};

/// Writes `x` as the text of its shortest round-trip form.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:?}"))
}

/// Reads a value written by [`serialize`], or a plain JSON number.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Text(String),
        Number(f64),
    }
    match Repr::deserialize(d)? {
        Repr::Text(t) => t
            .parse()
            .map_err(|e| D::Error::custom(format!("{t:?} is not a number: {e}"))),
        Repr::Number(x) => Ok(x),
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Holder(#[serde(with = "super")] f64);

    /// Values of a value normalizer's state, tiny, negative and huge ones come back bit for
    /// bit; a plain number is still read, and text that is not a number is refused.
    #[test]
    fn values_come_back_bit_for_bit() {
        for x in [
            0.000_399_112_655_820_545_35,
            0.005_972_210_895_783_638,
            1e-300,
            -2.5,
            f64::MAX,
        ] {
            let text = serde_json::to_string(&Holder(x)).unwrap();
            let back: Holder = serde_json::from_str(&text).unwrap();
            assert_eq!(back.0.to_bits(), x.to_bits(), "{text}");
        }
        let old: Holder = serde_json::from_str("0.25").unwrap();
        assert_eq!(old.0, 0.25);
        assert!(serde_json::from_str::<Holder>("\"abc\"").is_err());
    }
}
