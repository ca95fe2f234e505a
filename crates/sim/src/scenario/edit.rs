//! Scenario text edited in place with `toml_edit`: values set, keys removed or copied from
//! another file, keeping comments, order and layout (and each value's trailing comment). The
//! tuner writes `tuned.toml` this way, and the browser playground the scenario its sliders and
//! switches describe — so an edited file is a scenario file like any other, parsed and validated
//! by [`LoadedScenario`](super::LoadedScenario) with the located errors of any other.

use toml_edit::{Array, DocumentMut, Item, Table, Value};

use super::Source;
use super::controllers::ControllerSection;

/// A scenario file being edited.
#[derive(Clone, Debug)]
pub struct ScenarioEdit {
    doc: DocumentMut,
}

/// The `[faults]` keys that switch one kind of fault on or off as a whole (`plant` is the
/// `[faults.plant]` table), each with its name in words.
pub const FAULT_SWITCHES: [(&str, &[&str]); 8] = [
    ("sensor noise", &["noise_std"]),
    ("dropouts", &["dropouts"]),
    ("NaN bursts", &["nan_bursts"]),
    ("payload", &["payload_mass", "payload_time"]),
    (
        "torque disturbance",
        &[
            "disturbance_constant",
            "disturbance_amplitude",
            "disturbance_frequency",
        ],
    ),
    ("actuator delay", &["delay_steps"]),
    ("torque limit", &["torque_limit"]),
    ("plant mismatch", &["plant"]),
];

impl ScenarioEdit {
    /// Starts editing `source` (an error if it is not TOML).
    pub fn new(source: &Source) -> Result<Self, crate::Error> {
        let doc = source
            .text
            .parse()
            .map_err(|e| crate::Error::Edit(format!("cannot edit {}: {e}", source.file)))?;
        Ok(Self { doc })
    }

    /// Sets `[table] key` to `values`: one number when `scalar`, else an array. The old value's
    /// decor (its trailing comment) is kept; a missing key is added at the table's end. An error
    /// if the file has no `[table]`.
    pub fn set(
        &mut self,
        table: &str,
        key: &str,
        values: &[f64],
        scalar: bool,
    ) -> Result<(), crate::Error> {
        let t = self
            .doc
            .get_mut(table)
            .and_then(Item::as_table_like_mut)
            .ok_or_else(|| {
                crate::Error::Edit(format!(
                    "the scenario has no [{table}] table to set `{key}` in"
                ))
            })?;
        let mut new = match values {
            [one] if scalar => Value::from(*one),
            many => {
                let mut array: Array = many.iter().copied().collect();
                array.fmt();
                Value::Array(array)
            }
        };
        match t.get_mut(key).and_then(Item::as_value_mut) {
            Some(old) => {
                *new.decor_mut() = old.decor().clone();
                *old = new;
            }
            None => {
                t.insert(key, Item::Value(new));
            }
        }
        Ok(())
    }

    /// Sets `section`'s `keys` to its values (`nullspace_damping` is one number).
    pub fn set_section(
        &mut self,
        section: &ControllerSection,
        keys: &[&str],
    ) -> Result<(), crate::Error> {
        for key in keys {
            let values = section.values(key).unwrap_or_default();
            self.set(section.name(), key, &values, *key == "nullspace_damping")?;
        }
        Ok(())
    }

    /// Removes `[table] key` (a value or a sub-table); `true` if it was there.
    pub fn remove(&mut self, table: &str, key: &str) -> bool {
        self.doc
            .get_mut(table)
            .and_then(Item::as_table_like_mut)
            .and_then(|t| t.remove(key))
            .is_some()
    }

    /// `true` when the file has `[table] key`.
    pub fn has(&self, table: &str, key: &str) -> bool {
        self.doc
            .get(table)
            .and_then(Item::as_table_like)
            .is_some_and(|t| t.contains_key(key))
    }

    /// Copies `[table] key` from `other` (value or sub-table, with its comments), creating
    /// `[table]` at the end if the file has none; `false` if `other` has no such key.
    pub fn copy_from(&mut self, other: &ScenarioEdit, table: &str, key: &str) -> bool {
        let Some(item) = other
            .doc
            .get(table)
            .and_then(Item::as_table_like)
            .and_then(|t| t.get(key))
        else {
            return false;
        };
        if self.doc.get(table).and_then(Item::as_table_like).is_none() {
            self.doc.insert(table, Item::Table(Table::new()));
        }
        match self.doc.get_mut(table).and_then(Item::as_table_like_mut) {
            Some(t) => {
                t.insert(key, item.clone());
                true
            }
            None => false,
        }
    }

    /// The document, for edits this type does not name.
    pub fn doc_mut(&mut self) -> &mut DocumentMut {
        &mut self.doc
    }

    /// The edited text.
    pub fn text(&self) -> String {
        self.doc.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{FAULTS_TOML, LoadedScenario, PAPER_TOML};

    fn source(text: &str) -> Source {
        Source {
            file: "t.toml".into(),
            text: text.into(),
        }
    }

    #[test]
    fn a_set_value_keeps_the_comments_and_parses_to_the_new_value() {
        let mut e = ScenarioEdit::new(&source(PAPER_TOML)).unwrap();
        e.set("reference_model", "omega_n", &[12.5], true).unwrap();
        e.set("dsac", "gamma_pe", &[1.0, 2.0, 3.0, 4.0], false)
            .unwrap();
        let text = e.text();
        assert!(
            text.contains("omega_n = 12.5   # natural frequency [rad/s]"),
            "{text}"
        );
        let s = LoadedScenario::parse("t.toml", "t", &text)
            .unwrap()
            .scenario;
        assert_eq!(s.reference_model.omega_n, 12.5);
        assert_eq!(s.dsac.unwrap().gamma_pe.as_slice(), [1.0, 2.0, 3.0, 4.0]);
        // Everything else is the paper's, line for line.
        let changed = PAPER_TOML
            .lines()
            .zip(text.lines())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(changed, 2, "{text}");
        assert!(e.set("nowhere", "k", &[1.0], true).is_err());
    }

    #[test]
    fn fault_switches_copy_and_remove_whole_kinds_of_fault() {
        let faults = ScenarioEdit::new(&source(FAULTS_TOML)).unwrap();
        let mut e = ScenarioEdit::new(&source(PAPER_TOML)).unwrap();
        for (_, keys) in FAULT_SWITCHES {
            for key in keys {
                assert!(faults.has("faults", key) || *key == "plant", "{key}");
            }
        }
        assert!(!e.has("faults", "noise_std"));
        assert!(e.copy_from(&faults, "faults", "noise_std"));
        let s = LoadedScenario::parse("t.toml", "t", &e.text()).unwrap();
        let noise = s.scenario.faults.and_then(|f| f.noise_std).unwrap();
        assert_eq!(noise.as_slice(), [2e-4, 2e-4, 2e-3, 2e-3]);
        assert!(e.remove("faults", "noise_std"));
        assert!(!e.remove("faults", "noise_std"));
        assert!(!e.copy_from(&faults, "faults", "no_such_key"));
    }
}
