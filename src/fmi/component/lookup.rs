//! The value checks of fmi2SetXXX/fmi2GetXXX, precomputed once per instance: for every base
//! type a table from value reference to the variable's description and the set of states in
//! which the host may set it ([`VariableInfo::settable_in`] evaluated for
//! every state). A check per value is then one table load and one bit test instead of a
//! search of the generated tables and the settability rules.

use crate::fmi::FmiState;
use crate::fmi::model::{ModelInfo, VariableInfo, VariableKind};

/// One variable and one bit per [`FmiState`] (bit `state as u8`) where it is settable.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Slot {
    variable: &'static VariableInfo,
    settable: u16,
}

/// Value reference to slot, for one base type.
#[derive(Debug)]
enum Table {
    /// Indexed by the value reference itself (when the references are small enough).
    Dense(Vec<Option<Slot>>),
    /// Sorted by value reference, searched.
    Sparse(Vec<(u32, Slot)>),
}

/// A dense table may be this much larger than the number of variables of its type.
const DENSE_LIMIT: u32 = 4096;

impl Table {
    fn new(entries: Vec<(u32, Slot)>) -> Self {
        let largest = entries.iter().map(|(vr, _)| *vr).max().unwrap_or(0);
        if largest < DENSE_LIMIT + 8 * entries.len() as u32 {
            let mut dense = vec![None; largest as usize + 1];
            for (vr, slot) in entries {
                dense[vr as usize] = Some(slot);
            }
            Table::Dense(dense)
        } else {
            let mut sparse = entries;
            sparse.sort_by_key(|(vr, _)| *vr);
            Table::Sparse(sparse)
        }
    }

    #[inline]
    fn get(&self, vr: u32) -> Option<Slot> {
        match self {
            Table::Dense(slots) => slots.get(vr as usize).copied().flatten(),
            Table::Sparse(slots) => slots
                .binary_search_by_key(&vr, |(v, _)| *v)
                .ok()
                .map(|i| slots[i].1),
        }
    }
}

/// The tables of one model, one per base type (indexed by `VariableKind as usize`).
#[derive(Debug)]
pub(super) struct Lookup {
    tables: [Table; 4],
}

fn state_bit(state: FmiState) -> u16 {
    1 << (state as u8)
}

impl Lookup {
    pub(super) fn new(info: &'static ModelInfo) -> Self {
        let mut entries: [Vec<(u32, Slot)>; 4] = Default::default();
        for v in info.variables {
            let settable = (0..=u8::MAX)
                .map_while(FmiState::from_u8)
                .filter(|&s| v.settable_in(s))
                .fold(0, |bits, s| bits | state_bit(s));
            entries[v.kind as usize].push((
                v.value_reference,
                Slot {
                    variable: v,
                    settable,
                },
            ));
        }
        Self {
            tables: entries.map(Table::new),
        }
    }

    /// The variable of this base type and value reference.
    #[inline]
    pub(super) fn variable(&self, kind: VariableKind, vr: u32) -> Option<&'static VariableInfo> {
        self.tables[kind as usize].get(vr).map(|s| s.variable)
    }

    /// The variable, if it may be set in `state`; `Err` with the variable if it exists but may
    /// not, `Ok(None)` if there is none.
    #[inline]
    pub(super) fn settable(
        &self,
        kind: VariableKind,
        vr: u32,
        state: FmiState,
    ) -> Result<Option<&'static VariableInfo>, &'static VariableInfo> {
        match self.tables[kind as usize].get(vr) {
            None => Ok(None),
            Some(slot) if slot.settable & state_bit(state) != 0 => Ok(Some(slot.variable)),
            Some(slot) => Err(slot.variable),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Lookup, Slot, Table};
    use crate::fmi::FmiState;
    use crate::fmi::model::{ModelInfo, Start, VariableInfo, VariableKind};
    use crate::model_description::{Causality, Initial, Variability};

    const fn var(
        value_reference: u32,
        kind: VariableKind,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
    ) -> VariableInfo {
        VariableInfo {
            name: "v",
            value_reference,
            kind,
            causality,
            variability,
            initial,
            start: Start::None,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            unit: "",
        }
    }

    /// Every settability case of the state table, with value references shared across types.
    static VARIABLES: [VariableInfo; 7] = [
        var(
            1,
            VariableKind::Real,
            Causality::Input,
            Variability::Continuous,
            Some(Initial::Approx),
        ),
        var(
            2,
            VariableKind::Real,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
        ),
        var(
            3,
            VariableKind::Real,
            Causality::Parameter,
            Variability::Tunable,
            Some(Initial::Exact),
        ),
        var(
            4,
            VariableKind::Real,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
        ),
        var(
            1,
            VariableKind::Integer,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
        ),
        var(
            900,
            VariableKind::Boolean,
            Causality::Local,
            Variability::Discrete,
            Some(Initial::Approx),
        ),
        var(
            5,
            VariableKind::Real,
            Causality::Local,
            Variability::Constant,
            Some(Initial::Exact),
        ),
    ];

    fn index_of(kind: VariableKind, vr: u32) -> Option<usize> {
        VARIABLES
            .iter()
            .position(|v| v.kind == kind && v.value_reference == vr)
    }

    static INFO: ModelInfo = ModelInfo {
        model_name: "T",
        model_identifier: "T",
        guid: "{t}",
        xml: "",
        variables: &VARIABLES,
        index_of,
        log_categories: &[],
        outputs: &[],
        initial_unknowns: &[],
        provides_directional_derivative: false,
    };

    #[test]
    fn the_tables_agree_with_the_generated_lookup_and_the_settability_rules() {
        let lookup = Lookup::new(&INFO);
        for kind in [
            VariableKind::Real,
            VariableKind::Integer,
            VariableKind::Boolean,
            VariableKind::String,
        ] {
            for vr in (0..=1000).chain([u32::MAX]) {
                assert_eq!(
                    lookup.variable(kind, vr),
                    INFO.variable(kind, vr),
                    "{kind:?} {vr}"
                );
                for state in (0..=u8::MAX).map_while(FmiState::from_u8) {
                    let expected = INFO.variable(kind, vr).map(|v| (v.settable_in(state), v));
                    let got = match lookup.settable(kind, vr, state) {
                        Ok(None) => None,
                        Ok(Some(v)) => Some((true, v)),
                        Err(v) => Some((false, v)),
                    };
                    assert_eq!(got, expected, "{kind:?} {vr} {state:?}");
                }
            }
        }
        // The cases differ: the tunable parameter is settable after initialization, the fixed
        // one is not, the constant never.
        assert!(
            lookup
                .settable(VariableKind::Real, 3, FmiState::StepComplete)
                .is_ok()
        );
        assert!(
            lookup
                .settable(VariableKind::Real, 4, FmiState::StepComplete)
                .is_err()
        );
        assert!(
            lookup
                .settable(VariableKind::Real, 4, FmiState::Instantiated)
                .is_ok()
        );
        assert!(
            lookup
                .settable(VariableKind::Real, 5, FmiState::Instantiated)
                .is_err()
        );
    }

    #[test]
    fn large_value_references_use_the_searched_table() {
        let slot = |index: usize| Slot {
            variable: &VARIABLES[index],
            settable: 1,
        };
        let table = Table::new(vec![(4_000_000_000, slot(1)), (7, slot(0))]);
        assert!(matches!(table, Table::Sparse(_)));
        assert_eq!(table.get(7), Some(slot(0)));
        assert_eq!(table.get(4_000_000_000), Some(slot(1)));
        assert_eq!(table.get(8), None);
        let table = Table::new(vec![(300, slot(0))]);
        assert!(matches!(table, Table::Dense(_)));
        assert_eq!(table.get(300), Some(slot(0)));
        assert_eq!(table.get(301), None);
    }
}
