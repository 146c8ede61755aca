//! The byte format of a serialized FMU state:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `SFMUSTAT` |
//! | 4 | format version (little endian) |
//! | 8 + n | length and UTF-8 text of the model GUID |
//! | 8 + m | length and bytes of the payload (instance and model state) |
//! | 8 | FNV-1a 64 checksum of everything before it |
//!
//! Truncated, corrupted or foreign bytes are rejected before anything is restored.

const MAGIC: &[u8; 8] = b"SFMUSTAT";
pub const FORMAT_VERSION: u32 = 1;

/// Why bytes are not a state of this model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FrameError {
    Truncated { needed: usize, available: usize },
    NotAState,
    UnsupportedVersion { found: u32 },
    ForeignModel { found: String },
    ChecksumMismatch,
    TrailingBytes { count: usize },
}

impl std::fmt::Display for FrameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FrameError::Truncated { needed, available } => {
                write!(
                    f,
                    "truncated serialized state: {needed} bytes needed, {available} given"
                )
            }
            FrameError::NotAState => write!(
                f,
                "the bytes are not a serialized FMU state of suspension-fmu"
            ),
            FrameError::UnsupportedVersion { found } => {
                write!(
                    f,
                    "serialized state format version {found} (this FMU reads version {FORMAT_VERSION})"
                )
            }
            FrameError::ForeignModel { found } => {
                write!(f, "the state belongs to another model (GUID {found})")
            }
            FrameError::ChecksumMismatch => {
                write!(f, "the serialized state is corrupted (checksum mismatch)")
            }
            FrameError::TrailingBytes { count } => {
                write!(f, "{count} unexpected bytes after the serialized state")
            }
        }
    }
}

/// FNV-1a, 64 bit: small, dependency-free, and catches any single corrupted byte.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Frames `payload` as a state of the model `guid`.
pub fn frame(guid: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 44);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u64).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Checks the frame and returns the payload.
pub fn unframe<'a>(guid: &str, bytes: &'a [u8]) -> Result<&'a [u8], FrameError> {
    let mut cursor = Cursor { bytes, pos: 0 };
    if cursor.take(8)? != MAGIC {
        return Err(FrameError::NotAState);
    }
    let version = u32::from_le_bytes(
        cursor
            .take(4)?
            .try_into()
            .map_err(|_| FrameError::NotAState)?,
    );
    if version != FORMAT_VERSION {
        return Err(FrameError::UnsupportedVersion { found: version });
    }
    let guid_len = cursor.length()?;
    let found_guid = cursor.take(guid_len)?;
    let payload_len = cursor.length()?;
    let payload = cursor.take(payload_len)?;
    let body_end = cursor.pos;
    let stored = u64::from_le_bytes(
        cursor
            .take(8)?
            .try_into()
            .map_err(|_| FrameError::NotAState)?,
    );
    if stored != checksum(&bytes[..body_end]) {
        return Err(FrameError::ChecksumMismatch);
    }
    if found_guid != guid.as_bytes() {
        return Err(FrameError::ForeignModel {
            found: String::from_utf8_lossy(found_guid).into_owned(),
        });
    }
    if cursor.pos != bytes.len() {
        return Err(FrameError::TrailingBytes {
            count: bytes.len() - cursor.pos,
        });
    }
    Ok(payload)
}

struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], FrameError> {
        let available = self.bytes.len() - self.pos;
        if n > available {
            return Err(FrameError::Truncated {
                needed: self.pos.saturating_add(n),
                available: self.bytes.len(),
            });
        }
        let slice = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(slice)
    }

    fn length(&mut self) -> Result<usize, FrameError> {
        let raw = u64::from_le_bytes(
            self.take(8)?
                .try_into()
                .map_err(|_| FrameError::NotAState)?,
        );
        usize::try_from(raw).map_err(|_| FrameError::NotAState)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{test}";

    #[test]
    fn round_trip() {
        let framed = frame(GUID, b"payload");
        assert_eq!(unframe(GUID, &framed), Ok(&b"payload"[..]));
    }

    #[test]
    fn every_truncation_and_every_flipped_byte_is_rejected() {
        let framed = frame(GUID, b"some payload bytes");
        for len in 0..framed.len() {
            assert!(unframe(GUID, &framed[..len]).is_err(), "truncated to {len}");
        }
        for i in 0..framed.len() {
            let mut bad = framed.clone();
            bad[i] ^= 0x5a;
            assert!(unframe(GUID, &bad).is_err(), "byte {i} flipped");
        }
    }

    #[test]
    fn foreign_and_padded_states_are_rejected() {
        let framed = frame("{other}", b"x");
        assert_eq!(
            unframe(GUID, &framed),
            Err(FrameError::ForeignModel {
                found: "{other}".into()
            })
        );
        let mut padded = frame(GUID, b"x");
        padded.push(0);
        assert!(unframe(GUID, &padded).is_err());
        assert_eq!(
            unframe(GUID, b"not a state at all"),
            Err(FrameError::NotAState)
        );
    }

    #[test]
    fn rejections_say_what_is_wrong() {
        let cases = [
            (
                FrameError::Truncated {
                    needed: 20,
                    available: 3,
                },
                "truncated serialized state: 20 bytes needed, 3 given",
            ),
            (FrameError::UnsupportedVersion { found: 9 }, "version 9"),
            (
                FrameError::ForeignModel {
                    found: "{other}".into(),
                },
                "another model (GUID {other})",
            ),
            (FrameError::ChecksumMismatch, "checksum mismatch"),
            (FrameError::TrailingBytes { count: 4 }, "4 unexpected bytes"),
            (FrameError::NotAState, "not a serialized FMU state"),
        ];
        for (error, says) in cases {
            assert!(error.to_string().contains(says), "{error}");
        }
    }

    #[test]
    fn rejections_name_the_sizes() {
        let framed = frame(GUID, b"abc");
        // 8 magic + 4 version + 8 + 6 GUID + 8 + 3 payload + 8 checksum = 45 bytes.
        assert_eq!(framed.len(), 45);
        assert_eq!(
            unframe(GUID, &framed[..5]),
            Err(FrameError::Truncated {
                needed: 8,
                available: 5
            })
        );
        // Cut inside the payload: the payload ends at byte 37.
        assert_eq!(
            unframe(GUID, &framed[..35]),
            Err(FrameError::Truncated {
                needed: 37,
                available: 35
            })
        );
        let mut padded = framed.clone();
        padded.extend([0, 0]);
        assert_eq!(
            unframe(GUID, &padded),
            Err(FrameError::TrailingBytes { count: 2 })
        );
        let mut future = framed;
        future[8] = 2;
        assert_eq!(
            unframe(GUID, &future),
            Err(FrameError::UnsupportedVersion { found: 2 })
        );
    }
}
