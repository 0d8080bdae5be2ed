//! FMU states: in-memory snapshots of an instance, and their serialized form.
//!
//! The serialized form is versioned and self-checking, so that a state saved in one process can
//! be restored in another, and a truncated, corrupted or foreign buffer is refused:
//!
//! ```text
//! magic "LGSFMUST" | format version u32 | model identifier (u16 length, bytes)
//! | GUID (u16 length, bytes) | slave state u8 | flags u8 | time, start time, stop time,
//! last successful time (f64) | value count u32, values (f64) | internal count u32,
//! internal (f64) | FNV-1a-64 checksum of everything before it (u64)
//! ```
//! All numbers little-endian.

use crate::core::Core;
use crate::fnv::fnv1a64;
use crate::{Interface, Model, SlaveState};

const MAGIC: &[u8; 8] = b"LGSFMUST";
const VERSION: u32 = 1;
const STOP_DEFINED: u8 = 1;
const NEEDS_CONFIGURE: u8 = 2;
const OUTPUTS_STALE: u8 = 4;
/// A state of a model-exchange instance.
const MODEL_EXCHANGE: u8 = 8;

/// A saved instance state, what an fmi2FMUstate points to (owned by the instance that made it).
pub struct Snapshot<M: Model> {
    pub core: Core<M>,
}

fn state_code(s: SlaveState) -> u8 {
    match s {
        SlaveState::Instantiated => 0,
        SlaveState::InitializationMode => 1,
        SlaveState::StepComplete => 2,
        SlaveState::StepFailed => 3,
        SlaveState::Terminated => 4,
        SlaveState::Fatal => 5,
        SlaveState::EventMode => 6,
        SlaveState::ContinuousTimeMode => 7,
    }
}

fn state_of(code: u8) -> Option<SlaveState> {
    Some(match code {
        0 => SlaveState::Instantiated,
        1 => SlaveState::InitializationMode,
        2 => SlaveState::StepComplete,
        3 => SlaveState::StepFailed,
        4 => SlaveState::Terminated,
        6 => SlaveState::EventMode,
        7 => SlaveState::ContinuousTimeMode,
        _ => return None,
    })
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u16).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn put_f64s(out: &mut Vec<u8>, xs: &[f64]) {
    out.extend_from_slice(&(xs.len() as u32).to_le_bytes());
    for x in xs {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// The serialized bytes of `core`.
pub fn serialize<M: Model>(core: &Core<M>) -> Vec<u8> {
    let info = M::info();
    let mut out = Vec::with_capacity(128 + 8 * core.model.values().len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    put_str(&mut out, info.description.model_identifier);
    put_str(&mut out, &info.guid);
    out.push(state_code(core.state));
    let mut flags = 0;
    if core.stop_time.is_some() {
        flags |= STOP_DEFINED;
    }
    if core.needs_configure {
        flags |= NEEDS_CONFIGURE;
    }
    if core.outputs_stale {
        flags |= OUTPUTS_STALE;
    }
    if core.interface == Interface::ModelExchange {
        flags |= MODEL_EXCHANGE;
    }
    out.push(flags);
    for x in [
        core.time,
        core.start_time,
        core.stop_time.unwrap_or(0.0),
        core.last_successful_time,
    ] {
        out.extend_from_slice(&x.to_le_bytes());
    }
    put_f64s(&mut out, core.model.values());
    let mut internal = Vec::new();
    if !core.needs_configure {
        core.model.save_internal(&mut internal);
    }
    put_f64s(&mut out, &internal);
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Reads a buffer written by [`serialize`] step by step, naming what is wrong.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "truncated: {what} needs {n} bytes at offset {}, the buffer has {}",
                    self.at,
                    self.bytes.len()
                )
            })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.take(1, what)?[0])
    }

    fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_le_bytes(
            self.take(2, what)?.try_into().expect("2 bytes"),
        ))
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }

    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8 bytes"),
        ))
    }

    fn str(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = self.u16(what)? as usize;
        self.take(n, what)
    }

    fn f64s(&mut self, what: &str, max: usize) -> Result<Vec<f64>, String> {
        let n = self.u32(what)? as usize;
        if n > max {
            return Err(format!("{what}: {n} entries, at most {max} expected"));
        }
        (0..n).map(|_| self.f64(what)).collect()
    }
}

/// What a serialized state holds, read but not yet checked against the model.
struct Saved {
    state: SlaveState,
    flags: u8,
    time: f64,
    start_time: f64,
    stop: f64,
    last_successful_time: f64,
    values: Vec<f64>,
    internal: Vec<f64>,
}

/// Rebuilds an instance core from serialized bytes; the error says exactly what is wrong.
pub fn deserialize<M: Model>(bytes: &[u8]) -> Result<Core<M>, String> {
    let mut r = checked_body::<M>(bytes)?;
    let mut core = Core::<M>::new(Interface::CoSimulation);
    let saved = read_fields(&mut r, core.model.values().len())?;
    check_fields::<M>(&saved)?;
    if saved.flags & MODEL_EXCHANGE != 0 {
        core.interface = Interface::ModelExchange;
    }
    core.state = saved.state;
    core.time = saved.time;
    core.start_time = saved.start_time;
    core.stop_time = (saved.flags & STOP_DEFINED != 0).then_some(saved.stop);
    core.last_successful_time = saved.last_successful_time;
    core.needs_configure = saved.flags & NEEDS_CONFIGURE != 0;
    core.outputs_stale = saved.flags & OUTPUTS_STALE != 0;
    if !core.needs_configure {
        rebuild(&mut core, &saved)?;
    } else {
        core.model.values_mut().copy_from_slice(&saved.values);
    }
    Ok(core)
}

/// A reader past the header, once the header says the buffer is a state of this model and
/// build, and the checksum that the body is intact.
fn checked_body<M: Model>(bytes: &[u8]) -> Result<Reader<'_>, String> {
    let info = M::info();
    if bytes.len() < MAGIC.len() + 4 + 8 {
        return Err(format!(
            "{} bytes is too short for an FMU state",
            bytes.len()
        ));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = Reader { bytes: body, at: 0 };
    if r.take(MAGIC.len(), "magic")? != MAGIC {
        return Err("not an FMU state of this project (wrong magic bytes)".into());
    }
    let version = r.u32("format version")?;
    if version != VERSION {
        return Err(format!(
            "format version {version}, this binary reads version {VERSION}"
        ));
    }
    let id = r.str("model identifier")?;
    if id != info.description.model_identifier.as_bytes() {
        return Err(format!(
            "the state is of model '{}', not {}",
            String::from_utf8_lossy(id),
            info.description.model_identifier
        ));
    }
    let guid = r.str("GUID")?;
    if guid != info.guid.as_bytes() {
        return Err(format!(
            "the state was saved by a build with GUID {}, this one is {}",
            String::from_utf8_lossy(guid),
            info.guid
        ));
    }
    if u64::from_le_bytes(sum.try_into().expect("8 bytes")) != fnv1a64(body) {
        return Err("checksum mismatch: the buffer is corrupted".into());
    }
    Ok(r)
}

/// The fields after the header, to the end of the body; `n_values` is the model's count.
fn read_fields(r: &mut Reader<'_>, n_values: usize) -> Result<Saved, String> {
    let code = r.u8("slave state")?;
    let state =
        state_of(code).ok_or_else(|| format!("slave state code {code} is not restorable"))?;
    let flags = r.u8("flags")?;
    let time = r.f64("time")?;
    let start_time = r.f64("start time")?;
    let stop = r.f64("stop time")?;
    let last_successful_time = r.f64("last successful time")?;
    let values = r.f64s("values", n_values)?;
    if values.len() != n_values {
        return Err(format!("{} values, the model has {n_values}", values.len()));
    }
    let internal = r.f64s("internal state", 1 << 16)?;
    if r.at != r.bytes.len() {
        return Err(format!(
            "{} unexpected bytes after the state",
            r.bytes.len() - r.at
        ));
    }
    Ok(Saved {
        state,
        flags,
        time,
        start_time,
        stop,
        last_successful_time,
        values,
        internal,
    })
}

/// What fmi2SetupExperiment and fmi2SetXxx would have refused is refused here too.
fn check_fields<M: Model>(saved: &Saved) -> Result<(), String> {
    let Saved {
        time,
        start_time,
        stop,
        last_successful_time,
        ..
    } = *saved;
    if ![time, start_time, last_successful_time]
        .iter()
        .all(|x| x.is_finite())
    {
        return Err("a time in the state is not finite".into());
    }
    let me = saved.flags & MODEL_EXCHANGE != 0;
    if me && M::info().description.model_exchange.is_none() {
        return Err("a model-exchange state, but this FMU has no model exchange".into());
    }
    let me_state = matches!(
        saved.state,
        SlaveState::EventMode | SlaveState::ContinuousTimeMode
    );
    let cs_state = matches!(
        saved.state,
        SlaveState::StepComplete | SlaveState::StepFailed
    );
    if (me && cs_state) || (!me && me_state) {
        return Err(format!(
            "state {} is not one of a {} instance",
            saved.state.name(),
            if me {
                "model-exchange"
            } else {
                "co-simulation"
            }
        ));
    }
    // As fmi2SetupExperiment takes it: any stopTime not before startTime, +inf included.
    if saved.flags & STOP_DEFINED != 0 && (stop.is_nan() || stop < start_time) {
        return Err(format!(
            "stop time {stop} before start time {start_time} in the state"
        ));
    }
    // fmi2SetXxx never lets a non-finite parameter or input into the table (outputs may be
    // anything: fmi2GetReal refuses to hand out a non-finite one).
    let vars = &M::info().description.variables;
    if let Some((v, x)) = vars
        .iter()
        .zip(&saved.values)
        .find(|(v, x)| v.is_settable() && !x.is_finite())
    {
        return Err(format!("'{}' = {x} in the state", v.name));
    }
    Ok(())
}

/// Rebuilds a configured model from the restored parameters, quietly: their warnings were given
/// when the state was made. The inputs may have changed since that configure (after
/// initialization they are set, not re-validated: a bad one shows at the next doStep), so the
/// model is rebuilt with the inputs at their start values, which is what `Model::configure`
/// validates, and the saved ones are put back afterwards.
fn rebuild<M: Model>(core: &mut Core<M>, saved: &Saved) -> Result<(), String> {
    let info = M::info();
    let inputs_at_start =
        saved
            .values
            .iter()
            .zip(&info.description.variables)
            .map(|(&x, v)| match (v.causality, v.start) {
                (model_description::Causality::Input, Some(start)) => start,
                _ => x,
            });
    for (slot, x) in core.model.values_mut().iter_mut().zip(inputs_at_start) {
        *slot = x;
    }
    core.model
        .configure(saved.start_time, &mut crate::Log::silent())
        .map_err(|e| format!("the saved parameters are refused: {e}"))?;
    core.model.values_mut().copy_from_slice(&saved.values);
    core.model.restore_internal(&saved.internal)
}
