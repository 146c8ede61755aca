//! The FMU-state calls: fmi2Get, Set and FreeFMUstate, fmi2SerializedFMUstateSize,
//! fmi2SerializeFMUstate and fmi2DeSerializeFMUstate, with own, freed, foreign and garbage
//! handles and with good, truncated, flipped, foreign and random bytes.
use super::*;
use std::ffi::c_char;
use suspension_fmu::abi::fmi2GetFMUstateTYPE;

impl World<'_> {
    /// The snapshot the instance in slot `k` holds under `handle` (never for NULL).
    fn held_state(&mut self, k: usize, handle: usize) -> Option<Snapshot> {
        (handle != 0)
            .then(|| self.shadow(k).holds(handle).cloned())
            .flatten()
    }

    /// fmi2GetFMUstate or fmi2FreeFMUstate (one C type) through a handle variable that holds the
    /// handle `arg` stands for (or through NULL): the status, the handle given and the one left.
    fn through_handle(
        &self,
        f: fmi2GetFMUstateTYPE,
        at: Site,
        arg: &StateArg,
        null_pointer: bool,
    ) -> (Status, usize, usize) {
        let mut handle = self.state_handle(arg) as *mut c_void;
        let given = handle as usize;
        // SAFETY: the pointer is NULL or points to a handle variable.
        let status = raw(unsafe { f(at.c, out_or_null(&mut handle, null_pointer)) });
        (status, given, handle as usize)
    }

    pub(super) fn get_fmu_state(
        &mut self,
        at: Site,
        into: &StateArg,
        null_pointer: bool,
    ) -> Result<Status, String> {
        let (status, given, got) =
            self.through_handle(self.api().get_fmu_state, at, into, null_pointer);
        if !at.allowed {
            return refused(status);
        }
        if null_pointer {
            expect(status, &[Status::Error], "fmi2GetFMUstate(NULL)")?;
            return Ok(status);
        }
        expect(status, &[Status::Ok], "fmi2GetFMUstate")?;
        let shadow = self.shadow(at.live());
        let owned = shadow.holds(given).is_some() && given != 0;
        if got == 0 || (owned && got != given) || (!owned && shadow.holds(got).is_some()) {
            return fail(format!(
                "fmi2GetFMUstate into {given:#x} gave {got:#x} (own: {owned})"
            ));
        }
        let snapshot = shadow.now.clone();
        shadow.states.retain(|(h, _)| *h != got);
        shadow.states.push((got, snapshot));
        self.seen.push(got);
        Ok(status)
    }

    pub(super) fn set_fmu_state(&mut self, at: Site, state: &StateArg) -> Result<Status, String> {
        let handle = self.state_handle(state);
        // SAFETY: a handle value; the FMU must check it.
        let status = raw(unsafe { (self.api().set_fmu_state)(at.c, handle as *mut c_void) });
        if !at.allowed {
            return refused(status);
        }
        let k = at.live();
        match self.held_state(k, handle) {
            Some(snapshot) => {
                expect(status, &[Status::Ok], "fmi2SetFMUstate of an own state")?;
                self.shadow(k).now = snapshot;
            }
            None => expect(
                status,
                &[Status::Error],
                "fmi2SetFMUstate of a foreign state",
            )?,
        }
        Ok(status)
    }

    pub(super) fn free_fmu_state(
        &mut self,
        at: Site,
        state: &StateArg,
        null_pointer: bool,
    ) -> Result<Status, String> {
        let (status, given, left) =
            self.through_handle(self.api().free_fmu_state, at, state, null_pointer);
        if !at.allowed {
            return refused(status);
        }
        let shadow = self.shadow(at.live());
        if null_pointer {
            expect(status, &[Status::Error], "fmi2FreeFMUstate(NULL)")?;
        } else if given == 0 {
            expect(status, &[Status::Ok], "fmi2FreeFMUstate of a NULL state")?;
        } else if shadow.holds(given).is_some() {
            expect(status, &[Status::Ok], "fmi2FreeFMUstate of an own state")?;
            if left != 0 {
                return fail("fmi2FreeFMUstate did not set the handle to NULL".into());
            }
            shadow.states.retain(|(h, _)| *h != given);
        } else {
            expect(
                status,
                &[Status::Error],
                "fmi2FreeFMUstate of a foreign state",
            )?;
        }
        Ok(status)
    }

    pub(super) fn serialized_size(
        &mut self,
        at: Site,
        state: &StateArg,
        null_size: bool,
    ) -> Result<Status, String> {
        let handle = self.state_handle(state);
        let mut size = 0usize;
        // SAFETY: the pointer is NULL or points to a size_t.
        let status = raw(unsafe {
            (self.api().serialized_fmu_state_size)(
                at.c,
                handle as *mut c_void,
                out_or_null(&mut size, null_size),
            )
        });
        if !at.allowed {
            return refused(status);
        }
        let own = self.held_state(at.live(), handle).is_some();
        let want = if own && !null_size {
            Status::Ok
        } else {
            Status::Error
        };
        expect(status, &[want], "fmi2SerializedFMUstateSize")?;
        if status == Status::Ok && size == 0 {
            return fail("a serialized state of 0 bytes".into());
        }
        Ok(status)
    }

    pub(super) fn serialize(
        &mut self,
        at: Site,
        state: &StateArg,
        buffer: &BufferArg,
    ) -> Result<Status, String> {
        let handle = self.state_handle(state);
        let mut size = 0usize;
        if matches!(
            buffer,
            BufferArg::Exact | BufferArg::Short | BufferArg::Large
        ) {
            // SAFETY: size is a valid size_t.
            let s = raw(unsafe {
                (self.api().serialized_fmu_state_size)(at.c, handle as *mut c_void, &mut size)
            });
            self.calls += 1;
            let own = at.allowed && self.held_state(at.live(), handle).is_some();
            expect(
                s,
                &[if own { Status::Ok } else { Status::Error }],
                "size first",
            )?;
        }
        let capacity = match buffer {
            BufferArg::Exact => size,
            BufferArg::Short => size.saturating_sub(1),
            BufferArg::Large | BufferArg::Null => 1 << 20,
        };
        let mut bytes = vec![0u8; capacity.max(1)];
        let out: *mut c_char = out_array_or_null(&mut bytes, *buffer == BufferArg::Null).cast();
        // SAFETY: out is NULL or has `capacity` bytes.
        let status = raw(unsafe {
            (self.api().serialize_fmu_state)(at.c, handle as *mut c_void, out, capacity)
        });
        if !at.allowed {
            return refused(status);
        }
        let k = at.live();
        let fits = match buffer {
            BufferArg::Exact | BufferArg::Large => size > 0,
            BufferArg::Short | BufferArg::Null => false,
        };
        match self.held_state(k, handle).filter(|_| fits) {
            Some(snapshot) => {
                expect(status, &[Status::Ok], "fmi2SerializeFMUstate")?;
                bytes.truncate(size);
                let model = self.shadow(k).model;
                self.blobs.push(Blob {
                    bytes,
                    model,
                    snapshot,
                });
            }
            None => expect(status, &[Status::Error], "fmi2SerializeFMUstate refused")?,
        }
        Ok(status)
    }

    pub(super) fn deserialize(
        &mut self,
        at: Site,
        bytes: &BytesArg,
        into: &StateArg,
        null_pointer: bool,
    ) -> Result<Status, String> {
        let (data, valid) = self.resolve_bytes(bytes);
        let mut handle = self.state_handle(into) as *mut c_void;
        let given = handle as usize;
        let (pointer, size) = match (&data, bytes) {
            (_, BytesArg::Null(n)) => (std::ptr::null(), usize::from(*n)),
            (Some(d), _) => (d.as_ptr(), d.len()),
            (None, _) => (std::ptr::null(), 0),
        };
        // SAFETY: pointer has `size` bytes (or is NULL); the out-pointer is NULL or a handle variable.
        let status = raw(unsafe {
            (self.api().deserialize_fmu_state)(
                at.c,
                pointer.cast(),
                size,
                out_or_null(&mut handle, null_pointer),
            )
        });
        if !at.allowed {
            return refused(status);
        }
        let k = at.live();
        let model = self.shadow(k).model;
        match valid.filter(|(m, _)| *m == model && !null_pointer) {
            Some((_, snapshot)) => {
                expect(
                    status,
                    &[Status::Ok],
                    "fmi2DeSerializeFMUstate of a good state",
                )?;
                let got = handle as usize;
                let shadow = self.shadow(k);
                let owned = given != 0 && shadow.holds(given).is_some();
                if got == 0 || (owned && got != given) {
                    return fail(format!("deserialized into {given:#x}: got {got:#x}"));
                }
                shadow.states.retain(|(h, _)| *h != got);
                shadow.states.push((got, snapshot));
                self.seen.push(got);
            }
            None => expect(
                status,
                &[Status::Error],
                "fmi2DeSerializeFMUstate of bad bytes",
            )?,
        }
        Ok(status)
    }

    /// The bytes a [`BytesArg`] stands for, and the model and state they hold if they are a
    /// state some instance serialized.
    fn resolve_bytes(&self, arg: &BytesArg) -> (Option<Vec<u8>>, Option<(usize, Snapshot)>) {
        let pick = |k: u8| self.blobs.get(usize::from(k) % self.blobs.len().max(1));
        match arg {
            BytesArg::Serialized(k) => match pick(*k) {
                Some(b) => (Some(b.bytes.clone()), Some((b.model, b.snapshot.clone()))),
                None => (Some(Vec::new()), None),
            },
            BytesArg::Truncated(k, f) => (
                pick(*k).map(|b| b.bytes[..(b.bytes.len() as f64 * f) as usize].to_vec()),
                None,
            ),
            BytesArg::Flipped(k, at, x) => (
                pick(*k).map(|b| {
                    let mut bytes = b.bytes.clone();
                    let i = usize::from(*at) % bytes.len();
                    bytes[i] ^= x;
                    bytes
                }),
                None,
            ),
            BytesArg::Foreign => match self.foreign() {
                Some(f) => (Some(f.blob.clone()), Some((f.model, f.snapshot.clone()))),
                None => (Some(Vec::new()), None),
            },
            BytesArg::Random(bytes) => (Some(bytes.clone()), None),
            BytesArg::Empty | BytesArg::Null(_) => (Some(Vec::new()), None),
        }
    }
}
