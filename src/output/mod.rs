//! Output streams: every top-level list whose name contains `Output` (spec §10.1). Each format
//! is one module with a setup / write_frame / finish lifecycle; this build writes Exodus II.
use std::path::{Path, PathBuf};

use crate::deck::{DeckError, ParamList, Value};

pub mod exodus;
pub mod fields;

pub use fields::Field;

const OUTPUT_KEYS: &[&str] = &[
    "Output File Type",
    "Output Format",
    "Output Filename",
    "Output Frequency",
    "Initial Output Step",
    "Final Output Step",
    "Parallel Write",
    "Bond Family",
    "Output Variables",
];

/// One output stream as the deck describes it.
#[derive(Debug, Clone)]
pub struct OutputSettings {
    /// Deck name of the list (`Output`, `Output1`, …).
    pub list_name: String,
    /// File to write (`<Output Filename>.e` in the output directory).
    pub path: PathBuf,
    /// `Output Frequency` (≤ 0: never write, Peridigm's default −1).
    pub frequency: i64,
    /// `Initial Output Step` (default 1).
    pub initial_step: i64,
    /// `Final Output Step` (default INT_MAX − 1).
    pub final_step: i64,
    /// Requested variables in deck order.
    pub fields: Vec<Field>,
}

impl OutputSettings {
    /// Whether the `counter`-th call of write (1 for the initial state) writes a frame
    /// (spec §10.4).
    pub fn writes(&self, counter: i64) -> bool {
        self.frequency > 0
            && (counter - 1) % self.frequency == 0
            && counter >= self.initial_step
            && counter <= self.final_step + 1
    }
}

/// Reads every output list of the deck.
///
/// # Errors
/// Unknown keys or variables, formats and options of later issues (`Unsupported`), more than
/// one output list (issue 5).
pub fn output_settings(deck: &ParamList, out_dir: &Path) -> Result<Vec<OutputSettings>, DeckError> {
    let lists: Vec<&ParamList> = deck
        .sublists()
        .filter(|l| l.name.contains("Output"))
        .collect();
    if lists.len() > 1 {
        return Err(DeckError::unsupported(
            &lists[1].span,
            &lists[1].name,
            "several output lists are not yet implemented (issue 5); merge them into one `Output` list",
        ));
    }
    lists.into_iter().map(|l| settings(l, out_dir)).collect()
}

fn settings(list: &ParamList, out_dir: &Path) -> Result<OutputSettings, DeckError> {
    list.check_keys(OUTPUT_KEYS)?;
    if let Some(t) = list.str("Output File Type")?
        && !t.eq_ignore_ascii_case("ExodusII")
    {
        return Err(DeckError::invalid(
            list.span_of("Output File Type"),
            "Output File Type",
            format!("only \"ExodusII\" exists, found \"{t}\""),
        ));
    }
    if let Some(f) = list.str("Output Format")?
        && !f.eq_ignore_ascii_case("BINARY")
    {
        return Err(DeckError::unsupported(
            list.span_of("Output Format"),
            &format!("Output Format: {f}"),
            "only BINARY is implemented yet (ASCII: issue 5)",
        ));
    }
    if list.bool("Bond Family")? == Some(true) {
        return Err(DeckError::unsupported(
            list.span_of("Bond Family"),
            "Bond Family",
            "not yet implemented (issue 5)",
        ));
    }
    list.bool("Parallel Write")?;
    let base: String = list
        .str("Output Filename")?
        .unwrap_or("dump")
        .chars()
        .map(|c| if c == '.' || c == ' ' { '_' } else { c })
        .collect();
    let fields = match list.sublist("Output Variables")? {
        Some(v) => variables(v)?,
        None => Vec::new(),
    };
    Ok(OutputSettings {
        list_name: list.name.clone(),
        path: out_dir.join(format!("{base}.e")),
        frequency: list.i64("Output Frequency")?.unwrap_or(-1),
        initial_step: list.i64("Initial Output Step")?.unwrap_or(1),
        final_step: list
            .i64("Final Output Step")?
            .unwrap_or(i32::MAX as i64 - 1),
        fields,
    })
}

fn variables(list: &ParamList) -> Result<Vec<Field>, DeckError> {
    let mut out = Vec::new();
    for entry in list.entries() {
        // Peridigm ignores the boolean (spec §10.1, Appendix A.21); users expect `false` to
        // leave the variable out, so it does here.
        match entry.value {
            Value::Bool(false) => continue,
            Value::Bool(true) => {}
            _ => {
                return Err(DeckError::invalid(
                    &entry.span,
                    &entry.name,
                    "an output variable takes true or false",
                ));
            }
        }
        if let Some((_, f)) = fields::FIELDS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&entry.name))
        {
            if !out.contains(f) {
                out.push(*f);
            }
            continue;
        }
        if let Some((n, issue)) = fields::LATER_FIELDS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(&entry.name))
        {
            return Err(DeckError::unsupported(
                &entry.span,
                &format!("Output Variables: {n}"),
                format!("not yet implemented (issue {issue})"),
            ));
        }
        let valid: Vec<String> = fields::FIELDS.iter().map(|(n, _)| n.to_string()).collect();
        return Err(DeckError::UnknownName {
            span: entry.span.clone(),
            key: entry.name.clone(),
            what: "output variable".into(),
            name: entry.name.clone(),
            suggestion: crate::deck::suggest(&entry.name, fields::FIELDS.iter().map(|(n, _)| *n))
                .map(str::to_string),
            valid,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn freq(f: i64) -> OutputSettings {
        OutputSettings {
            list_name: "Output".into(),
            path: PathBuf::from("x.e"),
            frequency: f,
            initial_step: 1,
            final_step: i32::MAX as i64 - 1,
            fields: vec![],
        }
    }

    #[test]
    fn frequency_writes_the_initial_state_then_every_f_steps() {
        let s = freq(1000);
        assert!(s.writes(1));
        assert!(!s.writes(2));
        assert!(s.writes(1001));
        assert!(!freq(-1).writes(1));
    }
}
