//! Just enough protobuf decoding for reachlab's own messages (`/joint_states`,
//! `/reward`), whose encoder (`foxglove::Encode` derive) has no decoder.

/// One field's value, by wire type.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Value<'a> {
    /// Wire type 0 (value unused by reachlab's decoders).
    Varint,
    /// Wire type 1 (a `double`).
    Fixed64(f64),
    /// Wire type 2: a string, a nested message or a packed repeated field.
    Bytes(&'a [u8]),
    /// Wire type 5.
    Fixed32,
}

impl Value<'_> {
    /// The doubles in a `double` or `repeated double` (packed or not) field.
    pub fn doubles(self, out: &mut Vec<f64>) {
        match self {
            Value::Fixed64(x) => out.push(x),
            Value::Bytes(b) => out.extend(b.chunks_exact(8).map(double)),
            _ => {}
        }
    }

    /// The value of a `double` field (0 for another wire type).
    pub fn double(self) -> f64 {
        match self {
            Value::Fixed64(x) => x,
            _ => 0.0,
        }
    }
}

fn double(b: &[u8]) -> f64 {
    f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))
}

fn varint(data: &mut &[u8]) -> Option<u64> {
    let mut value = 0u64;
    for shift in (0..64).step_by(7) {
        let (&b, rest) = data.split_first()?;
        *data = rest;
        value |= u64::from(b & 0x7f) << shift;
        if b & 0x80 == 0 {
            return Some(value);
        }
    }
    None
}

fn take<'a>(data: &mut &'a [u8], n: usize) -> Option<&'a [u8]> {
    let (head, rest) = (data.get(..n)?, data.get(n..)?);
    *data = rest;
    Some(head)
}

/// Calls `f(field number, value)` for every field of a message in order; `None` if
/// the bytes are not a well-formed message.
pub(crate) fn for_each_field<'a>(mut data: &'a [u8], mut f: impl FnMut(u64, Value<'a>)) -> Option<()> {
    while !data.is_empty() {
        let key = varint(&mut data)?;
        let value = match key & 7 {
            0 => {
                varint(&mut data)?;
                Value::Varint
            }
            1 => Value::Fixed64(double(take(&mut data, 8)?)),
            2 => {
                let n = usize::try_from(varint(&mut data)?).ok()?;
                Value::Bytes(take(&mut data, n)?)
            }
            5 => {
                take(&mut data, 4)?;
                Value::Fixed32
            }
            _ => return None,
        };
        f(key >> 3, value);
    }
    Some(())
}
