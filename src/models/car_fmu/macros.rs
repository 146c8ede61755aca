//! The car models' shared `get_*`/`set_*` and life-cycle functions, as macros each model
//! expands with its own value-reference enums.

/// `get_real` and `set_real` of a car model whose core is `self.core` ([`CarFmu`]): the shared
/// arms (outputs, bound parameters, step, lag and road values) and the model's own (`get { ... }`
/// and `set { ... }` match arms, which name the receiver, the core, the value and the output enum
/// as the invocation's identifiers say). Every variant must be named, so a variable the description
/// adds and no arm handles does not compile.
macro_rules! car_reals {
    ($R:ident, $this:ident, $c:ident, $value:ident, $O:ident, get { $($get:tt)* }, set { $($set:tt)* }) => {
        fn get_real(&$this, vr: $R) -> f64 {
            use $crate::models::car_fmu::Output as $O;
            let $c = &$this.core;
            match vr {
                $R::ABodyFL => $c.output($O::BodyAcceleration(0)),
                $R::ABodyFR => $c.output($O::BodyAcceleration(1)),
                $R::ABodyRL => $c.output($O::BodyAcceleration(2)),
                $R::ABodyRR => $c.output($O::BodyAcceleration(3)),
                $R::VRattleFL => $c.output($O::RattleVelocity(0)),
                $R::VRattleFR => $c.output($O::RattleVelocity(1)),
                $R::VRattleRL => $c.output($O::RattleVelocity(2)),
                $R::VRattleRR => $c.output($O::RattleVelocity(3)),
                $R::RattleFL => $c.output($O::Rattle(0)),
                $R::RattleFR => $c.output($O::Rattle(1)),
                $R::RattleRL => $c.output($O::Rattle(2)),
                $R::RattleRR => $c.output($O::Rattle(3)),
                $R::FTyreFL => $c.output($O::TyreForce(0)),
                $R::FTyreFR => $c.output($O::TyreForce(1)),
                $R::FTyreRL => $c.output($O::TyreForce(2)),
                $R::FTyreRR => $c.output($O::TyreForce(3)),
                $R::DamperForceFL => $c.output($O::DamperForce(0)),
                $R::DamperForceFR => $c.output($O::DamperForce(1)),
                $R::DamperForceRL => $c.output($O::DamperForce(2)),
                $R::DamperForceRR => $c.output($O::DamperForce(3)),
                $R::Heave => $c.output($O::Heave),
                $R::Roll => $c.output($O::Roll),
                $R::Pitch => $c.output($O::Pitch),
                $R::HeaveRate => $c.output($O::HeaveRate),
                $R::RollRate => $c.output($O::RollRate),
                $R::PitchRate => $c.output($O::PitchRate),
                $R::HeaveAcceleration => $c.output($O::HeaveAcceleration),
                $R::RollAcceleration => $c.output($O::RollAcceleration),
                $R::PitchAcceleration => $c.output($O::PitchAcceleration),
                $R::FComfort => $c.output($O::Comfort),
                $R::FHandling => $c.output($O::Handling),
                $R::TravelRms => $c.output($O::TravelRms),
                $R::TyreLoadRms => $c.output($O::TyreLoadRms),
                $R::AWkRms => $c.output($O::WkRms),
                $R::ConstraintViolation => $c.output($O::ConstraintViolation),
                $R::VelocityViolation => $c.output($O::VelocityViolation),
                $R::ChassisMass => $c.values.bound[0],
                $R::ChassisIxx => $c.values.bound[1],
                $R::ChassisIyy => $c.values.bound[2],
                $R::ChassisIzz => $c.values.bound[3],
                $R::LowerArmMassFront => $c.values.bound[4],
                $R::UpperArmMassFront => $c.values.bound[5],
                $R::KnuckleMassFront => $c.values.bound[6],
                $R::SpringStiffnessFront => $c.values.bound[7],
                $R::SpringFreeLengthFront => $c.values.bound[8],
                $R::DampingFront => $c.values.bound[9],
                $R::TyreStiffnessFront => $c.values.bound[10],
                $R::TyreDampingFront => $c.values.bound[11],
                $R::TyreFreeRadiusFront => $c.values.bound[12],
                $R::TyreHorizontalStiffnessFront => $c.values.bound[13],
                $R::TyreHorizontalDampingFront => $c.values.bound[14],
                $R::AntiRollBarFront => $c.values.bound[15],
                $R::LowerArmMassRear => $c.values.bound[16],
                $R::UpperArmMassRear => $c.values.bound[17],
                $R::KnuckleMassRear => $c.values.bound[18],
                $R::SpringStiffnessRear => $c.values.bound[19],
                $R::SpringFreeLengthRear => $c.values.bound[20],
                $R::DampingRear => $c.values.bound[21],
                $R::TyreStiffnessRear => $c.values.bound[22],
                $R::TyreDampingRear => $c.values.bound[23],
                $R::TyreFreeRadiusRear => $c.values.bound[24],
                $R::TyreHorizontalStiffnessRear => $c.values.bound[25],
                $R::TyreHorizontalDampingRear => $c.values.bound[26],
                $R::AntiRollBarRear => $c.values.bound[27],
                $R::MapKneeForceSoft => $c.values.bound[28],
                $R::MapKneeForceHard => $c.values.bound[29],
                $R::MapSlopeSoft => $c.values.bound[30],
                $R::MapSlopeHard => $c.values.bound[31],
                $R::MapKneeVelocity => $c.values.bound[32],
                $R::MapCompressionRatio => $c.values.bound[33],
                $R::HydraulicGasPressure => $c.values.bound[34],
                $R::HydraulicBulkModulus => $c.values.bound[35],
                $R::HydraulicFriction => $c.values.bound[36],
                $R::ValveTimeConstant => $c.values.valve_time_constant,
                $R::MaxStep => $c.values.max_step,
                $R::Speed => $c.values.road.speed,
                $R::RoadAmplitude => $c.values.road.amplitude,
                $R::Wheelbase => $c.values.road.wheelbase,
                $R::RunLength => $c.values.road.duration,
                $R::NoiseInterval => $c.values.road.noise_interval,
                $R::RigCutoff => $c.values.road.rig_cutoff,
                $($get)*
            }
        }

        fn set_real(&mut $this, vr: $R, $value: f64) {
            let $c = &mut $this.core;
            match vr {
                // Outputs are calculated; the FMI layer never lets a host set them.
                $R::ABodyFL | $R::ABodyFR | $R::ABodyRL | $R::ABodyRR | $R::VRattleFL | $R::VRattleFR | $R::VRattleRL | $R::VRattleRR | $R::RattleFL | $R::RattleFR | $R::RattleRL | $R::RattleRR | $R::FTyreFL | $R::FTyreFR | $R::FTyreRL | $R::FTyreRR | $R::DamperForceFL | $R::DamperForceFR | $R::DamperForceRL | $R::DamperForceRR | $R::Heave | $R::Roll | $R::Pitch | $R::HeaveRate | $R::RollRate | $R::PitchRate | $R::HeaveAcceleration | $R::RollAcceleration | $R::PitchAcceleration | $R::FComfort | $R::FHandling | $R::TravelRms | $R::TyreLoadRms | $R::AWkRms | $R::ConstraintViolation | $R::VelocityViolation => {}
                $R::ChassisMass => $c.values.bound[0] = $value,
                $R::ChassisIxx => $c.values.bound[1] = $value,
                $R::ChassisIyy => $c.values.bound[2] = $value,
                $R::ChassisIzz => $c.values.bound[3] = $value,
                $R::LowerArmMassFront => $c.values.bound[4] = $value,
                $R::UpperArmMassFront => $c.values.bound[5] = $value,
                $R::KnuckleMassFront => $c.values.bound[6] = $value,
                $R::SpringStiffnessFront => $c.values.bound[7] = $value,
                $R::SpringFreeLengthFront => $c.values.bound[8] = $value,
                $R::DampingFront => $c.values.bound[9] = $value,
                $R::TyreStiffnessFront => $c.values.bound[10] = $value,
                $R::TyreDampingFront => $c.values.bound[11] = $value,
                $R::TyreFreeRadiusFront => $c.values.bound[12] = $value,
                $R::TyreHorizontalStiffnessFront => $c.values.bound[13] = $value,
                $R::TyreHorizontalDampingFront => $c.values.bound[14] = $value,
                $R::AntiRollBarFront => $c.values.bound[15] = $value,
                $R::LowerArmMassRear => $c.values.bound[16] = $value,
                $R::UpperArmMassRear => $c.values.bound[17] = $value,
                $R::KnuckleMassRear => $c.values.bound[18] = $value,
                $R::SpringStiffnessRear => $c.values.bound[19] = $value,
                $R::SpringFreeLengthRear => $c.values.bound[20] = $value,
                $R::DampingRear => $c.values.bound[21] = $value,
                $R::TyreStiffnessRear => $c.values.bound[22] = $value,
                $R::TyreDampingRear => $c.values.bound[23] = $value,
                $R::TyreFreeRadiusRear => $c.values.bound[24] = $value,
                $R::TyreHorizontalStiffnessRear => $c.values.bound[25] = $value,
                $R::TyreHorizontalDampingRear => $c.values.bound[26] = $value,
                $R::AntiRollBarRear => $c.values.bound[27] = $value,
                $R::MapKneeForceSoft => $c.values.bound[28] = $value,
                $R::MapKneeForceHard => $c.values.bound[29] = $value,
                $R::MapSlopeSoft => $c.values.bound[30] = $value,
                $R::MapSlopeHard => $c.values.bound[31] = $value,
                $R::MapKneeVelocity => $c.values.bound[32] = $value,
                $R::MapCompressionRatio => $c.values.bound[33] = $value,
                $R::HydraulicGasPressure => $c.values.bound[34] = $value,
                $R::HydraulicBulkModulus => $c.values.bound[35] = $value,
                $R::HydraulicFriction => $c.values.bound[36] = $value,
                $R::ValveTimeConstant => $c.values.valve_time_constant = $value,
                $R::MaxStep => $c.values.max_step = $value,
                $R::Speed => $c.values.road.speed = $value,
                $R::RoadAmplitude => $c.values.road.amplitude = $value,
                $R::Wheelbase => $c.values.road.wheelbase = $value,
                $R::RunLength => $c.values.road.duration = $value,
                $R::NoiseInterval => $c.values.road.noise_interval = $value,
                $R::RigCutoff => $c.values.road.rig_cutoff = $value,
                $($set)*
            }
        }
    };
}
pub(crate) use car_reals;

/// `get_integer` and `set_integer` of a car model: damper model and road Integers, and the
/// model's own arms.
macro_rules! car_integers {
    ($I:ident, $this:ident, $v:ident, $value:ident, get { $($get:tt)* }, set { $($set:tt)* }) => {
        fn get_integer(&$this, vr: $I) -> i32 {
            let $v = &$this.core.values;
            match vr {
                $I::DamperModel => $v.damper.index(),
                $I::RoadType => $v.road.road_type.index(),
                $I::RoadClass => $v.road.class,
                $I::RoadSeed => i32::try_from($v.road.seed).unwrap_or(i32::MAX),
                $I::Harmonics => i32::try_from($v.road.harmonics).unwrap_or(i32::MAX),
                $($get)*
            }
        }

        fn set_integer(&mut $this, vr: $I, $value: i32) {
            let $v = &mut $this.core.values;
            // The layer checked each value against the description's range.
            match vr {
                $I::DamperModel => {
                    $v.damper = $crate::vehicle::damper::DamperModel::from_index($value)
                        .unwrap_or($v.damper)
                }
                $I::RoadType => {
                    $v.road.road_type = $crate::vehicle::four_poster::RoadType::from_index($value)
                }
                $I::RoadClass => $v.road.class = $value,
                $I::RoadSeed => $v.road.seed = u64::try_from($value).unwrap_or(0),
                $I::Harmonics => $v.road.harmonics = usize::try_from($value).unwrap_or(1),
                $($set)*
            }
        }
    };
}
pub(crate) use car_integers;

/// The life cycle and FMU-state functions of a car model, delegated to its [`CarFmu`] core.
macro_rules! car_lifecycle {
    () => {
        fn calculate(&mut self) {
            self.core.calculate();
        }

        fn initialize(
            &mut self,
            start_time: f64,
            logger: &$crate::fmi::logger::Logger,
        ) -> Result<(), $crate::fmi::ModelError> {
            self.core.initialize(start_time, logger)
        }

        fn check_step(&self, step: f64) -> Result<(), String> {
            $crate::models::check_internal_steps(step, self.core.values.max_step)
        }

        fn do_step(
            &mut self,
            time: f64,
            step: f64,
            logger: &$crate::fmi::logger::Logger,
        ) -> Result<(), $crate::fmi::StepFailure> {
            self.core.do_step(time, step, logger)
        }

        fn save_state(&self) -> $crate::models::car_fmu::CarFmuState {
            self.core.save_state()
        }

        fn save_state_into(&self, state: &mut $crate::models::car_fmu::CarFmuState) {
            self.core.save_state_into(state)
        }

        fn restore_state(
            &mut self,
            state: &$crate::models::car_fmu::CarFmuState,
        ) -> Result<(), String> {
            self.core.restore_state(state)
        }

        fn write_state(
            state: &$crate::models::car_fmu::CarFmuState,
            out: &mut $crate::fmi::model::StateWriter,
        ) {
            $crate::models::car_fmu::CarFmu::write_state(state, out)
        }

        fn read_state(
            input: &mut $crate::fmi::model::StateReader,
        ) -> Result<$crate::models::car_fmu::CarFmuState, $crate::fmi::model::StateError> {
            $crate::models::car_fmu::CarFmu::read_state(input)
        }

        fn get_string(&self, vr: vars::String) -> &str {
            match vr {}
        }

        fn set_string(&mut self, vr: vars::String, _value: &str) {
            match vr {}
        }
    };
}
pub(crate) use car_lifecycle;
