//! The DataFlash binary format, as ArduPilot's AP_Logger writes it and pymavlink's DFReader
//! reads it: each record is 0xA3 0x95, the message id, then its fields packed little-endian
//! with no padding, as the message's FMT row describes them. Pure and deterministic.
//!
//! Values are given in the unit the message's FMTU row names: a field whose format character
//! carries a scale (`c` `C` `e` `E`: ×100, `L`: ×10⁷) is stored scaled by it; any other number
//! is stored divided by its FMTU multiplier (so `GMS`, an `I` with multiplier `C`, is given in
//! seconds and stored in milliseconds), rounded and saturated for integer formats.

use super::catalogue::{self, FMT, FMTU, MULT, MessageDef, UNIT};
pub use super::catalogue::{HEADER_LEN, field_size};

/// The two sync bytes every record starts with (then the message id).
pub const HEAD_BYTE1: u8 = 0xA3;
pub const HEAD_BYTE2: u8 = 0x95;

/// One field's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Field<'a> {
    /// A quantity in its FMTU unit (scaled into the format's storage).
    Num(f64),
    /// A count, an id, a bit mask or a time in µs: stored as it is (saturated).
    Int(i64),
    /// Text for `n`, `N` and `Z` (cut at the field's size, on a character boundary).
    Text(&'a str),
}

/// A record that does not match its message's format: a defect in the caller.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("{name}: {given} fields for a format of {wanted}")]
    Count {
        name: &'static str,
        given: usize,
        wanted: usize,
    },
    #[error("{name}: field {index} ({format}) cannot hold {kind}")]
    Kind {
        name: &'static str,
        index: usize,
        format: char,
        kind: &'static str,
    },
}

/// Appends one record of `def` to `out`; on an error `out` is unchanged.
pub fn encode(out: &mut Vec<u8>, def: &MessageDef, fields: &[Field]) -> Result<(), EncodeError> {
    let format = def.format.as_bytes();
    if fields.len() != format.len() {
        return Err(EncodeError::Count {
            name: def.name,
            given: fields.len(),
            wanted: format.len(),
        });
    }
    let start = out.len();
    out.extend_from_slice(&[HEAD_BYTE1, HEAD_BYTE2, def.id]);
    for (index, (&c, field)) in format.iter().zip(fields).enumerate() {
        let mult = def.mults.as_bytes()[index];
        if let Err(kind) = put(out, c, mult, field) {
            out.truncate(start);
            return Err(EncodeError::Kind {
                name: def.name,
                index,
                format: c as char,
                kind,
            });
        }
    }
    debug_assert_eq!(out.len() - start, def.record_len(), "{}", def.name);
    Ok(())
}

/// One field; Err names what the value was when the format cannot take it.
fn put(out: &mut Vec<u8>, c: u8, mult: u8, field: &Field) -> Result<(), &'static str> {
    match (c, field) {
        (b'n' | b'N' | b'Z', Field::Text(text)) => {
            put_text(out, text, field_size(c));
            Ok(())
        }
        (b'n' | b'N' | b'Z' | b'a', Field::Num(_) | Field::Int(_)) => Err("a number"),
        (_, Field::Text(_)) => Err("text"),
        (b'f', value) => {
            out.extend_from_slice(&(scaled(c, mult, value) as f32).to_le_bytes());
            Ok(())
        }
        (b'd', value) => {
            out.extend_from_slice(&scaled(c, mult, value).to_le_bytes());
            Ok(())
        }
        (_, Field::Int(n)) => {
            put_integer(out, c, *n as f64);
            Ok(())
        }
        (_, value) => {
            put_integer(out, c, scaled(c, mult, value).round());
            Ok(())
        }
    }
}

/// The stored value of a number (integers are stored as given).
fn scaled(c: u8, mult: u8, field: &Field) -> f64 {
    match *field {
        Field::Int(n) => n as f64,
        Field::Num(x) => match c {
            b'c' | b'C' | b'e' | b'E' => x * 100.0,
            b'L' => x * 1e7,
            _ => x / catalogue::multiplier(mult).unwrap_or(1.0),
        },
        Field::Text(_) => f64::NAN,
    }
}

/// An integer field, saturated to its type (NaN is stored as 0).
fn put_integer(out: &mut Vec<u8>, c: u8, x: f64) {
    match c {
        b'b' => out.push((x as i8) as u8),
        b'B' | b'M' => out.push(x as u8),
        b'h' | b'c' => out.extend_from_slice(&(x as i16).to_le_bytes()),
        b'H' | b'C' => out.extend_from_slice(&(x as u16).to_le_bytes()),
        b'i' | b'e' | b'L' => out.extend_from_slice(&(x as i32).to_le_bytes()),
        b'I' | b'E' => out.extend_from_slice(&(x as u32).to_le_bytes()),
        b'q' => out.extend_from_slice(&(x as i64).to_le_bytes()),
        b'Q' => out.extend_from_slice(&(x as u64).to_le_bytes()),
        _ => unreachable!("every format character is a text, a float or an integer"),
    }
}

fn put_text(out: &mut Vec<u8>, text: &str, size: usize) {
    let mut end = text.len().min(size);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    out.extend_from_slice(&text.as_bytes()[..end]);
    out.resize(out.len() + size - end, 0);
}

/// What a log starts with: a FMT row for every message (FMT's own first), the UNIT and MULT
/// rows, then a FMTU row per message, so that readers know every field's unit and multiplier.
pub fn write_header(out: &mut Vec<u8>, messages: &[MessageDef], time_us: u64) {
    let t = Field::Int(time_us as i64);
    let mut emit = |def: &MessageDef, fields: &[Field]| {
        encode(out, def, fields).expect("the header's rows match their formats");
    };
    for m in messages {
        emit(
            &FMT,
            &[
                Field::Int(i64::from(m.id)),
                Field::Int(m.record_len() as i64),
                Field::Text(m.name),
                Field::Text(m.format),
                Field::Text(m.labels),
            ],
        );
    }
    for &(id, label) in catalogue::UNITS {
        emit(&UNIT, &[t, Field::Int(id as i64), Field::Text(label)]);
    }
    for &(id, value) in catalogue::MULTIPLIERS {
        emit(&MULT, &[t, Field::Int(id as i64), Field::Num(value)]);
    }
    for m in messages {
        emit(
            &FMTU,
            &[
                t,
                Field::Int(i64::from(m.id)),
                Field::Text(m.units),
                Field::Text(m.mults),
            ],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataflash::catalogue::{ATT, GPS, MESSAGES, MSG};

    #[test]
    fn a_record_is_the_header_then_its_fields_little_endian() {
        let mut out = Vec::new();
        let fields = [
            Field::Int(1_234_567),
            Field::Num(1.5),
            Field::Num(-2.0),
            Field::Num(0.0),
            Field::Num(0.25),
            Field::Num(10.0),
            Field::Num(350.0),
            Field::Int(3),
        ];
        encode(&mut out, &ATT, &fields).unwrap();
        assert_eq!(out.len(), ATT.record_len());
        assert_eq!(&out[..3], &[0xA3, 0x95, ATT.id]);
        assert_eq!(&out[3..11], &1_234_567u64.to_le_bytes());
        assert_eq!(&out[11..15], &1.5f32.to_le_bytes());
        assert_eq!(out[out.len() - 1], 3);
    }

    #[test]
    fn scaled_formats_store_hundredths_and_degrees_times_ten_million() {
        let mut out = Vec::new();
        let fields = [
            Field::Int(0),
            Field::Int(0),
            Field::Int(3),
            Field::Num(1.5), // GMS: s, stored in ms
            Field::Int(2300),
            Field::Int(10),
            Field::Num(1.21), // HDop (c)
            Field::Num(-35.3632621),
            Field::Num(149.1652374),
            Field::Num(584.07), // Alt (e): m, stored in cm
            Field::Num(1.0),
            Field::Num(90.0),
            Field::Num(-0.5),
            Field::Num(0.0),
            Field::Int(1),
        ];
        encode(&mut out, &GPS, &fields).unwrap();
        let at = |o: usize, n: usize| &out[3 + o..3 + o + n];
        assert_eq!(at(10, 4), &1500u32.to_le_bytes());
        assert_eq!(at(17, 2), &121i16.to_le_bytes());
        assert_eq!(at(19, 4), &(-353_632_621i32).to_le_bytes());
        assert_eq!(at(23, 4), &1_491_652_374i32.to_le_bytes());
        assert_eq!(at(27, 4), &58_407i32.to_le_bytes());
    }

    #[test]
    fn integers_saturate_and_text_is_cut_and_padded() {
        let mut out = Vec::new();
        let long = "é".repeat(40); // 80 bytes: cut at 64, on a character boundary
        encode(&mut out, &MSG, &[Field::Int(-5), Field::Text(&long)]).unwrap();
        assert_eq!(
            &out[3..11],
            &0u64.to_le_bytes(),
            "a negative time saturates to 0"
        );
        assert_eq!(&out[11..75], &long.as_bytes()[..64]);
        let mut out = Vec::new();
        encode(&mut out, &MSG, &[Field::Int(7), Field::Text("hi")]).unwrap();
        assert_eq!(&out[11..13], b"hi");
        assert!(out[13..75].iter().all(|&b| b == 0));
    }

    #[test]
    fn a_mismatched_record_is_refused_and_leaves_nothing() {
        let mut out = vec![1, 2];
        let e = encode(&mut out, &MSG, &[Field::Int(0)]).unwrap_err();
        assert!(
            matches!(
                e,
                EncodeError::Count {
                    given: 1,
                    wanted: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = encode(&mut out, &MSG, &[Field::Text("x"), Field::Text("y")]).unwrap_err();
        assert!(matches!(e, EncodeError::Kind { index: 0, .. }), "{e}");
        let e = encode(&mut out, &MSG, &[Field::Int(0), Field::Num(1.0)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("MSG: field 1 (Z) cannot hold a number"),
            "{e}"
        );
        assert_eq!(out, vec![1, 2]);
    }

    #[test]
    fn the_header_describes_every_message_then_units_then_fmtu() {
        let mut out = Vec::new();
        write_header(&mut out, MESSAGES, 42);
        let units = catalogue::UNITS.len() * UNIT.record_len();
        let mults = catalogue::MULTIPLIERS.len() * MULT.record_len();
        let fmts = MESSAGES.len() * FMT.record_len();
        assert_eq!(
            out.len(),
            fmts + units + mults + MESSAGES.len() * FMTU.record_len()
        );
        // FMT's own row first: type 128, length 89, name "FMT".
        assert_eq!(&out[..6], &[0xA3, 0x95, 128, 128, 89, b'F']);
        assert_eq!(out[fmts + 2], UNIT.id);
        assert_eq!(out[fmts + units + 2], MULT.id);
        assert_eq!(out[fmts + units + mults + 2], FMTU.id);
    }
}
