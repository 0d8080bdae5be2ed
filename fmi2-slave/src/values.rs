//! fmi2Get/SetReal, Integer, Boolean and String on an instance: value-reference, type,
//! causality and value guards, then the model's value table.

use crate::access::Access;
use crate::instance::Instance;
use crate::{Call, Model, SlaveState, Status};
use model_description::{Causality, Kind, ModelDescription, Variable};

/// The base type a get/set call works on (which fmi2Get/SetXxx it is).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }

    /// Whether `kind`'s values go through this type's calls (Kind::base_type, without
    /// comparing its name: this runs for every value reference of every get and set).
    #[inline]
    fn matches(self, kind: Kind) -> bool {
        matches!(
            (self, kind),
            (BaseType::Real, Kind::Real { .. })
                | (BaseType::Integer, Kind::Integer | Kind::Enumeration { .. })
                | (BaseType::Boolean, Kind::Boolean)
        )
    }
}

impl BaseType {
    /// The fmi2GetXxx call of this type.
    pub(crate) const fn get_call(self) -> Call {
        match self {
            BaseType::Real => Call::GetReal,
            BaseType::Integer => Call::GetInteger,
            BaseType::Boolean => Call::GetBoolean,
            BaseType::String => Call::GetString,
        }
    }

    /// The fmi2SetXxx call of this type.
    pub(crate) const fn set_call(self) -> Call {
        match self {
            BaseType::Real => Call::SetReal,
            BaseType::Integer => Call::SetInteger,
            BaseType::Boolean => Call::SetBoolean,
            BaseType::String => Call::SetString,
        }
    }
}

impl BaseType {
    /// The [`Access`] type code of a variable got and set as this type.
    #[inline]
    const fn access(self) -> u8 {
        match self {
            BaseType::Real => Access::REAL,
            BaseType::Integer => Access::INTEGER,
            BaseType::Boolean => Access::BOOLEAN,
            // No variable is a String: the code no variable has.
            BaseType::String => 0,
        }
    }
}

impl<M: Model> Instance<M> {
    /// Checks every value reference of a get/set call: known, of the right base type.
    #[inline]
    fn lookup(&mut self, call: &str, ty: BaseType, vr: u32) -> Result<&'static Variable, Status> {
        match M::info().description.variable(vr) {
            Some(var) if ty.matches(var.kind) => Ok(var),
            _ => self.refuse_reference(call, ty, vr),
        }
    }

    /// [`Instance::lookup`]'s refusal, with its reason in the log.
    #[cold]
    #[inline(never)]
    fn refuse_reference(
        &mut self,
        call: &str,
        ty: BaseType,
        vr: u32,
    ) -> Result<&'static Variable, Status> {
        let info = M::info();
        let Some(var) = info.description.variable(vr) else {
            self.log
                .error(format_args!("{call}: unknown value reference {vr}"));
            return Err(Status::Error);
        };
        if !ty.matches(var.kind) {
            self.log.error(format_args!(
                "{call}: value reference {vr} ('{}') is of type {}, not {}",
                var.name,
                var.kind.base_type(),
                ty.name()
            ));
            return Err(Status::Error);
        }
        Ok(var)
    }

    /// fmi2GetReal/Integer/Boolean: the values of `vrs` into `out`, converted (as many; the
    /// C layer makes both from one count).
    #[inline]
    pub fn get<T>(
        &mut self,
        ty: BaseType,
        vrs: &[u32],
        out: &mut [T],
        convert: impl Fn(f64) -> T,
    ) -> Status {
        debug_assert_eq!(vrs.len(), out.len(), "one count for both arrays");
        let call = ty.get_call();
        if let Err(s) = self.guard(call) {
            return s;
        }
        let table = &M::info().access;
        // What one of them is (a local) and what all of them are (states).
        let (mut one, mut all) = (Access::NONE, Access::ALL);
        for &vr in vrs {
            let access = Access::of_vr(table, vr);
            // The bits refuse it: the full check names why.
            if !access.is_of(ty.access())
                && let Err(s) = self.lookup(call.c_name(), ty, vr)
            {
                return s;
            }
            (one, all) = (one.either(access), all.both(access));
        }
        if self.core.state == SlaveState::InitializationMode
            && let Err(s) = self.configure(call)
        {
            return s;
        }
        if !vrs.is_empty() {
            self.core
                .refresh_looked_up(all.has(Access::STATE), one.has(Access::LOCAL));
        }
        let values = self.core.model.values();
        // A non-finite value is never handed out: the inputs or the state are outside what the
        // model can evaluate (a total mass of 0, say), and the master must hear it. The values
        // before it are (as after any fmi2Error, the array's contents are then undefined).
        for (&vr, out) in vrs.iter().zip(out) {
            let x = values[vr as usize];
            if !x.is_finite() {
                return self.refuse_non_finite(call, vr);
            }
            *out = convert(x);
        }
        self.finish()
    }

    /// [`Instance::get`]'s refusal of a value that is not finite.
    #[cold]
    #[inline(never)]
    fn refuse_non_finite(&mut self, call: Call, vr: u32) -> Status {
        let x = self.core.model.values()[vr as usize];
        let name = M::info().description.variables[vr as usize].name;
        self.fail(format_args!(
            "{}: '{name}' evaluates to {x} with the current inputs and state",
            call.c_name()
        ))
    }

    /// fmi2SetReal/Integer/Boolean: `values` (as many as `vrs`; the C layer makes both from
    /// one count), converted. All-or-nothing: every value is checked before any is written, so
    /// a refused call leaves the instance as it was.
    #[inline]
    pub fn set<T: Copy>(
        &mut self,
        ty: BaseType,
        vrs: &[u32],
        values: &[T],
        convert: impl Fn(T) -> f64,
    ) -> Status {
        debug_assert_eq!(vrs.len(), values.len(), "one count for both arrays");
        let call = ty.set_call();
        if let Err(s) = self.guard(call) {
            return s;
        }
        let after_init = matches!(
            self.core.state,
            SlaveState::StepComplete | SlaveState::EventMode | SlaveState::ContinuousTimeMode
        );
        let settable = if after_init {
            Access::SET_AFTER
        } else {
            Access::SET_BEFORE
        };
        let table = &M::info().access;
        // What one of them is: a parameter.
        let mut one = Access::NONE;
        for (&vr, &value) in vrs.iter().zip(values) {
            let access = Access::of_vr(table, vr);
            let x = convert(value);
            // Of the type, settable now, finite and without bounds: nothing more to check.
            let plain = access.plain_set(ty.access(), settable);
            if !(plain && x.is_finite())
                && let Err(s) = self.check_set(call, ty, vr, x)
            {
                return s;
            }
            one = one.either(access);
        }
        let stored = self.core.model.values_mut();
        for (&vr, &value) in vrs.iter().zip(values) {
            stored[vr as usize] = convert(value);
        }
        self.core.needs_configure |= one.has(Access::PARAMETER);
        self.core.outputs_stale |= !vrs.is_empty();
        Status::Ok
    }

    /// Every check of a set of `x` at `vr`, each refusal naming its cause: the value
    /// reference, the variable's causality in this state, the value's rules.
    #[cold]
    #[inline(never)]
    fn check_set(&mut self, call: Call, ty: BaseType, vr: u32, x: f64) -> Result<(), Status> {
        let call = call.c_name();
        let var = self.lookup(call, ty, vr)?;
        if let Err(why) = self.settable(var) {
            return Err(self.fail(format_args!(
                "{call}: cannot set '{}' (vr {vr}): {why}",
                var.name
            )));
        }
        if let Err(why) = check_value(&M::info().description, var, x) {
            return Err(self.fail(format_args!("{call}: refused '{}' = {x}: {why}", var.name)));
        }
        Ok(())
    }

    fn settable(&self, var: &Variable) -> Result<(), &'static str> {
        let after_init = matches!(
            self.core.state,
            SlaveState::StepComplete | SlaveState::EventMode | SlaveState::ContinuousTimeMode
        );
        settable(var, after_init)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.no_strings(Call::GetString, vrs)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.no_strings(Call::SetString, vrs)
    }

    /// This project's FMUs declare no String variable, so any value reference is a wrong one.
    fn no_strings(&mut self, call: Call, vrs: &[u32]) -> Status {
        if let Err(s) = self.guard(call) {
            return s;
        }
        match vrs.first() {
            Some(&vr) => self
                .lookup(call.c_name(), BaseType::String, vr)
                .err()
                .unwrap_or(Status::Error),
            None => Status::Ok,
        }
    }
}

/// Whether a master may set `var`, before or during initialization, or after it (`after_init`:
/// in the step mode of either standard, where only inputs and tunable parameters change).
#[inline]
pub fn settable(var: &Variable, after_init: bool) -> Result<(), &'static str> {
    if !var.is_settable() {
        return Err(match var.causality {
            Causality::Output => "it is an output",
            Causality::CalculatedParameter => "it is a calculated parameter",
            Causality::Independent => "it is the independent variable",
            _ => "it is not a parameter or an input",
        });
    }
    if after_init
        && var.causality == Causality::Parameter
        && var.variability != model_description::Variability::Tunable
    {
        return Err("a fixed parameter cannot change after initialization");
    }
    Ok(())
}

/// The value rules of a variable: finite, within declared bounds, an enumeration item.
#[inline]
pub fn check_value(md: &ModelDescription, var: &Variable, x: f64) -> Result<(), String> {
    if !x.is_finite() {
        return Err("not a finite number".into());
    }
    if let Some(lo) = var.min
        && x < lo
    {
        return Err(format!("below min = {lo}"));
    }
    if let Some(hi) = var.max
        && x > hi
    {
        return Err(format!("above max = {hi}"));
    }
    if let Kind::Enumeration { type_name } = var.kind {
        let items = md
            .enumerations
            .iter()
            .find(|e| e.name == type_name)
            .map_or(0, |e| e.items.len());
        if x < 1.0 || x > items as f64 {
            return Err(format!("not an item of {type_name} (1 to {items})"));
        }
    }
    Ok(())
}
