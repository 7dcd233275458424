//! The CDR encoding of ROS 2 messages: a 4-byte encapsulation header (byte order) before the
//! serde-encoded fields, which `cdr-encoding` aligns from the header's end as ROS 2 does.

// `cdr-encoding` takes its byte order as a `byteorder` type.
use byteorder::{BigEndian, LittleEndian};
use serde::{Deserialize, Serialize};

/// Plain CDR, little-endian: what ROS 2 writes on every common machine.
const CDR_LE: [u8; 4] = [0, 1, 0, 0];

/// Decodes a message, either byte order; trailing bytes are allowed (ROS 2 pads to 4).
pub fn decode<'de, T: Deserialize<'de>>(data: &'de [u8]) -> Result<T, String> {
    let Some((head, body)) = data.split_first_chunk::<4>() else {
        return Err(format!("{} bytes, shorter than the CDR header", data.len()));
    };
    let decoded = match head[..2] {
        [0, 1] => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        [0, 0] => cdr_encoding::from_bytes::<T, BigEndian>(body),
        _ => {
            return Err(format!(
                "encapsulation {:02x}{:02x} is not plain CDR (expected 0001 or 0000)",
                head[0], head[1]
            ));
        }
    };
    decoded.map(|(m, _)| m).map_err(|e| e.to_string())
}

/// Encodes a message as little-endian CDR with its header.
pub fn encode<T: Serialize>(msg: &T) -> Vec<u8> {
    let mut out = CDR_LE.to_vec();
    // Serialising the message structs of this module into memory cannot fail: no maps, no
    // unsupported types, no I/O.
    out.extend(cdr_encoding::to_vec::<T, LittleEndian>(msg).unwrap_or_default());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::msgs::{Header, PoseStamped, Time};

    #[test]
    fn a_message_round_trips() {
        let m = PoseStamped {
            header: Header {
                stamp: Time { sec: 7, nanosec: 9 },
                frame_id: "odom".into(),
            },
            ..PoseStamped::default()
        };
        let bytes = encode(&m);
        // The encapsulation header 4, then from its end: stamp 8, string length 4 and "odom\0"
        // 5, padded to 24 for the doubles' 8-byte alignment, 7 doubles.
        assert_eq!(bytes.len(), 4 + 24 + 56);
        assert_eq!(decode::<PoseStamped>(&bytes), Ok(m));
    }

    #[test]
    fn damage_is_an_error_not_a_panic() {
        let bytes = encode(&PoseStamped::default());
        for cut in 0..bytes.len() {
            let _ = decode::<PoseStamped>(&bytes[..cut]);
        }
        let mut long = bytes.clone();
        // A string length of 4 GB.
        long[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode::<PoseStamped>(&long).is_err());
    }
}
